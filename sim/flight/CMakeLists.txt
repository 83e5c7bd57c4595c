# SPDX-License-Identifier: MIT
# sim/flight: truth dynamics of one UAV, the Mako model (firmware/aircraft) flown through
# the true wind (sim/wind).
skyobs_add_library(sim_flight ALIAS skyobs::sim_flight
  SOURCES src/flight_truth.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::aircraft skyobs::sim_wind skyobs::sim_sensors Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
