# SPDX-License-Identifier: MIT
# Open-loop execution of (R, P_in) plans with refusal rules and a safe loiter default, and a
# path-following mode (L1 guidance on a Dubins path, crop mission); the Dubins path geometry
# (dubins.hpp) that coverage plans and the simulated flights share.
skyobs_add_library(skyobs_executor ALIAS skyobs::executor
  SOURCES src/trajectory_executor.cpp src/path_follower.cpp src/dubins.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::aircraft)
