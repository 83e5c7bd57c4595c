# SPDX-License-Identifier: MIT
# sim/coverage: the Dubins boustrophedon coverage planner of the crop mission (thesis 3.5.1).
skyobs_add_library(sim_coverage ALIAS skyobs::sim_coverage
  SOURCES
    src/dubins.cpp
    src/coverage_planner.cpp
    src/coverage_mission.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp skyobs::sim_config)

# The plan as the coverage_plan_t message, apart so the planner itself needs no LCM.
skyobs_add_library(sim_coverage_msgs ALIAS skyobs::sim_coverage_msgs
  SOURCES src/coverage_plan_message.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::sim_coverage skyobs::msgs)
