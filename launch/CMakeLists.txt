# SPDX-License-Identifier: MIT
# launch/: mission configs (YAML), roslaunch files and rviz configs. Nothing to build;
# the source path is handed to programs and tests as SKYOBS_LAUNCH_DIR.
set(SKYOBS_LAUNCH_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")
