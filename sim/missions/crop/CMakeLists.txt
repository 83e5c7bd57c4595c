# SPDX-License-Identifier: MIT
# sim/missions/crop: the crop mission of thesis chapter 3 assembled: the coverage plan flown
# through the gusts with the firmware's path follower in the loop (guided_path_flight), the
# camera and gs/slam under DSAAM, the report and the error-model snapshots; the commands
# `skyobs crop` (and `skyobs crop --fly-only`) and `skyobs errmodel dataset`.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Ceres REQUIRED)
# What the mission flies: its file and the closed-loop flight along the coverage path. A
# library of its own so that the flight's tests (sanitized too) need not build the rest.
skyobs_add_library(skyobs_crop_flight ALIAS skyobs::crop_flight
  SOURCES
    src/guided_path_flight.cpp
    src/crop_mission_file.cpp
    src/crop_slam_config.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::slam skyobs::sim_gusts skyobs::sim_camera skyobs::coverage skyobs::aircraft
              skyobs::executor skyobs::config Eigen3::Eigen)

skyobs_add_library(skyobs_crop_mission ALIAS skyobs::crop_mission
  SOURCES
    src/crop_mission.cpp
    src/crop_snapshot.cpp
    src/errmodel_dataset.cpp
    src/opencv_threads.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::crop_flight skyobs::slam skyobs::error_model skyobs::sim_gusts
              skyobs::sim_camera skyobs::coverage skyobs::aircraft skyobs::executor dsaam::dsaam
              skyobs::config nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE_DEPS skyobs::slam_node skyobs::sim_random skyobs::msgs skyobs::util fmt::fmt
               opencv_core)

skyobs_add_command(crop SOURCES tools/crop_command.cpp
  DEPS skyobs::crop_mission skyobs::sim_camera skyobs::coverage skyobs::sim_gusts
       skyobs::sim_random skyobs::util CLI11::CLI11 fmt::fmt opencv_imgcodecs)
target_compile_definitions(skyobs-crop PRIVATE SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(skyobs-crop PRIVATE dsaam::transports skyobs::build_info)

# The crop mission's nodes one per process, which `skyobs node NAME --mission CROP.yaml` runs
# (so that skyobs-node, which the cloud mission needs, does not link the SLAM).
skyobs_add_command(node-crop SOURCES tools/crop_node_command.cpp
  DEPS skyobs::crop_mission dsaam::transports skyobs::util skyobs::build_info CLI11::CLI11
       fmt::fmt nlohmann_json::nlohmann_json)
# `skyobs crop --transport lcm` starts the camera as `skyobs node camera`.
add_dependencies(skyobs-crop skyobs-node skyobs-node-crop)
configure_file(tools/plot_crop.py ${CMAKE_BINARY_DIR}/tools/plot_crop.py COPYONLY)

# `skyobs errmodel dataset`, which skyobs-errmodel runs for its `dataset` subcommand.
skyobs_add_command(errmodel-dataset SOURCES tools/errmodel_dataset_command.cpp
  DEPS skyobs::crop_mission skyobs::util CLI11::CLI11 fmt::fmt)
target_compile_definitions(skyobs-errmodel-dataset PRIVATE SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Retrains ground_station/slam/data/orb_vocabulary.bin from rendered crop fields
# (tools/vocabulary_recipe.hpp).
skyobs_add_executable(slam_train_vocabulary
  SOURCES tools/train_vocabulary.cpp
  DEPS skyobs::slam skyobs::sim_camera)
target_include_directories(slam_train_vocabulary PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools)

# Figures of the SLAM on a rendered flight (frames per CPU second, ATE), and ORB extraction's
# cost per image for the default settings and variants of them.
if(SKYOBS_BUILD_BENCH)
  skyobs_add_executable(slam_bench
    SOURCES bench/slam_bench.cpp
    DEPS skyobs::slam skyobs::sim_camera skyobs::sim_gusts skyobs::coverage)
  skyobs_add_executable(orb_bench
    SOURCES bench/orb_bench.cpp
    DEPS skyobs::slam skyobs::sim_camera skyobs::sim_gusts skyobs::coverage)
endif()
