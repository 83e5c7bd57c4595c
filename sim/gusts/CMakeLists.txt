# SPDX-License-Identifier: MIT
# sim/gusts: von Karman turbulence (MIL-F-8785C) perturbing the crop mission's flight
# (thesis 3.5.1), and the kinematic gusty flight along a coverage path.
skyobs_add_library(sim_gusts ALIAS skyobs::sim_gusts
  SOURCES
    src/von_karman_gusts.cpp
    src/gusty_path_flight.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::sim_coverage
  PRIVATE_DEPS skyobs::sim_random)
