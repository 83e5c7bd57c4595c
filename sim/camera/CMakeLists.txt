# SPDX-License-Identifier: MIT
# sim/camera: the down-looking camera of the crop mission (thesis 3.5.1), rendering the
# ground plane of sim/ground through the homography of its pose; `skyobs camera`.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)

skyobs_add_library(sim_camera ALIAS skyobs::sim_camera
  SOURCES
    src/down_camera.cpp
    src/scene_config.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::sim_ground Eigen3::Eigen opencv_core skyobs::config
  PRIVATE_DEPS opencv_imgproc)

skyobs_add_command(camera
  SOURCES tools/camera_main.cpp
  DEPS skyobs::sim_camera CLI11::CLI11 opencv_imgcodecs)

if(SKYOBS_BUILD_BENCH)
  skyobs_add_executable(sim_camera_bench
    SOURCES bench/camera_bench.cpp
    DEPS skyobs::sim_camera skyobs::sim_random)
endif()

# `skyobs crop` (and its --fly-only mode) is the crop mission's command
# (sim/missions/crop/tools/crop_command.cpp).
