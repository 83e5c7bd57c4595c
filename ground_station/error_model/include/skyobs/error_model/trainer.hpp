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
  /// Independent initialisations, each descended in full (its own draws: seed for the
  /// first, seed mixed with its index for the others); the one kept is that of the lowest
  /// validation NLL at its best epoch (the lowest final training NLL without validation
  /// graphs). With few graphs the descent ends in optima of quite different quality from
  /// seed to seed; their validation NLL ranks them as the held-out areas do.
  /// 1: the thesis' single training.
  int initialisations = 1;
  /// kStudentT only: after the descent, refit the law's nu and a common factor of sigma by
  /// maximum likelihood (fit_student_t_law) on the validation graphs, or on the training
  /// graphs when there are none (in-sample: the large f learns each training run's scale,
  /// so nu then comes out too large; give a validation split of whole runs).
  bool fit_law = true;
  /// How fit_law fits (nu, a): kMaximumLikelihood (fit_student_t_law) or kCalibration
  /// (fit_student_t_law_to_calibration).
  enum class LawFit { kMaximumLikelihood, kCalibration };
  LawFit law_fit = LawFit::kMaximumLikelihood;
};

/// "mle" / "calibration", and back. @throws std::invalid_argument on an unknown name.
std::string to_string(TrainerConfig::LawFit f);
TrainerConfig::LawFit law_fit_from_string(const std::string& name);

/// The Student t law fitted to a trained model's sigma on some graphs.
struct StudentTLawFit {
  double dof = 0.0;               ///< nu
  double scale = 1.0;             ///< a: the data are t_nu with scale a sigma_kl
  double mean_log_density = 0.0;  ///< per pair, at (nu, a)
  long long pairs = 0;
  /// sum over k = 1..3 of (realized - expected fraction within k sigma)^2 at (nu, a), on the
  /// samples fitted
  double calibration_sse = 0.0;
};

/// The errors e_kl and predicted sigma_kl of pairs of keyframes: what the law fits read. The
/// pairs may come from several models (cross_validation.hpp: each area predicted by a model
/// that did not see it).
struct PairErrors {
  std::vector<double> e, sigma;

  /// Appends every pair k < l of the sample, sigma_kl the model's prediction.
  /// @throws std::invalid_argument on a pair with e = 0 (naming it); as ErrorModel::predict().
  void add(const ErrorModel& model, const GraphSample& sample);
  size_t size() const { return e.size(); }
};

/// Maximum likelihood (nu, a) of e_kl ~ |t_nu(0, (a sigma_kl)^2 I_3)| over every pair of the
/// samples, sigma_kl the model's prediction: nu on the grid 1.25^q, q = 0..31 (1 to ~1000,
/// the last ~Maxwell), a for each nu by bisection of d/da log L = 0 (monotone in a). A grid
/// and a bisection, no randomness: deterministic.
/// @throws std::invalid_argument on no pairs or a pair with e = 0; as ErrorModel::predict().
StudentTLawFit fit_student_t_law(const ErrorModel& model, const std::vector<GraphSample>& samples);
/// The same over given pairs. @throws std::invalid_argument on no pairs, or e or sigma <= 0.
StudentTLawFit fit_student_t_law(const PairErrors& pairs);

/// The (nu, a) whose expected fractions within 1, 2 and 3 sigma best match the realized ones
/// over every pair of the samples (least squares: calibration_sse), the table the held-out
/// calibration target scores (calibration.hpp). Maximum likelihood weighs every pair's
/// density, which the bulk of the pairs decides; the fractions at 2 and 3 sigma are decided
/// by the tails (on the crop dataset the maximum-likelihood fit leaves the held-out pairs
/// short within 2 and 3 sigma: docs/results/slam_tuning.md). nu on the grid of
/// fit_student_t_law, a on a log grid of step 0.002 (the realized fractions are steps in a:
/// no bisection), the first minimum kept: deterministic.
/// @throws std::invalid_argument as fit_student_t_law().
StudentTLawFit fit_student_t_law_to_calibration(const ErrorModel& model,
                                                const std::vector<GraphSample>& samples);
/// The same over given pairs. @throws as fit_student_t_law(const PairErrors&).
StudentTLawFit fit_student_t_law_to_calibration(const PairErrors& pairs);

/// Makes the model's law the fitted one: its nu set to law.dof and its sigma multiplied by
/// law.scale (g's output bias shifted by log scale). @throws std::invalid_argument unless
/// the model is kStudentT and the fit has dof > 0 and scale > 0.
void apply_student_t_law(const StudentTLawFit& law, ErrorModel* model);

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
  /// kStudentT with fit_law: the fit applied to the model (its dof set, g's output bias
  /// shifted by log scale); dof 0 when not fitted.
  StudentTLawFit law;
  bool law_fitted_on_validation = false;
  TrainerConfig::LawFit law_fit =
      TrainerConfig::LawFit::kMaximumLikelihood;  ///< how `law` was fitted
  /// Per initialisation (TrainerConfig::initialisations): its selection NLL, infinite when
  /// it had no acceptable start; and the index of the one kept (whose figures are above).
  std::vector<double> initialisation_nll;
  int kept_initialisation = 0;
};

/// Trains a model in place. Deterministic: the same samples, config and seed give the same
/// parameters bit for bit (single-threaded arithmetic, seeded draws, fixed order).
class Trainer {
 public:
  explicit Trainer(TrainerConfig config);

  /// Fits the feature scaling on the samples, initialises (with restarts), sets the initial
  /// output scale to the constant-sigma optimum, then runs Adam. With a non-empty
  /// validation set, keeps the parameters of the epoch with the lowest validation NLL
  /// (early stopping: the thesis-sized f overfits a few hundred graphs). With several
  /// initialisations, does all that for each and keeps the best; then fits the law.
  /// @throws std::invalid_argument on an empty or invalid training set or a bad config.
  TrainingSummary train(const std::vector<GraphSample>& samples, ErrorModel* model,
                        const std::vector<GraphSample>& validation = {}) const;

  /// Mean NLL per pair of the model over the samples.
  static double mean_loss(const ErrorModel& model, const std::vector<GraphSample>& samples);

 private:
  struct ConstantSigma {
    double sigma = 0.0;  ///< [m] the best constant sigma of the training pairs
    double loss = 0.0;   ///< its mean NLL per pair (TrainingSummary::baseline_loss)
  };
  static ConstantSigma constant_sigma(const std::vector<GraphSample>& samples,
                                      const ErrorModelConfig& config);
  // One initialisation and its descent (no law fit), drawing from `seed`, the model's
  // feature scaling already fitted.
  TrainingSummary descend(const std::vector<GraphSample>& samples, ErrorModel* model,
                          const std::vector<GraphSample>& validation, const ConstantSigma& baseline,
                          std::uint64_t seed) const;

  TrainerConfig config_;
};

}  // namespace skyobs::error_model
