# SPDX-License-Identifier: MIT
# ground_station/mission: the missions assembled from the parts (DESIGN.md, data flow):
# config, DSAAM assembly, recorder (LCM log), report; and the commands `skyobs cloud`,
# `skyobs replay`, `skyobs batch`.
skyobs_add_library(skyobs_mission ALIAS skyobs::mission
  SOURCES
    src/cloud_config.cpp
    src/cloud_mission.cpp
    src/cloud_run.cpp
    src/cloud_report.cpp
    src/cloud_replay.cpp
    src/flow_log.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS yaml-cpp Eigen3::Eigen nlohmann_json::nlohmann_json dsaam::dsaam dsaam::lcm
              skyobs::msgs skyobs::sim_wind
  PRIVATE_DEPS skyobs::sim_flight_sim_node skyobs::firmware_node skyobs::mapper_node
               skyobs::planner_node skyobs::sim_random fmt::fmt)

# `skyobs cloud --transport dds`, when Cyclone DDS was found (SKYOBS_WITH_DDS).
if(TARGET dsaam::dds)
  target_link_libraries(skyobs_mission PRIVATE dsaam::dds)
  target_compile_definitions(skyobs_mission PRIVATE SKYOBS_MISSION_WITH_DDS)
endif()

skyobs_add_command(cloud SOURCES tools/cloud_command.cpp
  DEPS skyobs::mission CLI11::CLI11 fmt::fmt)
target_compile_definitions(skyobs-cloud PRIVATE SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

skyobs_add_command(replay SOURCES tools/replay_command.cpp
  DEPS skyobs::mission CLI11::CLI11)

skyobs_add_command(batch SOURCES tools/batch_command.cpp
  DEPS skyobs::mission CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
add_dependencies(skyobs-batch skyobs-cloud)

# The figure scripts sit beside the commands, which find them there.
configure_file(tools/plot_cloud.py ${CMAKE_BINARY_DIR}/tools/plot_cloud.py COPYONLY)
configure_file(tools/plot_batch.py ${CMAKE_BINARY_DIR}/tools/plot_batch.py COPYONLY)

# The crop mission (thesis chapter 3): coverage flight, camera and gs/slam under DSAAM, report,
# error-model snapshots; `skyobs crop` (and `skyobs crop --fly-only`, the flight alone).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Ceres REQUIRED)
skyobs_add_library(skyobs_crop_mission ALIAS skyobs::crop_mission
  SOURCES
    src/crop_mission.cpp
    src/crop_slam_config.cpp
    src/crop_snapshot.cpp
    src/errmodel_dataset.cpp
    src/opencv_threads.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::slam skyobs::error_model dsaam::dsaam nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE_DEPS skyobs::slam_node skyobs::sim_camera skyobs::sim_coverage skyobs::sim_gusts skyobs::sim_random
               skyobs::msgs yaml-cpp fmt::fmt opencv_core)

skyobs_add_command(crop SOURCES tools/crop_command.cpp
  DEPS skyobs::crop_mission skyobs::sim_camera skyobs::sim_coverage skyobs::sim_gusts skyobs::sim_random
       CLI11::CLI11 yaml-cpp fmt::fmt opencv_imgcodecs)
target_compile_definitions(skyobs-crop PRIVATE SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
configure_file(tools/plot_crop.py ${CMAKE_BINARY_DIR}/tools/plot_crop.py COPYONLY)
