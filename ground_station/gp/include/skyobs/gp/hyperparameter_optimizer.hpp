// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "skyobs/gp/hyperparameters.hpp"
#include "skyobs/gp/log_marginal_likelihood.hpp"

namespace skyobs::gp {

/// Where the seeded restarts start.
enum class RestartStrategy {
  /// Basin hopping, as the thesis (1.4.1.3: SciPy's basinhopping around L-BFGS-B): each
  /// restart starts from the best optimum so far, every log hyperparameter displaced by a
  /// uniform step in [-basin_hopping_step, basin_hopping_step], clamped into the box.
  /// Greedy (a worse optimum is never adopted as the centre), where SciPy accepts one with
  /// a Metropolis test: the centre then only moves to better optima, and the result does not
  /// depend on a temperature. Restarts near the optimum converge in fewer evaluations.
  kBasinHopping,
  /// Uniform in the log-space box, as scikit-learn's n_restarts_optimizer: explores the
  /// whole box, but most restarts converge to poor local optima (sigma_n at e^10, ...).
  kUniform,
};

/// Options of HyperparameterOptimizer.
struct OptimizerOptions {
  /// [-] seeded restarts after the warm start: restarts + 1 local runs in all, as
  /// scikit-learn's n_restarts_optimizer (the thesis ran ten local L-BFGS-B runs inside
  /// SciPy's basin hopping, 1.4.1.3).
  int restarts = 9;
  /// [-] seed of the restart points.
  std::uint64_t seed = 0;
  RestartStrategy restart_strategy = RestartStrategy::kBasinHopping;
  /// [-] half-width of a basin-hopping step in each log hyperparameter (1: a factor e).
  double basin_hopping_step = 1.0;
  HyperparameterBounds bounds;
  /// [-] limit on likelihood evaluations per local run (per phase of a coarse-to-fine one).
  int max_evaluations_per_run = 200;
  /// [-] a local run stops when an L-BFGS step changes -L by less than this, relatively.
  /// 1e-9 is about SciPy L-BFGS-B's default factr = 1e7 (1e7 * 2.2e-16).
  double relative_function_tolerance = 1e-9;
  /// [-] ...or changes every log hyperparameter by less than this, relatively.
  double relative_parameter_tolerance = 1e-8;
  /// [-] ...or changes L by less than this (NLopt's ftol_abs); 0 disables the test.
  /// (online() uses it: a difference of 1e-5 in a log likelihood is a likelihood ratio of
  /// 1.00001, whatever n.)
  double absolute_function_tolerance = 0.0;
  /// [-] ...or when every component of the projected gradient of L (zero where a bound
  /// blocks the ascent) is below this in magnitude: SciPy L-BFGS-B's pgtol, whose default
  /// 1e-5 is the one scikit-learn runs with. 0 disables the test.
  double projected_gradient_tolerance = 1e-5;
  /// [-] L-BFGS memory (number of correction pairs).
  int lbfgs_memory = 10;
  /// [-] coarse-to-fine restarts, k: a restart's local run first converges on every k-th
  /// sample (LogMarginalLikelihood::subsample, evaluations about k^3 times cheaper). It goes
  /// on from there on all the samples only if its subsample optimum beats, by more than
  /// restart_screening_margin, the subsample optimum of the best run's basin (reached
  /// from that run's end); otherwise it is screened out (nlopt_message "SCREENED_OUT") and
  /// never evaluated on all the samples. 1 runs restarts on all the samples; the warm
  /// start always does. A restart exists to find a better basin; the basins are those of
  /// the paths' geometry and of the wind's scales, which every k-th sample of 1 Hz paths
  /// still shows, so they rank alike on the subsample. (A departure from the thesis, which
  /// runs every basin-hopping step on all the samples; tested on a warm start in a poor
  /// basin.)
  int restart_subsample_stride = 1;
  /// [-] ...by more than this in the subsample's log likelihood. Two runs that end in one
  /// basin differ by up to the tolerances there (flat directions: a length scale drifting
  /// towards its bound); a basin better by 0.1 on all the samples shows about 0.1 / k on
  /// the subsample, and 0.1 is the accuracy asked of a fit's log likelihood.
  double restart_screening_margin = 0.05;
  /// [-] ...but only on sets of at least this many samples: below, evaluations are cheap
  /// and the subsample would hold too few samples to show the basins.
  int restart_subsample_min_samples = 200;

  /// The online step of the mapper (thesis 1.2.2: hyperparameters relearnt between planning
  /// iterations): the warm start plus one basin-hopping restart, screened on every second
  /// sample (restart_subsample_stride = 2), each local run also stopped once an L-BFGS
  /// step changes L by less than 1e-4 or the projected gradient is below 1e-2. 1e-4 in a
  /// log likelihood is a likelihood ratio of 1.0001; what it leaves unconverged are flat
  /// directions (a length scale drifting towards its bound), which move the posterior as
  /// little. The warm start then takes a handful of evaluations and ends within a few
  /// thousandths of the tight fit, the screened restart costs subsample evaluations only (a
  /// fifth of the cost of one on all the samples), and the mission's figures stay within
  /// their spread of the tight tolerances (1e-5, restarts on all the samples); figures of
  /// `skyobs gp bench` and `skyobs batch`: ground_station/gp/README.md.
  static OptimizerOptions online();
};

/// How an optimisation ended (Ceres' TerminationType, simplified).
enum class OptimizerStatus {
  kConverged,      ///< the best run met a tolerance
  kNoConvergence,  ///< the best run hit max_evaluations_per_run; its point is still usable
  kFailure,        ///< no run produced a usable point; the initial point is returned
};

/// One local L-BFGS run.
struct LocalRun {
  LogHyperparameters start;
  LogHyperparameters end;
  double log_marginal_likelihood = 0.0;  ///< L at end
  int evaluations = 0;                   ///< likelihood evaluations on all the samples
  int subsample_evaluations = 0;         ///< ...and on the subsample (coarse-to-fine restarts)
  int nlopt_result = 0;                  ///< nlopt_result code
  std::string nlopt_message;             ///< e.g. "FTOL_REACHED"
};

/// What HyperparameterOptimizer::optimize did, in the manner of ceres::Solver::Summary.
struct OptimizerSummary {
  OptimizerStatus status = OptimizerStatus::kFailure;
  std::string message;                   ///< why it stopped, for logs
  Hyperparameters hyperparameters;       ///< best point (the initial one on kFailure)
  double log_marginal_likelihood = 0.0;  ///< L at hyperparameters
  int evaluations = 0;                   ///< likelihood evaluations on all samples, all runs
  int subsample_evaluations = 0;         ///< ...and on subsamples (coarse-to-fine restarts)
  int best_run = -1;                     ///< index into runs, -1 on kFailure
  double max_jitter = 0.0;               ///< largest Cholesky jitter seen at any evaluation
  std::vector<LocalRun> runs;

  bool is_solution_usable() const { return status != OptimizerStatus::kFailure; }
  /// One line: status, L, evaluations, runs.
  std::string brief_report() const;
};

/// Type-II maximum likelihood of the GP hyperparameters (thesis 1.2.2, 1.4.1.3): maximises
/// LogMarginalLikelihood in log space inside the bounds, with NLopt's bounded L-BFGS
/// (NLOPT_LD_LBFGS), from a warm start (the previous optimum) and then from `restarts`
/// points drawn by a generator seeded by OptimizerOptions::seed (RestartStrategy).
/// The best run wins; ties go to the earlier run. Deterministic for a given seed. NLopt is
/// given -L / 2^k with 2^k <= n, about the per-sample value, whose gradient is of the size
/// of a step in log hyperparameters (NLopt's first L-BFGS step is the gradient itself).
class HyperparameterOptimizer {
 public:
  /// @throws std::invalid_argument on bad options (negative counts, bad bounds).
  explicit HyperparameterOptimizer(const OptimizerOptions& options = {});

  /// @param likelihood the training set's likelihood (its workspace is reused)
  /// @param initial warm start; clamped into the bounds
  OptimizerSummary optimize(LogMarginalLikelihood& likelihood,
                            const Hyperparameters& initial) const;

  const OptimizerOptions& options() const { return options_; }

 private:
  OptimizerOptions options_;
};

const char* to_string(OptimizerStatus status);
const char* to_string(RestartStrategy strategy);

}  // namespace skyobs::gp
