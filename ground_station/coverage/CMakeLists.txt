# SPDX-License-Identifier: MIT
# ground_station/coverage: the Dubins boustrophedon coverage planner of the crop mission
# (thesis 3.5.1) and the coverage section of its mission files.
skyobs_add_library(skyobs_coverage ALIAS skyobs::coverage
  SOURCES
    src/coverage_planner.cpp
    src/coverage_mission.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::executor skyobs::config)

# The plan as the coverage_plan_t message, apart so the planner itself needs no LCM.
skyobs_add_library(skyobs_coverage_msgs ALIAS skyobs::coverage_msgs
  SOURCES src/coverage_plan_message.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::coverage skyobs::msgs)
