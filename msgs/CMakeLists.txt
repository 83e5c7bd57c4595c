# SPDX-License-Identifier: MIT
# The LCM type catalog of both missions (package skyobs). One struct per file.
file(GLOB SKYOBS_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
skyobs_lcm_library(skyobs_msgs ALIAS skyobs::msgs FILES ${SKYOBS_LCM_FILES})
set(SKYOBS_MSGS_PYTHON_DIR ${skyobs_msgs_PYTHON_DIR} CACHE INTERNAL "")
