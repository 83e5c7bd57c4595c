# SPDX-License-Identifier: MIT
# common/util: helpers of the command-line tools (header-only): this executable's path,
# child processes, files written atomically, JSON numbers (NaN as null). The process helpers
# are for tools only: they spawn processes.
skyobs_add_library(skyobs_util ALIAS skyobs::util
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS nlohmann_json::nlohmann_json)

# The build's identity (skyobs/util/build_info.hpp), regenerated at every build; only the
# executables that meet other processes in a run link it, so a new commit relinks those only.
set(build_info_inc ${CMAKE_CURRENT_BINARY_DIR}/generated/skyobs_build_info.inc)
add_custom_target(skyobs_build_info_gen
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${build_info_inc}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/SkyobsBuildInfo.cmake
  BYPRODUCTS ${build_info_inc}
  COMMENT "Build identity"
  VERBATIM)
skyobs_add_library(skyobs_build_info ALIAS skyobs::build_info
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  SOURCES src/build_info.cpp
  PRIVATE_DEPS skyobs::math)
target_include_directories(skyobs_build_info PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(skyobs_build_info skyobs_build_info_gen)
