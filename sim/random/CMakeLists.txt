# SPDX-License-Identifier: MIT
skyobs_add_library(sim_random ALIAS skyobs::sim_random
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::math)
