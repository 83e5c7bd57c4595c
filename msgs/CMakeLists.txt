# SPDX-License-Identifier: MIT
# The LCM type catalog of both missions (package skyobs). One struct per file.
file(GLOB SKYOBS_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
skyobs_lcm_library(skyobs_msgs ALIAS skyobs::msgs FILES ${SKYOBS_LCM_FILES})
set(SKYOBS_MSGS_PYTHON_DIR ${skyobs_msgs_PYTHON_DIR} CACHE INTERNAL "")

# The safe decoder (include/skyobs/msgs/decode.hpp, header-only) walks buffers along the
# layout of every type: skyobs/msgs/catalog.hpp, generated from `lcm-gen -d` by
# gen_catalog.py, so that the .lcm files stay the only description of the types.
if(PYTHON_EXECUTABLE AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE ${PYTHON_EXECUTABLE})  # the interpreter the build was configured with
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(catalog_dir ${CMAKE_CURRENT_BINARY_DIR}/include)
set(catalog_hpp ${catalog_dir}/skyobs/msgs/catalog.hpp)
add_custom_command(
  OUTPUT ${catalog_hpp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${catalog_dir}/skyobs/msgs
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_catalog.py ${LCM_GEN}
          ${catalog_hpp} ${SKYOBS_LCM_FILES}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_catalog.py ${SKYOBS_LCM_FILES}
  COMMENT "gen_catalog.py skyobs/msgs/catalog.hpp"
  VERBATIM)
add_custom_target(skyobs_msgs_catalog ALL DEPENDS ${catalog_hpp})
add_dependencies(skyobs_msgs skyobs_msgs_catalog)
# Not SYSTEM: our own headers, held to the project's warnings where they are included.
target_include_directories(skyobs_msgs INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${catalog_dir}>)

# -fno-strict-aliasing for LCM's generated code comes with skyobs_lcm_library (cmake/SkyobsLcm.cmake).
