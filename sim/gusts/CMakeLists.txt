# SPDX-License-Identifier: MIT
# sim/gusts: von Karman turbulence (MIL-F-8785C) perturbing the crop mission's flight
# (thesis 3.5.1), and the kinematic gusty flight along a Dubins path. The closed-loop flight
# with the firmware's path follower in the loop is the crop mission's (sim/missions/crop).
skyobs_add_library(sim_gusts ALIAS skyobs::sim_gusts
  SOURCES
    src/von_karman_gusts.cpp
    src/gusty_path_flight.cpp
    src/gust_config.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::executor skyobs::config
  PRIVATE_DEPS skyobs::sim_random)
