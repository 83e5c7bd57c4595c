# SPDX-License-Identifier: MIT
# sim/node: the simulated flight of one UAV (truth + sensors), and its DSAAM wiring.
skyobs_add_library(sim_flight_sim ALIAS skyobs::sim_flight_sim
  SOURCES src/flight_sim.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::sim_flight skyobs::sim_sensors skyobs::msgs
  PRIVATE_DEPS skyobs::sim_random fmt::fmt)
skyobs_add_library(sim_flight_sim_node ALIAS skyobs::sim_flight_sim_node
  SOURCES src/flight_sim_node.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::sim_flight_sim dsaam::dsaam)
