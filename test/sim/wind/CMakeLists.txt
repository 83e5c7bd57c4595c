# SPDX-License-Identifier: MIT
skyobs_add_test(sim_wind_test
  SOURCES
    child_process_test.cpp
    cumulus_config_test.cpp
    cumulus_wind_field_test.cpp
    gridded_wind_field_test.cpp
    netcdf_export_test.cpp
    wind_field_loader_test.cpp
  DEPS skyobs::sim_wind skyobs::sim_random PkgConfig::NETCDF yaml-cpp GTest::gmock
  LABELS unit SANITIZED)
target_compile_definitions(sim_wind_test PRIVATE
  SKYOBS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  SKYOBS_WIND_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SKYOBS_SIM_WIND_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../sim/wind/config")

skyobs_add_test(sim_windfield_cli_test
  SOURCES windfield_cli_test.cpp
  DEPS skyobs::sim_wind GTest::gmock
  LABELS integration)
target_compile_definitions(sim_windfield_cli_test PRIVATE
  SKYOBS_WINDFIELD_BIN="$<TARGET_FILE:skyobs-windfield>"
  SKYOBS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
add_dependencies(sim_windfield_cli_test skyobs-windfield)
