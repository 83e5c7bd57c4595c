# SPDX-License-Identifier: MIT
# ground_station/bridge_ros: the ground-station operator's view of the cloud
# mission in rviz. Built only with SKYOBS_WITH_ROS (cmake/SkyobsOptions.cmake finds roscpp).
#   skyobs::bridge_ros   CloudView, GpMapView: decoded flows -> ROS messages, no transport
#   skyobs-bridge_ros    `skyobs bridge_ros --lcm-url URL | --log FILE`: publishes them
# roscpp is ROS::roscpp (cmake/SkyobsOptions.cmake); the message packages' catkin-style
# configs (<pkg>_INCLUDE_DIRS, <pkg>_LIBRARIES) join it here in one interface target, their
# headers as SYSTEM headers so that -Werror holds our code only. They may be missing on a
# partial ROS install: then the bridge is off (with a message), never a broken build.
set(_skyobs_bridge_missing "")
foreach(pkg rosgraph_msgs tf2_msgs geometry_msgs nav_msgs sensor_msgs visualization_msgs octomap)
  find_package(${pkg} QUIET)
  if(NOT ${pkg}_FOUND)
    list(APPEND _skyobs_bridge_missing ${pkg})
  endif()
endforeach()
if(_skyobs_bridge_missing)
  message(STATUS "skyobs: bridge_ros off: not found: ${_skyobs_bridge_missing}")
  return()
endif()

add_library(skyobs_ros1 INTERFACE)
target_include_directories(skyobs_ros1 SYSTEM INTERFACE
  ${rosgraph_msgs_INCLUDE_DIRS} ${tf2_msgs_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS}
  ${nav_msgs_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${visualization_msgs_INCLUDE_DIRS}
  ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(skyobs_ros1 INTERFACE ROS::roscpp ${OCTOMAP_LIBRARIES})
add_library(skyobs::ros1 ALIAS skyobs_ros1)

skyobs_add_library(skyobs_bridge_ros ALIAS skyobs::bridge_ros
  SOURCES src/gp_map_view.cpp src/cloud_view.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::ros1 skyobs::msgs skyobs::aircraft skyobs::planner_gp Eigen3::Eigen
  PRIVATE_DEPS skyobs::fleet_planner skyobs::link dsaam::dsaam)

skyobs_add_command(bridge_ros SOURCES tools/bridge_command.cpp
  DEPS skyobs::bridge_ros skyobs::mission dsaam::lcm PkgConfig::LCM CLI11::CLI11)

# roslaunch starts only executables of ROS packages, and passes them __name:= and __log:=
# arguments. build/ros/skyobs is that package: a package.xml and wrappers that drop those
# arguments and run `skyobs ...` or lcm-logplayer. launch/cloud_mission.launch uses it with
#   ROS_PACKAGE_PATH=<build>/ros:$ROS_PACKAGE_PATH roslaunch launch/cloud_mission.launch
set(SKYOBS_ROS_PACKAGE_DIR ${CMAKE_BINARY_DIR}/ros/skyobs CACHE INTERNAL "")
find_program(LCM_LOGPLAYER lcm-logplayer)
configure_file(package.xml.in ${SKYOBS_ROS_PACKAGE_DIR}/package.xml @ONLY)
set(SKYOBS_WRAPPED ${CMAKE_BINARY_DIR}/tools/skyobs)
configure_file(ros_wrapper.sh.in ${SKYOBS_ROS_PACKAGE_DIR}/skyobs @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
set(SKYOBS_WRAPPED ${LCM_LOGPLAYER})
configure_file(ros_wrapper.sh.in ${SKYOBS_ROS_PACKAGE_DIR}/lcm_logplayer @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
