# SPDX-License-Identifier: MIT
# The Mako aircraft model (thesis appendices 1.A, 1.B), shared by the firmware (executor,
# state prediction) and the simulator's truth dynamics (sim/flight).
skyobs_add_library(skyobs_aircraft ALIAS skyobs::aircraft
  SOURCES src/aircraft_model.cpp src/aircraft_params.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::config)

# `skyobs aircraft`: the closed-form trajectory of one command, as CSV.
skyobs_add_command(aircraft SOURCES cli/aircraft_command.cpp
  DEPS skyobs::aircraft CLI11::CLI11 fmt::fmt)
