# SPDX-License-Identifier: MIT
skyobs_add_test(sim_flight_sim_test
  SOURCES flight_sim_node_test.cpp
  DEPS skyobs::sim_flight_sim_node skyobs::sim_wind GTest::gmock
  LABELS integration)
