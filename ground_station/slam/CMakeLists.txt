# SPDX-License-Identifier: MIT
# skyobs::slam: the ORB-style monocular graph SLAM of the crop mission (thesis 3.3, 3.5.1:
# a fork of ORB-SLAM2), run as deterministic steps (the global BA after a loop may solve on a
# thread of its own, merged at a keyframe fixed by the data). Transport-free.
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d)
find_package(Ceres REQUIRED)

skyobs_add_library(skyobs_slam ALIAS skyobs::slam
  SOURCES
    src/pinhole_camera.cpp
    src/frame.cpp
    src/orb_extractor.cpp
    src/geometry.cpp
    src/map.cpp
    src/matcher.cpp
    src/initializer.cpp
    src/optimizer.cpp
    src/local_mapper.cpp
    src/monocular_slam.cpp
    src/trajectory_error.cpp
    src/tum_trajectory.cpp
    src/vocabulary.cpp
    src/sim3.cpp
    src/loop_closer.cpp
    src/global_bundle_adjustment.cpp
    src/edge_features.cpp
    src/stage_times.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::math opencv_core opencv_features2d Ceres::ceres
  PRIVATE_DEPS opencv_imgproc opencv_calib3d Threads::Threads)
# The committed vocabulary (data/orb_vocabulary.bin) is found through this directory.
target_compile_definitions(skyobs_slam PRIVATE SKYOBS_SLAM_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The benchmarks and the vocabulary trainer that fly over the simulated world are the crop
# mission's (sim/missions/crop): the SLAM itself never links the simulation.
if(SKYOBS_BUILD_BENCH)
  # The pose-only optimisation's cost per call on synthetic matches (the tracking's stage).
  skyobs_add_executable(pose_bench
    SOURCES bench/pose_bench.cpp
    DEPS skyobs::slam)
  # The global bundle adjustment of a whole mission's map (synthetic), per linear solver.
  skyobs_add_executable(global_ba_bench
    SOURCES bench/global_ba_bench.cpp
    DEPS skyobs::slam)
endif()

# gs/slam: MonocularSlam wired to DSAAM flows (camera_image_t in; keyframe_t and
# covisibility_graph_t out). The library above stays transport-free.
skyobs_add_library(skyobs_slam_node ALIAS skyobs::slam_node
  SOURCES src/slam_node.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::slam dsaam::dsaam skyobs::msgs
  PRIVATE_DEPS opencv_imgproc)
