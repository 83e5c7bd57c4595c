# SPDX-License-Identifier: MIT
# skyobs::error_model: the learned relative error model of thesis 3.3.3-3.5 (issue 13):
# edge features, the f / resistance distance / g architecture of fig. 3.4 with hand-written
# reverse-mode gradients, Adam training and the calibration table. Plain C++ and Eigen;
# single-threaded (EIGEN_DONT_PARALLELIZE) so that training is bit-for-bit reproducible.
skyobs_add_library(skyobs_error_model ALIAS skyobs::error_model
  SOURCES
    src/graph_sample.cpp
    src/edge_features.cpp
    src/mlp.cpp
    src/resistance_distance.cpp
    src/error_distribution.cpp
    src/error_model.cpp
    src/calibration.cpp
    src/synthetic_graphs.cpp
    src/trainer.cpp
    src/model_io.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(skyobs_error_model PUBLIC EIGEN_DONT_PARALLELIZE)

# `skyobs errmodel synth|train|eval` (see tools/errmodel_command.cpp).
skyobs_add_command(errmodel SOURCES tools/errmodel_command.cpp
  DEPS skyobs::error_model CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)

# Figures, not a test: inference and gradient time at 500 keyframes.
skyobs_add_executable(error_model_bench SOURCES bench/error_model_bench.cpp
  DEPS skyobs::error_model)
