# SPDX-License-Identifier: MIT
# skyobs::error_model (ground_station/error_model): features, gradients against central
# differences, resistance-distance invariants, training and calibration on synthetic graphs.
skyobs_add_test(error_model_test
  SOURCES
    edge_features_test.cpp
    mlp_test.cpp
    resistance_distance_test.cpp
    error_distribution_test.cpp
    error_model_test.cpp
    model_io_test.cpp
  DEPS skyobs::error_model nlohmann_json::nlohmann_json
  LABELS unit
  SANITIZED)
target_compile_definitions(error_model_test PRIVATE
  SKYOBS_ERROR_MODEL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# Training on synthetic graphs: a few seconds in RelWithDebInfo.
skyobs_add_test(error_model_training_test
  SOURCES trainer_test.cpp
  DEPS skyobs::error_model
  LABELS unit)

# Held out by mission area: table merging, target, run split, leave-one-area-out.
skyobs_add_test(error_model_cross_validation_test
  SOURCES cross_validation_test.cpp
  DEPS skyobs::error_model
  LABELS unit)

# `skyobs errmodel` end to end.
skyobs_add_test(errmodel_command_test
  SOURCES errmodel_command_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS unit)
add_dependencies(errmodel_command_test skyobs-errmodel)
target_compile_definitions(errmodel_command_test PRIVATE
  SKYOBS_ERRMODEL_COMMAND="$<TARGET_FILE:skyobs-errmodel>")

# The thesis-sized architecture trained end to end (~20 s).
skyobs_add_test(error_model_thesis_architecture_test
  SOURCES thesis_architecture_test.cpp
  DEPS skyobs::error_model
  LABELS slow)

# The Hessian baseline (Ceres covariance of a bundle adjustment) on small synthetic scenes.
skyobs_add_test(hessian_baseline_test
  SOURCES hessian_baseline_test.cpp
  DEPS skyobs::error_model
  LABELS unit
  SANITIZED)
