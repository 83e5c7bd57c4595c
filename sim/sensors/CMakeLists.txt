# SPDX-License-Identifier: MIT
# sim/sensors: seeded sensor models of one aircraft (GPS, airspeed, attitude, battery).
skyobs_add_library(sim_sensors ALIAS skyobs::sim_sensors
  SOURCES src/sensor_suite.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::sim_random
  PRIVATE_DEPS fmt::fmt)
