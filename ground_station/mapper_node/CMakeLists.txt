# SPDX-License-Identifier: MIT
# gs/mapper: the wind map of the cloud mission (thesis 1.2). WindMapper (transport-free: three
# GPs over one training set, retention, hyperparameter learning, gp_model_t snapshots) and
# wire_mapper(), which declares its DSAAM flows.
skyobs_add_library(skyobs_mapper ALIAS skyobs::mapper
  SOURCES src/wind_mapper.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::gp skyobs::msgs
  PRIVATE_DEPS Threads::Threads)
skyobs_add_library(skyobs_mapper_node ALIAS skyobs::mapper_node
  SOURCES src/mapper_node.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::mapper dsaam::dsaam)
