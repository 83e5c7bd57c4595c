# SPDX-License-Identifier: MIT
# ground_station/: the station's algorithms and nodes, with no world model (the build
# refuses a link to sim/). One folder per component, each a library target
# (skyobs_add_library) plus, where it runs as a process, a small node.
add_subdirectory(gp)           # skyobs::gp, the wind GPs of thesis 1.2, and `skyobs gp`
add_subdirectory(mapper_node)  # skyobs::mapper, skyobs::mapper_node: gs/mapper
add_subdirectory(planner)      # skyobs::planner, planner_gp, fleet_planner, planner_node; `skyobs plan`
add_subdirectory(mission)      # skyobs::mission: the cloud mission file and its LCM log
add_subdirectory(coverage)     # skyobs::coverage, the crop mission's coverage planner
add_subdirectory(slam)         # skyobs::slam, the ORB-style monocular SLAM of thesis 3.3
add_subdirectory(error_model)  # skyobs::error_model, the learned relative error of thesis 3.3.3-3.5
add_subdirectory(station)      # skyobs::station: the live station's inbox of vehicle messages
if(SKYOBS_WITH_ROS)
  add_subdirectory(bridge_ros)  # skyobs::bridge_ros, `skyobs bridge_ros`: the mission in rviz
endif()
