# SPDX-License-Identifier: MIT
# Optional parts: on when their packages are found, off (with a message) otherwise, so a
# machine without ROS or Cyclone DDS still gets a clean build of everything else.
if(SKYOBS_WITH_ROS)
  find_package(roscpp QUIET)
  if(NOT roscpp_FOUND)
    message(STATUS "skyobs: ROS 1 not found; the ROS bridge and transport are off")
    set(SKYOBS_WITH_ROS OFF CACHE BOOL "" FORCE)
  endif()
endif()
if(SKYOBS_WITH_DDS)
  find_package(CycloneDDS QUIET)
  if(NOT CycloneDDS_FOUND)
    message(STATUS "skyobs: Cyclone DDS not found; the DDS transport is off")
    set(SKYOBS_WITH_DDS OFF CACHE BOOL "" FORCE)
  endif()
endif()
message(STATUS "skyobs: ROS 1 ${SKYOBS_WITH_ROS}, DDS ${SKYOBS_WITH_DDS}, sanitizers '${SKYOBS_SANITIZE}'")
