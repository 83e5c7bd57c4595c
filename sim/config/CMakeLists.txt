# SPDX-License-Identifier: MIT
# sim/config: what the sim components' YAML loaders share (header-only).
skyobs_add_library(sim_config ALIAS skyobs::sim_config
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS yaml-cpp)
