// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "skyobs/error_model/error_model.hpp"
#include "skyobs/error_model/graph_sample.hpp"

namespace skyobs::error_model {

/// Adam (Kingma & Ba 2015) on the mean per-pair NLL, batches of graphs (thesis 3.5.2: 50).
struct TrainerConfig {
  int batch_size = 50;
  int epochs = 50;
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  std::uint64_t seed = 1;
  /// Restarts with new random weights while the first batch's mean NLL at initialisation
  /// exceeds the constant-sigma baseline by more than max_initial_excess (nats per pair),
  /// or fails (ill-conditioned Laplacian), as the thesis did (3.5.2).
  int max_restarts = 10;
  double max_initial_excess = 2.0;
};

/// What training did, Ceres-Summary style.
struct TrainingSummary {
  bool converged = false;  ///< false when every initialisation was bad
  std::string message;
  int restarts = 0;                ///< initialisations rejected before the one kept
  std::uint64_t init_seed = 0;     ///< seed of the kept initialisation
  double baseline_loss = 0.0;      ///< mean NLL of the best constant sigma, training set
  double initial_loss = 0.0;       ///< mean NLL over the training set before the first step
  std::vector<double> epoch_loss;  ///< mean NLL over the training set after each epoch
  int skipped_batches = 0;         ///< batches whose step failed (ill-conditioned) and was skipped
  std::vector<double> validation_loss;  ///< mean NLL on the validation set after each epoch
  int best_epoch = -1;  ///< epoch (0-based) whose parameters were kept; -1 without validation
};

/// Trains a model in place. Deterministic: the same samples, config and seed give the same
/// parameters bit for bit (single-threaded arithmetic, seeded draws, fixed order).
class Trainer {
 public:
  explicit Trainer(TrainerConfig config);

  /// Fits the feature scaling on the samples, initialises (with restarts), sets the initial
  /// output scale to the constant-sigma optimum, then runs Adam. With a non-empty
  /// validation set, keeps the parameters of the epoch with the lowest validation NLL
  /// (early stopping: the thesis-sized f overfits a few hundred graphs).
  /// @throws std::invalid_argument on an empty or invalid training set or a bad config.
  TrainingSummary train(const std::vector<GraphSample>& samples, ErrorModel* model,
                        const std::vector<GraphSample>& validation = {}) const;

  /// Mean NLL per pair of the model over the samples.
  static double mean_loss(const ErrorModel& model, const std::vector<GraphSample>& samples);

 private:
  TrainerConfig config_;
};

}  // namespace skyobs::error_model
