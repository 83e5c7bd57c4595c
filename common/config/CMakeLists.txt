# SPDX-License-Identifier: MIT
# common/config: the one reader of every YAML file and section skyobs reads (yaml_section.hpp).
skyobs_add_library(skyobs_config ALIAS skyobs::config
  SOURCES src/yaml_section.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS yaml-cpp Eigen3::Eigen skyobs::math)
