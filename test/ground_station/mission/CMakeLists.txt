# SPDX-License-Identifier: MIT
# skyobs::mission (ground_station/mission): config, recorder, the cloud mission end to end,
# its report and replay; the commands' checks (skyobs cloud, replay, batch).
skyobs_add_test(mission_unit_test
  SOURCES cloud_config_test.cpp flow_log_test.cpp
  DEPS skyobs::mission
  LABELS unit)
target_compile_definitions(mission_unit_test PRIVATE
  SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

skyobs_add_test(mission_cloud_test
  SOURCES cloud_mission_test.cpp
  DEPS skyobs::mission
  LABELS integration
  TIMEOUT 600)
target_compile_definitions(mission_cloud_test PRIVATE
  SKYOBS_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The commands as users run them: same bytes in process, over LCM (one process per node)
# and three missions at once; replay; bad configs; batch resume.
add_test(NAME mission_cloud_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cloud_cli_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(mission_cloud_cli PROPERTIES LABELS "integration;lcm" TIMEOUT 900)

# `skyobs cloud --transport dds`: the same bytes over Cyclone DDS (built when DDS is found).
if(TARGET dsaam::dds)
  add_test(NAME mission_cloud_dds
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cloud_dds_test.sh ${CMAKE_BINARY_DIR}/tools
                   ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(mission_cloud_dds PROPERTIES LABELS "integration;dds" TIMEOUT 600)
endif()

# The crop missions' `slam:` section (issue 12: SLAM experiments without a build).
skyobs_add_test(mission_crop_unit_test
  SOURCES crop_slam_config_test.cpp
  DEPS skyobs::crop_mission
  LABELS unit)
target_compile_definitions(mission_crop_unit_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

# OpenCV's process-wide thread count under concurrent crop missions (errmodel dataset --jobs).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
skyobs_add_test(mission_opencv_threads_test
  SOURCES opencv_threads_test.cpp
  DEPS skyobs::crop_mission opencv_core opencv_imgproc
  LABELS unit)
target_include_directories(mission_opencv_threads_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The crop mission (issue 12): RunCropMission on a short flight twice (report, snapshots,
# same bits under another executor; ~20 s), and `skyobs crop` as users run it (~15 s).
skyobs_add_test(mission_crop_test
  SOURCES crop_mission_test.cpp
  DEPS skyobs::crop_mission
  LABELS integration slow)
target_compile_definitions(mission_crop_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
skyobs_add_test(mission_crop_cli_test
  SOURCES crop_cli_test.cpp
  DEPS opencv_core opencv_imgcodecs
  LABELS integration slow)
target_include_directories(mission_crop_cli_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(mission_crop_cli_test PRIVATE SKYOBS_CROP_BIN="$<TARGET_FILE:skyobs-crop>"
                                                          SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")
add_dependencies(mission_crop_cli_test skyobs-crop)

# The error model's dataset from crop missions (issue 13, `skyobs errmodel dataset`): two
# short runs, made again alone and resumed (~30 s).
skyobs_add_test(mission_errmodel_dataset_test
  SOURCES errmodel_dataset_test.cpp
  DEPS skyobs::crop_mission
  LABELS integration slow)
target_compile_definitions(mission_errmodel_dataset_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")
