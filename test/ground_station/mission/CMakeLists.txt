# SPDX-License-Identifier: MIT
# skyobs::mission (ground_station/mission): the cloud mission file and the mission's LCM log.
skyobs_add_test(mission_unit_test
  SOURCES cloud_config_test.cpp flow_log_test.cpp
  DEPS skyobs::mission dsaam::lcm skyobs::msgs
  LABELS unit)
target_compile_definitions(mission_unit_test PRIVATE
  SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
