# SPDX-License-Identifier: MIT
skyobs_add_test(station_test
  SOURCES live_inbox_test.cpp
  DEPS skyobs::station GTest::gmock
  LABELS unit SANITIZED THREAD_SANITIZED)

# The live station over real LCM against vehicles the test plays (some 13 s of wall time).
skyobs_add_test(live_station_test
  SOURCES live_station_test.cpp
  DEPS skyobs::live_station skyobs::station_replay skyobs::msgs skyobs::link PkgConfig::LCM
       nlohmann_json::nlohmann_json GTest::gmock
  LABELS integration lcm)

add_test(NAME station_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/station_cli_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${PROJECT_SOURCE_DIR}/launch/missions/cloud.yaml
                 ${PROJECT_SOURCE_DIR}/launch/missions/crop_boustrophedon.yaml)
set_tests_properties(station_cli PROPERTIES LABELS "integration;lcm" TIMEOUT 120)
