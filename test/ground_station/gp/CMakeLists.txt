# SPDX-License-Identifier: MIT
# skyobs::gp (ground_station/gp): kernel algebra, likelihood and its gradient, optimiser,
# retention, information metrics, and values pinned by scikit-learn.
skyobs_add_test(gp_test
  SOURCES
    hyperparameters_test.cpp
    se_ard_kernel_test.cpp
    robust_cholesky_test.cpp
    cholesky_inverse_test.cpp
    log_marginal_likelihood_test.cpp
    hyperparameter_optimizer_test.cpp
    gaussian_process_test.cpp
    sample_retention_test.cpp
    information_metrics_test.cpp
    information_normalizer_test.cpp
    samples_csv_test.cpp
    sklearn_reference_test.cpp
  DEPS skyobs::gp nlohmann_json::nlohmann_json
  LABELS unit
  SANITIZED)
target_compile_definitions(gp_test PRIVATE
  SKYOBS_GP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# `skyobs gp fit` end to end: parses the JSON it prints.
skyobs_add_test(gp_command_test
  SOURCES gp_command_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS unit)
add_dependencies(gp_command_test skyobs-gp)
target_compile_definitions(gp_command_test PRIVATE
  SKYOBS_GP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SKYOBS_GP_COMMAND="$<TARGET_FILE:skyobs-gp>")
