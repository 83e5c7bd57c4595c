# SPDX-License-Identifier: MIT
skyobs_add_test(sim_coverage_test
  SOURCES dubins_test.cpp coverage_planner_test.cpp coverage_mission_test.cpp
  DEPS skyobs::sim_coverage skyobs::sim_random
  LABELS unit SANITIZED)
target_compile_definitions(sim_coverage_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

skyobs_add_test(sim_coverage_msgs_test
  SOURCES coverage_plan_message_test.cpp
  DEPS skyobs::sim_coverage_msgs
  LABELS unit)
