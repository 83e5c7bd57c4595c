# SPDX-License-Identifier: MIT
# sim/missions/cloud: the cloud mission of thesis chapter 1 assembled: three UAVs' flight and
# firmware, the mapper and the planner under DSAAM, in process or one process per node
# (cloud_run), and its report against the true wind (cloud_report); the commands
# `skyobs cloud` and `skyobs batch`. The replay of its log is the ground station's
# (ground_station/station, `skyobs replay`).
skyobs_add_library(skyobs_cloud_mission ALIAS skyobs::cloud_mission
  SOURCES
    src/cloud_mission.cpp
    src/cloud_run.cpp
    src/cloud_report.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::mission yaml-cpp Eigen3::Eigen nlohmann_json::nlohmann_json dsaam::dsaam
              skyobs::msgs skyobs::sim_wind skyobs::cloud_station
  PRIVATE_DEPS skyobs::sim_flight_sim_node skyobs::firmware_node skyobs::mapper_node
               skyobs::planner_node skyobs::sim_random skyobs::util fmt::fmt)

# `skyobs cloud --transport NAME`: the transports of this build (dsaam::transports).
skyobs_add_command(cloud SOURCES tools/cloud_command.cpp
  DEPS skyobs::cloud_mission dsaam::transports skyobs::util CLI11::CLI11 fmt::fmt)
target_compile_definitions(skyobs-cloud PRIVATE SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")


# The thesis' comparison of scenarios from a batch's reports (skyobs batch's summary).
skyobs_add_library(skyobs_cloud_batch ALIAS skyobs::cloud_batch
  SOURCES src/batch_comparison.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS skyobs::util fmt::fmt)

skyobs_add_command(batch SOURCES tools/batch_command.cpp
  DEPS skyobs::mission skyobs::cloud_batch skyobs::util CLI11::CLI11 fmt::fmt
       nlohmann_json::nlohmann_json)
add_dependencies(skyobs-batch skyobs-cloud)
# The default mission file, skyobs cloud's: the batch reads it before any run to check it.
target_compile_definitions(skyobs-batch PRIVATE SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The figure scripts sit beside the commands, which find them there.
configure_file(tools/plot_cloud.py ${CMAKE_BINARY_DIR}/tools/plot_cloud.py COPYONLY)
configure_file(tools/plot_batch.py ${CMAKE_BINARY_DIR}/tools/plot_batch.py COPYONLY)
