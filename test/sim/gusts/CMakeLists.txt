# SPDX-License-Identifier: MIT
skyobs_add_test(sim_gusts_test
  SOURCES von_karman_gusts_test.cpp gusty_path_flight_test.cpp gust_config_test.cpp
  DEPS skyobs::sim_gusts skyobs::coverage GTest::gmock
  LABELS unit SANITIZED)
