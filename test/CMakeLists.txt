# SPDX-License-Identifier: MIT
# GoogleTest suites mirroring the source tree; each folder declares its tests with
# skyobs_add_test() (cmake/SkyobsHelpers.cmake).
foreach(dir msgs dsaam firmware sim ground_station)
  if(dir IN_LIST SKYOBS_PARTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
