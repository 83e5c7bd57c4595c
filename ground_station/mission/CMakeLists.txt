# SPDX-License-Identifier: MIT
# ground_station/mission: what the ground station reads and writes of a cloud mission, with
# no world model: the mission file (cloud_config) and the mission's LCM log of DSAAM flows
# (flow_log). The missions themselves are assembled in sim/missions.
skyobs_add_library(skyobs_mission ALIAS skyobs::mission
  SOURCES
    src/cloud_config.cpp
    src/flow_log.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS yaml-cpp Eigen3::Eigen dsaam::dsaam
  PRIVATE_DEPS PkgConfig::LCM skyobs::config skyobs::aircraft)
