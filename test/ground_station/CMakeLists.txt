# SPDX-License-Identifier: MIT
# Suites of ground_station/, one folder per component.
add_subdirectory(gp)
add_subdirectory(mapper_node)
add_subdirectory(planner)
add_subdirectory(mission)
add_subdirectory(coverage)
add_subdirectory(slam)
add_subdirectory(error_model)
add_subdirectory(station)
if(SKYOBS_WITH_ROS)
  add_subdirectory(bridge_ros)
endif()
