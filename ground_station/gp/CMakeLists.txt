# SPDX-License-Identifier: MIT
# skyobs::gp: Gaussian-process regression of one wind component over (x, y, z, t) with
# hyperparameter learning and the information metrics of thesis 1.2. Transport-free.
find_package(NLopt REQUIRED)

skyobs_add_library(skyobs_gp ALIAS skyobs::gp
  SOURCES
    src/hyperparameters.cpp
    src/se_ard_kernel.cpp
    src/robust_cholesky.cpp
    src/cholesky_inverse.cpp
    src/log_marginal_likelihood.cpp
    src/hyperparameter_optimizer.cpp
    src/gaussian_process.cpp
    src/sample_retention.cpp
    src/information_metrics.cpp
    src/information_normalizer.cpp
    src/samples_csv.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt)

# `skyobs gp fit --samples FILE.csv`: fits the hyperparameters, prints JSON;
# `skyobs gp bench`: times the mapper's online step per GP.
skyobs_add_command(gp SOURCES tools/gp_command.cpp tools/gp_bench.cpp
  DEPS skyobs::gp skyobs::util CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
