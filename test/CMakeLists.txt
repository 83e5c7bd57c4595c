# SPDX-License-Identifier: MIT
# GoogleTest suites mirroring the source tree; each folder declares its tests with
# skyobs_add_test() (cmake/SkyobsHelpers.cmake).
foreach(dir msgs dsaam firmware sim ground_station)
  if(dir IN_LIST SKYOBS_PARTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# CI smoke-runs the benchmarks (figures printed, nothing timed).
add_test(NAME bench_smoke COMMAND ${PROJECT_SOURCE_DIR}/tools/run-benchmarks ${CMAKE_BINARY_DIR} --smoke)
set_tests_properties(bench_smoke PROPERTIES LABELS "bench;integration" TIMEOUT 300)
