# SPDX-License-Identifier: MIT
skyobs_add_test(coverage_test
  SOURCES coverage_planner_test.cpp coverage_mission_test.cpp
  DEPS skyobs::coverage GTest::gmock
  LABELS unit SANITIZED)
target_compile_definitions(coverage_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

skyobs_add_test(coverage_msgs_test
  SOURCES coverage_plan_message_test.cpp
  DEPS skyobs::coverage_msgs
  LABELS unit)
