# SPDX-License-Identifier: MIT
# skyobs::bridge_ros and `skyobs bridge_ros`. Every test carries the label `ros`.
if(NOT TARGET skyobs_bridge_ros)
  return()  # off: a ROS package is missing (see ground_station/bridge_ros/CMakeLists.txt)
endif()
skyobs_add_test(bridge_ros_unit_test
  SOURCES cloud_view_test.cpp
  DEPS skyobs::bridge_ros skyobs::link dsaam::dsaam
  LABELS unit ros)

# The tests below show missions that `skyobs cloud` flies: they need the sim part.
if(NOT TARGET skyobs-cloud)
  message(STATUS "skyobs: the bridge's mission tests are off: they need sim in SKYOBS_PARTS")
  return()
endif()

# A roscore of its own on a free port, the small cloud mission recorded, the bridge
# replaying it (from the file, and live over LCM from lcm-logplayer), a roscpp checker.
skyobs_add_test(bridge_ros_topics_test
  SOURCES bridge_topics_test.cpp
  DEPS skyobs_test_ros_master skyobs::ros1 skyobs::mission skyobs::msgs dsaam::lcm PkgConfig::LCM
  LABELS integration ros
  TIMEOUT 120)
target_compile_definitions(bridge_ros_topics_test PRIVATE
  SKYOBS_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools"
  SKYOBS_SMALL_CONFIG="${PROJECT_SOURCE_DIR}/test/sim/missions/cloud/cloud_small.yaml")
add_dependencies(bridge_ros_topics_test skyobs-bridge_ros skyobs-cloud skyobs-station)

# rviz under Xvfb with launch/cloud.rviz, started by launch/cloud_mission.launch on a
# recorded mission; the screenshot (xwd, netpbm) must show the box and the UAVs. The PNG is
# kept in the build tree: test/ground_station/bridge_ros/cloud_rviz.png.
add_test(NAME bridge_ros_rviz_screenshot
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rviz_screenshot_test.sh
                 ${CMAKE_BINARY_DIR}/tools ${SKYOBS_ROS_PACKAGE_DIR}/.. ${SKYOBS_LAUNCH_DIR}
                 ${PROJECT_SOURCE_DIR}/test/sim/missions/cloud/cloud_small.yaml
                 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(bridge_ros_rviz_screenshot PROPERTIES LABELS "slow;ros;integration" TIMEOUT 180)
