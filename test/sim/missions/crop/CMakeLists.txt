# SPDX-License-Identifier: MIT
# skyobs::crop_mission (sim/missions/crop): the closed-loop guided flight, the `slam:`
# section, the crop mission end to end and its commands.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# The closed loop: firmware path follower flying coverage paths through the gusts; flies the
# whole crop_boustrophedon mission twice (about 1 s, a few under the sanitizers).
skyobs_add_test(sim_guided_flight_test
  SOURCES guided_path_flight_test.cpp
  DEPS skyobs::crop_flight skyobs::coverage skyobs::sim_random
  LABELS integration SANITIZED)
target_compile_definitions(sim_guided_flight_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

# The five launch missions flown whole (about 3 s; not sanitized: sim_guided_flight_test runs
# the same code under the sanitizers).
skyobs_add_test(sim_guided_missions_test
  SOURCES guided_missions_test.cpp
  DEPS skyobs::crop_mission skyobs::coverage skyobs::sim_random
  LABELS integration)
target_compile_definitions(sim_guided_missions_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

# The crop mission file read whole, and its `slam:` section: SLAM experiments without a
# build.
skyobs_add_test(mission_crop_unit_test
  SOURCES crop_mission_file_test.cpp crop_slam_config_test.cpp
  DEPS skyobs::crop_mission GTest::gmock
  LABELS unit)
target_compile_definitions(mission_crop_unit_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

# OpenCV's process-wide thread count under concurrent crop missions (errmodel dataset --jobs).
skyobs_add_test(mission_opencv_threads_test
  SOURCES opencv_threads_test.cpp
  DEPS skyobs::crop_mission opencv_core opencv_imgproc
  LABELS unit)
target_include_directories(mission_opencv_threads_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The crop mission: run_crop_mission on a short flight twice (report, snapshots, same bits
# under another executor; ~20 s), and `skyobs crop` as users run it (~15 s).
skyobs_add_test(mission_crop_test
  SOURCES crop_mission_test.cpp
  DEPS skyobs::crop_mission
  LABELS integration slow
  THREAD_SANITIZED)
target_compile_definitions(mission_crop_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

skyobs_add_test(mission_crop_cli_test
  SOURCES crop_cli_test.cpp
  DEPS opencv_core opencv_imgcodecs
  LABELS integration slow)
target_include_directories(mission_crop_cli_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(mission_crop_cli_test PRIVATE SKYOBS_CROP_BIN="$<TARGET_FILE:skyobs-crop>"
                                                          SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")
add_dependencies(mission_crop_cli_test skyobs-crop)

# The error model's dataset from crop missions (`skyobs errmodel dataset`): two short runs,
# made again alone and resumed (~30 s).
skyobs_add_test(mission_errmodel_dataset_test
  SOURCES errmodel_dataset_test.cpp
  DEPS skyobs::crop_mission
  LABELS integration slow)
target_compile_definitions(mission_errmodel_dataset_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")
