# SPDX-License-Identifier: MIT
# DSAAM over LCM (one node per process, on one host or several).
file(GLOB DSAAM_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/types/*.lcm)
skyobs_lcm_library(dsaam_lcm_types ALIAS dsaam::lcm_types FILES ${DSAAM_LCM_TYPES})
set(DSAAM_LCM_PYTHON_DIR ${dsaam_lcm_types_PYTHON_DIR} CACHE INTERNAL "")
skyobs_add_library(dsaam_lcm ALIAS dsaam::lcm
  SOURCES src/fault_injector.cpp src/udpm_receiver.cpp src/channel_reader.cpp src/lcm_transport.cpp
          src/lcm_registration.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS dsaam::dsaam dsaam::lcm_types)
dsaam_add_transport(lcm dsaam::lcm)
# Its decoders' fuzz targets: test/fuzz (envelope and udpm framing).
