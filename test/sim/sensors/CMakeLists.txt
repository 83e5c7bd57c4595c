# SPDX-License-Identifier: MIT
skyobs_add_test(sim_sensors_test
  SOURCES sensor_suite_test.cpp gauss_markov_test.cpp
  DEPS skyobs::sim_sensors GTest::gmock
  LABELS unit SANITIZED)
