# SPDX-License-Identifier: MIT
# skyobs::error_model: the learned relative error model of thesis 3.3.3-3.5:
# edge features, the f / resistance distance / g architecture of fig. 3.4 with hand-written
# reverse-mode gradients, Adam training and the calibration table. Plain C++ and Eigen;
# single-threaded (EIGEN_DONT_PARALLELIZE) so that training is bit-for-bit reproducible.
# Ceres: the Hessian baseline's covariance (hessian_baseline.hpp), a private dependency.
find_package(Ceres REQUIRED)

skyobs_add_library(skyobs_error_model ALIAS skyobs::error_model
  SOURCES
    src/graph_sample.cpp
    src/edge_features.cpp
    src/mlp.cpp
    src/resistance_distance.cpp
    src/error_distribution.cpp
    src/error_model.cpp
    src/calibration.cpp
    src/cross_validation.cpp
    src/synthetic_graphs.cpp
    src/trainer.cpp
    src/model_io.cpp
    src/hessian_baseline.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::math
  PRIVATE_DEPS nlohmann_json::nlohmann_json Ceres::ceres)
target_compile_definitions(skyobs_error_model PUBLIC EIGEN_DONT_PARALLELIZE)

# `skyobs errmodel synth|train|eval|crossval|dataset` (see tools/errmodel_command.cpp).
# `dataset` flies crop missions: it runs the simulation's skyobs-errmodel-dataset.
skyobs_add_command(errmodel SOURCES tools/errmodel_command.cpp
  DEPS skyobs::error_model skyobs::util CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
# The figure script of `errmodel eval` sits beside the command, which finds it there.
configure_file(tools/plot_errmodel.py ${CMAKE_BINARY_DIR}/tools/plot_errmodel.py COPYONLY)

# Figures, not a test: inference and gradient time at 500 keyframes.
skyobs_add_executable(error_model_bench SOURCES bench/error_model_bench.cpp
  DEPS skyobs::error_model)

# Figures, not a test: time of the Hessian baseline on a few hundred keyframes.
skyobs_add_executable(hessian_baseline_bench SOURCES bench/hessian_baseline_bench.cpp
  DEPS skyobs::error_model)
