# SPDX-License-Identifier: MIT
skyobs_add_test(sim_flight_test
  SOURCES flight_truth_test.cpp
  DEPS skyobs::sim_flight GTest::gmock
  LABELS unit SANITIZED)
