# SPDX-License-Identifier: MIT
# The firmware of one UAV: Firmware (transport-free, the step path) and wire_firmware(), which
# declares its DSAAM flows.
skyobs_add_library(skyobs_firmware ALIAS skyobs::firmware
  SOURCES src/firmware.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::aircraft skyobs::wind_estimator skyobs::executor skyobs::msgs)
skyobs_add_library(skyobs_firmware_node ALIAS skyobs::firmware_node
  SOURCES src/firmware_node.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::firmware dsaam::dsaam)
