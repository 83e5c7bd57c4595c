# SPDX-License-Identifier: MIT
# ground_station/station: the live ground station against real vehicles. live_inbox: what
# it takes from them over plain (optionally signed) LCM, checked, and who is stale.
skyobs_add_library(skyobs_station ALIAS skyobs::station
  SOURCES src/live_inbox.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::msgs skyobs::link)

# The cloud mission's ground station (mapper and planner nodes) from its mission file: what
# the simulated mission and the live station both run.
skyobs_add_library(skyobs_cloud_station ALIAS skyobs::cloud_station
  SOURCES src/cloud_station.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::mission dsaam::dsaam
  PRIVATE_DEPS skyobs::mapper_node skyobs::planner_node skyobs::math)

# The live ground station (mapper and planner at wall time against vehicles over plain LCM)
# and `skyobs station --live`. It links no simulator.
skyobs_add_library(skyobs_live_station ALIAS skyobs::live_station
  SOURCES src/live_station.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::station skyobs::mission
  PRIVATE_DEPS skyobs::cloud_station skyobs::util dsaam::dsaam PkgConfig::LCM fmt::fmt
               nlohmann_json::nlohmann_json)
# The replay of a recorded mission or live run through this build's ground station, and
# `skyobs replay`.
skyobs_add_library(skyobs_station_replay ALIAS skyobs::station_replay
  SOURCES src/replay.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::mission
  PRIVATE_DEPS skyobs::cloud_station skyobs::msgs dsaam::dsaam)
skyobs_add_command(replay SOURCES tools/replay_command.cpp
  DEPS skyobs::station_replay skyobs::mission skyobs::util CLI11::CLI11 nlohmann_json::nlohmann_json)
skyobs_add_command(station SOURCES tools/station_command.cpp
  DEPS skyobs::live_station skyobs::link skyobs::mission skyobs::util CLI11::CLI11 fmt::fmt)
