# SPDX-License-Identifier: MIT
# ground_station/: see DESIGN.md for what belongs here. One folder per component, each a
# library target (skyobs_add_library) plus, where it runs as a process, a small node.
add_subdirectory(gp)           # skyobs::gp, the wind GPs of thesis 1.2, and `skyobs gp`
add_subdirectory(mapper_node)  # skyobs::mapper, skyobs::mapper_node: gs/mapper
add_subdirectory(planner)      # skyobs::planner, planner_gp, fleet_planner, planner_node; `skyobs plan`
add_subdirectory(mission)      # skyobs::mission: the missions assembled; `skyobs cloud`, `replay`, `batch`
add_subdirectory(slam)         # skyobs::slam, the ORB-style monocular SLAM of thesis 3.3
add_subdirectory(error_model)  # skyobs::error_model, the learned relative error of thesis 3.3.3-3.5 (issue 13)
if(SKYOBS_WITH_ROS)
  add_subdirectory(bridge_ros)  # skyobs::bridge_ros, `skyobs bridge_ros`: the mission in rviz (issue 10)
endif()
