# SPDX-License-Identifier: MIT
# skyobs::slam (ground_station/slam): features, map and covisibility, two-view
# initialisation, optimisation, trajectory error, and whole sequences rendered by sim/camera.
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d)

# The suites fly rendered sequences over the simulated world (sim/camera, sim/gusts): they
# are built with the sim part only.
if(NOT TARGET skyobs::sim_camera)
  message(STATUS "skyobs: the SLAM's tests are off: they need sim in SKYOBS_PARTS")
  return()
endif()
set(slam_test_deps skyobs::slam skyobs::sim_camera skyobs::sim_gusts skyobs::coverage opencv_imgproc)

skyobs_add_test(slam_test
  SOURCES
    pinhole_camera_test.cpp
    orb_extractor_test.cpp
    map_test.cpp
    local_mapper_test.cpp
    geometry_test.cpp
    initializer_test.cpp
    optimizer_test.cpp
    trajectory_error_test.cpp
    tum_trajectory_test.cpp
    vocabulary_test.cpp
    sim3_test.cpp
    edge_features_test.cpp
  DEPS ${slam_test_deps}
  LABELS unit SANITIZED)
target_compile_definitions(slam_test PRIVATE SKYOBS_SLAM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The global bundle adjustment as a job on its own thread, beside the tracking.
skyobs_add_test(slam_global_bundle_adjustment_test
  SOURCES global_bundle_adjustment_test.cpp
  DEPS skyobs::slam
  LABELS unit SANITIZED THREAD_SANITIZED)

# Whole rendered flights through the SLAM (about 15-20 s each).
skyobs_add_test(slam_sequence_test
  SOURCES monocular_slam_test.cpp
  DEPS ${slam_test_deps}
  LABELS integration slow)
target_compile_definitions(slam_sequence_test PRIVATE
  SKYOBS_SLAM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The committed vocabulary against its recipe (12 CPU s), and place recognition on rendered
# crop fields.
skyobs_add_test(slam_place_recognition_test
  SOURCES place_recognition_test.cpp
  DEPS ${slam_test_deps}
  LABELS integration slow)
target_include_directories(slam_place_recognition_test PRIVATE ${PROJECT_SOURCE_DIR}/sim/missions/crop/tools)

# A rendered rectangle that returns over its start: loop detection, Sim3, correction (~1 min).
skyobs_add_test(slam_loop_closing_test
  SOURCES loop_closing_test.cpp
  DEPS ${slam_test_deps}
  LABELS integration slow)

# gs/slam on DSAAM flows: decoding, bad messages, a pose jump, the output flows (~5 s).
skyobs_add_test(slam_node_test
  SOURCES slam_node_test.cpp
  DEPS ${slam_test_deps} skyobs::slam_node
  LABELS integration)
