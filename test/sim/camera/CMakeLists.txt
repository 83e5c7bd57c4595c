# SPDX-License-Identifier: MIT
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)

skyobs_add_test(sim_camera_test
  SOURCES down_camera_test.cpp scene_config_test.cpp
  DEPS skyobs::sim_camera opencv_imgproc opencv_imgcodecs opencv_features2d opencv_calib3d
       GTest::gmock
  LABELS unit)

skyobs_add_test(sim_camera_cli_test
  SOURCES camera_cli_test.cpp
  DEPS opencv_core opencv_imgcodecs
  LABELS integration)
target_include_directories(sim_camera_cli_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(sim_camera_cli_test PRIVATE SKYOBS_CAMERA_BIN="$<TARGET_FILE:skyobs-camera>")
add_dependencies(sim_camera_cli_test skyobs-camera)

# `skyobs crop --fly-only` is tested with the command, in test/sim/missions/crop.
