# SPDX-License-Identifier: MIT
# common/config: the YAML readers every mission file section uses (header-only).
skyobs_add_library(skyobs_config ALIAS skyobs::config
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS yaml-cpp)
