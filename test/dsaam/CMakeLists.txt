# SPDX-License-Identifier: MIT
skyobs_add_test(dsaam_test
  SOURCES node_test.cpp contract_test.cpp
  DEPS dsaam::dsaam GTest::gmock
  LABELS unit SANITIZED)

skyobs_add_test(dsaam_determinism_test
  SOURCES determinism_test.cpp planets_test.cpp
  DEPS dsaam::apps
  LABELS integration)

skyobs_add_test(dsaam_apps_test
  SOURCES topology_spec_test.cpp
  DEPS dsaam::apps GTest::gmock
  LABELS unit)
target_compile_definitions(dsaam_apps_test PRIVATE SKYOBS_BIN="$<TARGET_FILE:skyobs>")
add_dependencies(dsaam_apps_test skyobs)
