# SPDX-License-Identifier: MIT
# GoogleTest suites mirroring the source tree; each folder declares its tests with
# skyobs_add_test() (cmake/SkyobsHelpers.cmake).
if(SKYOBS_WITH_ROS)
  add_subdirectory(support)  # what the ROS tests of several parts share
endif()
foreach(dir msgs dsaam common firmware ground_station sim)
  if(dir IN_LIST SKYOBS_PARTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# CI smoke-runs the benchmarks (figures printed, nothing timed).
add_test(NAME bench_smoke COMMAND ${PROJECT_SOURCE_DIR}/tools/run-benchmarks ${CMAKE_BINARY_DIR} --smoke)
set_tests_properties(bench_smoke PROPERTIES LABELS "bench;integration" TIMEOUT 300)

# The parts' dependency rule (cmake/SkyobsLayering.cmake): forbidden links fail the
# configuration naming both targets; and the flight and station software configures without
# the simulation.
add_test(NAME layering_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmake/layering_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering_check PROPERTIES LABELS "unit" TIMEOUT 120)
add_test(NAME parts_configure_without_sim
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmake/parts_configure_test.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/parts_without_sim)
set_tests_properties(parts_configure_without_sim PROPERTIES LABELS "integration" TIMEOUT 300)
# One instruction set by default, and the portable one named where it cannot run.
add_test(NAME x86_level_configure
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmake/x86_level_test.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/x86_level)
set_tests_properties(x86_level_configure PROPERTIES LABELS "integration" TIMEOUT 300)

# The decoders' fuzz targets (their corpora replayed as tests; libFuzzer binaries in the
# fuzz build).
if("ground_station" IN_LIST SKYOBS_PARTS)
  add_subdirectory(fuzz)
endif()
