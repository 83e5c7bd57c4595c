# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(skyobs VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(SKYOBS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SKYOBS_BUILD_BENCH "Build the benchmarks" ON)
# One precompiled header of GoogleTest, gmock, Eigen/Core and the common standard headers,
# shared by every test executable (cmake/SkyobsHelpers.cmake; docs/results/build.md).
option(SKYOBS_TEST_PCH "Compile the tests with a shared precompiled header" ON)
set(SKYOBS_SANITIZE "" CACHE STRING "Sanitizers for every project target, e.g. address,undefined")
set(SKYOBS_NO_SANITIZE "" CACHE STRING "Checks of SKYOBS_SANITIZE left out, e.g. alignment,null")
# The optional parts default to on when their packages are found (see cmake/SkyobsOptions.cmake).
option(SKYOBS_WITH_ROS "Build the ROS 1 bridge and transport (needs Debian's ROS 1)" ON)
option(SKYOBS_WITH_DDS "Build the Cyclone DDS transport" ON)
# x86-64 micro-architecture level of every target (cmake/SkyobsOptions.cmake): x86-64-v3
# (AVX2, FMA) by default, the same bytes on every machine; x86-64 is the portable build;
# "auto" takes x86-64-v3 when the building machine runs it, else the baseline.
set(SKYOBS_X86_LEVEL "x86-64-v3" CACHE STRING "x86-64-v3 | x86-64 | x86-64-v2 | x86-64-v4 | auto")

include(SkyobsHelpers)
include(SkyobsOptions)
include(SkyobsLcm)
include(SkyobsLayering)
include(SkyobsFuzz)

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(SKYOBS_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(SKYOBS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Top-level folders in dependency order (docs/architecture.md): dsaam and msgs at the bottom,
# common above them, firmware, the ground station, then sim (the world models and, in
# sim/missions, the assembly of both missions). SKYOBS_PARTS builds a subset, e.g.
# -DSKYOBS_PARTS="dsaam;msgs" for DSAAM alone or "dsaam;msgs;firmware;ground_station" for
# the flight and station software without the simulation (common comes with firmware or
# ground_station). cmake/SkyobsLayering.cmake refuses a link across the parts' rules.
set(SKYOBS_PARTS "dsaam;msgs;firmware;ground_station;sim" CACHE STRING "Top-level parts to build")
if(("firmware" IN_LIST SKYOBS_PARTS OR "ground_station" IN_LIST SKYOBS_PARTS OR "sim" IN_LIST SKYOBS_PARTS)
   AND NOT "common" IN_LIST SKYOBS_PARTS)
  list(APPEND SKYOBS_PARTS common)
endif()
foreach(part dsaam msgs common firmware ground_station sim)
  if(part IN_LIST SKYOBS_PARTS)
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(launch)
add_subdirectory(tools)
if(SKYOBS_BUILD_TESTS)
  add_subdirectory(test)
endif()

skyobs_check_layering()
