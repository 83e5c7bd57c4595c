// SPDX-License-Identifier: MIT
#include "skyobs/gp/hyperparameter_optimizer.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

namespace skyobs::gp {
namespace {

struct Objective {
  LogMarginalLikelihood* likelihood = nullptr;
  const HyperparameterBounds* bounds = nullptr;
  double gradient_tolerance = 0.0;
  double scale = 1.0;  // NLopt minimises f = -scale L
  nlopt_opt opt = nullptr;
  double max_jitter = 0.0;
  bool gradient_tolerance_reached = false;
  std::exception_ptr error;
};

// max_i |projected gradient_i| of L: a component is zero where x sits on a bound and the
// gradient points out of the box.
double projected_gradient_norm(const LogHyperparameters& x, const LogHyperparameters& g,
                               const HyperparameterBounds& bounds) {
  double norm = 0.0;
  for (int i = 0; i < kNumHyperparameters; ++i) {
    const bool blocked =
        (x[i] <= bounds.log_lower[i] && g[i] < 0.0) || (x[i] >= bounds.log_upper[i] && g[i] > 0.0);
    if (!blocked) norm = std::max(norm, std::abs(g[i]));
  }
  return norm;
}

// NLopt minimises f = -scale L. Exceptions must not cross NLopt's C frames: they are kept
// and the run is stopped.
double negative_log_likelihood(unsigned n, const double* x, double* grad, void* data) {
  auto* objective = static_cast<Objective*>(data);
  try {
    const Eigen::Map<const LogHyperparameters> theta(x, static_cast<Eigen::Index>(n));
    LogHyperparameters g;
    const double value = objective->likelihood->evaluate(theta, grad != nullptr ? &g : nullptr);
    objective->max_jitter = std::max(objective->max_jitter, objective->likelihood->last_jitter());
    if (grad != nullptr) {
      Eigen::Map<LogHyperparameters>(grad, n) = -objective->scale * g;
      if (projected_gradient_norm(theta, g, *objective->bounds) < objective->gradient_tolerance) {
        // Stationary: NLopt returns FORCED_STOP with the best point, which is this one or
        // one at least as good.
        objective->gradient_tolerance_reached = true;
        nlopt_force_stop(objective->opt);
      }
    }
    return -objective->scale * value;
  } catch (...) {
    objective->error = std::current_exception();
    return HUGE_VAL;
  }
}

const char* nlopt_result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "SUCCESS";
    case NLOPT_STOPVAL_REACHED:
      return "STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED:
      return "FTOL_REACHED";
    case NLOPT_XTOL_REACHED:
      return "XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED:
      return "MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED:
      return "MAXTIME_REACHED";
    case NLOPT_FAILURE:
      return "FAILURE";
    case NLOPT_INVALID_ARGS:
      return "INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED:
      return "ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP:
      return "FORCED_STOP";
    default:
      return "UNKNOWN";
  }
}

// A uniform double in [0, 1) from the 53 high bits: std::uniform_real_distribution is
// implementation-defined, mt19937_64's output sequence is not.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// NLopt is given -L / 2^k with 2^k <= n, about the per-sample value: scaling back is exact.
// The first L-BFGS step of NLopt (Luksan's PLIS) is a steepest-descent step of unit
// length, i.e. of the size of the gradient: for -L that is n times the size of a
// reasonable step in log hyperparameters, and the line search then spends evaluations
// coming back (4 of 28 from one warm start at n = 600). Later steps, and the tolerances
// other than ftol_abs (scaled in minimise_on), do not depend on the scale.
double objective_scale(int num_samples) {
  return std::ldexp(1.0, -std::ilogb(std::max(num_samples, 1)));
}

// One NLopt minimisation of -L on `likelihood` from *x, which it updates.
struct Phase {
  nlopt_result result = NLOPT_FAILURE;
  double log_marginal_likelihood = -HUGE_VAL;  // L at *x, -inf if unusable
  int evaluations = 0;
  std::string message;  // NLopt's result name, GTOL_REACHED, and the error if any
  bool usable = false;
};

Phase minimise_on(nlopt_opt opt, Objective& objective, LogMarginalLikelihood& likelihood,
                  double absolute_function_tolerance, LogHyperparameters* x) {
  objective.likelihood = &likelihood;
  objective.scale = objective_scale(likelihood.num_samples());
  objective.error = nullptr;
  objective.gradient_tolerance_reached = false;
  nlopt_set_ftol_abs(opt, absolute_function_tolerance * objective.scale);
  const int evaluations_before = likelihood.evaluations();
  double f = HUGE_VAL;
  Phase phase;
  phase.result = nlopt_optimize(opt, x->data(), &f);
  phase.evaluations = likelihood.evaluations() - evaluations_before;
  const bool stationary =
      phase.result == NLOPT_FORCED_STOP && objective.gradient_tolerance_reached && !objective.error;
  phase.message = stationary ? "GTOL_REACHED" : nlopt_result_name(phase.result);
  if (objective.error) {
    try {
      std::rethrow_exception(objective.error);
    } catch (const std::exception& e) {
      phase.message += std::string(": ") + e.what();
    }
  }
  phase.usable = (phase.result > 0 || phase.result == NLOPT_ROUNDOFF_LIMITED || stationary) &&
                 !objective.error && std::isfinite(f) && x->allFinite();
  if (phase.usable) phase.log_marginal_likelihood = -f / objective.scale;
  return phase;
}

}  // namespace

const char* to_string(OptimizerStatus status) {
  switch (status) {
    case OptimizerStatus::kConverged:
      return "CONVERGED";
    case OptimizerStatus::kNoConvergence:
      return "NO_CONVERGENCE";
    case OptimizerStatus::kFailure:
      return "FAILURE";
  }
  return "UNKNOWN";
}

const char* to_string(RestartStrategy strategy) {
  switch (strategy) {
    case RestartStrategy::kBasinHopping:
      return "basin_hopping";
    case RestartStrategy::kUniform:
      return "uniform";
  }
  return "unknown";
}

std::string OptimizerSummary::brief_report() const {
  std::ostringstream s;
  s << "gp::HyperparameterOptimizer: " << to_string(status) << ", log marginal likelihood "
    << log_marginal_likelihood << ", " << evaluations << " evaluations in " << runs.size()
    << " runs (best " << best_run << "): " << message;
  return s.str();
}

OptimizerOptions OptimizerOptions::online() {
  OptimizerOptions o;
  o.restarts = 1;
  o.restart_subsample_stride = 2;
  o.absolute_function_tolerance = 1e-4;
  o.projected_gradient_tolerance = 1e-2;
  return o;
}

HyperparameterOptimizer::HyperparameterOptimizer(const OptimizerOptions& options)
    : options_(options) {
  options.bounds.validate();
  if (options.restarts < 0 || options.max_evaluations_per_run < 1 || options.lbfgs_memory < 1 ||
      !(options.relative_function_tolerance >= 0.0) ||
      !(options.relative_parameter_tolerance >= 0.0) ||
      !(options.absolute_function_tolerance >= 0.0) ||
      !(options.projected_gradient_tolerance >= 0.0) || !(options.basin_hopping_step > 0.0) ||
      options.restart_subsample_stride < 1 || options.restart_subsample_min_samples < 1 ||
      !(options.restart_screening_margin >= 0.0)) {
    throw std::invalid_argument(
        "gp::OptimizerOptions: restarts = " + std::to_string(options.restarts) +
        ", max_evaluations_per_run = " + std::to_string(options.max_evaluations_per_run) +
        ", lbfgs_memory = " + std::to_string(options.lbfgs_memory) +
        ", restart_subsample_stride = " + std::to_string(options.restart_subsample_stride) +
        ", restart_subsample_min_samples = " +
        std::to_string(options.restart_subsample_min_samples) +
        ", restart_screening_margin = " + std::to_string(options.restart_screening_margin) +
        ", basin_hopping_step = " + std::to_string(options.basin_hopping_step) +
        ", absolute_function_tolerance = " + std::to_string(options.absolute_function_tolerance) +
        ", expected restarts >= 0, the others >= 1, non-negative tolerances and a step > 0");
  }
}

OptimizerSummary HyperparameterOptimizer::optimize(LogMarginalLikelihood& likelihood,
                                                   const Hyperparameters& initial) const {
  const HyperparameterBounds& bounds = options_.bounds;
  OptimizerSummary summary;
  summary.hyperparameters = initial;
  const LogHyperparameters warm_start = bounds.clamp(initial.to_log());

  // Seeded through seed_seq (its algorithm, like mt19937_64's, is fixed by the standard):
  // mt19937_64 seeded directly with small integers gives visibly correlated first draws.
  std::seed_seq seed_sequence{static_cast<std::uint32_t>(options_.seed),
                              static_cast<std::uint32_t>(options_.seed >> 32)};
  std::mt19937_64 rng(seed_sequence);
  const std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)> owner(
      nlopt_create(NLOPT_LD_LBFGS, kNumHyperparameters), &nlopt_destroy);
  nlopt_opt opt = owner.get();
  if (opt == nullptr) throw std::runtime_error("gp::HyperparameterOptimizer: nlopt_create failed");
  Objective objective;
  objective.bounds = &bounds;
  objective.gradient_tolerance = options_.projected_gradient_tolerance;
  objective.opt = opt;
  nlopt_set_lower_bounds(opt, bounds.log_lower.data());
  nlopt_set_upper_bounds(opt, bounds.log_upper.data());
  nlopt_set_min_objective(opt, &negative_log_likelihood, &objective);
  nlopt_set_ftol_rel(opt, options_.relative_function_tolerance);
  nlopt_set_xtol_rel(opt, options_.relative_parameter_tolerance);
  nlopt_set_maxeval(opt, options_.max_evaluations_per_run);
  nlopt_set_vector_storage(opt, static_cast<unsigned>(options_.lbfgs_memory));

  // The subsample of the coarse-to-fine restarts, made once for all of them.
  std::unique_ptr<LogMarginalLikelihood> subsample;
  if (options_.restarts > 0 && options_.restart_subsample_stride > 1 &&
      likelihood.num_samples() >= options_.restart_subsample_min_samples) {
    subsample = std::make_unique<LogMarginalLikelihood>(
        likelihood.subsample(options_.restart_subsample_stride));
  }

  int reference_run = -2;  // the best run whose basin's subsample optimum is known (-2: none)
  double reference_log_likelihood = -HUGE_VAL;
  std::string first_error;
  for (int run = 0; run <= options_.restarts; ++run) {
    LocalRun local;
    if (run == 0) {
      local.start = warm_start;
    } else if (options_.restart_strategy == RestartStrategy::kUniform) {
      for (int i = 0; i < kNumHyperparameters; ++i) {
        local.start[i] =
            bounds.log_lower[i] + (bounds.log_upper[i] - bounds.log_lower[i]) * uniform01(rng);
      }
    } else {
      const LogHyperparameters& centre =
          summary.best_run >= 0 ? summary.runs[summary.best_run].end : warm_start;
      for (int i = 0; i < kNumHyperparameters; ++i) {
        local.start[i] = centre[i] + options_.basin_hopping_step * (2.0 * uniform01(rng) - 1.0);
      }
      local.start = bounds.clamp(local.start);
    }
    local.end = local.start;
    std::string coarse_message;
    if (run > 0 && subsample) {
      // Coarse: converge on the subsample. Its optimum is compared with the subsample's
      // optimum in the basin of the best run so far (reached from that run's end, in a few
      // evaluations, once per best run): only a restart that beats it there is a candidate
      // and goes on, fine, on all the samples from its coarse end.
      if (reference_run != summary.best_run) {
        LogHyperparameters reference_end =
            summary.best_run >= 0 ? summary.runs[summary.best_run].end : warm_start;
        const Phase reference = minimise_on(opt, objective, *subsample,
                                            options_.absolute_function_tolerance, &reference_end);
        summary.subsample_evaluations += reference.evaluations;
        reference_run = summary.best_run;
        reference_log_likelihood = reference.log_marginal_likelihood;  // -inf if unusable
      }
      LogHyperparameters coarse_end = local.start;
      const Phase coarse = minimise_on(opt, objective, *subsample,
                                       options_.absolute_function_tolerance, &coarse_end);
      local.subsample_evaluations = coarse.evaluations;
      summary.subsample_evaluations += coarse.evaluations;
      if (coarse.usable && !(coarse.log_marginal_likelihood >
                             reference_log_likelihood + options_.restart_screening_margin)) {
        // Screened out: the run keeps its coarse end, and no log likelihood on all the
        // samples (never evaluated there).
        local.end = coarse_end;
        local.log_marginal_likelihood = -HUGE_VAL;
        local.nlopt_result = static_cast<int>(coarse.result);
        local.nlopt_message = "SCREENED_OUT: subsample " + coarse.message + " at log L " +
                              std::to_string(coarse.log_marginal_likelihood) +
                              ", the best run's basin has " +
                              std::to_string(reference_log_likelihood);
        summary.runs.push_back(std::move(local));
        continue;
      }
      // A coarse phase that fails leaves the fine one to start from the restart point.
      if (coarse.usable) local.end = coarse_end;
      coarse_message = "subsample " + coarse.message + ", then ";
    }
    const Phase fine =
        minimise_on(opt, objective, likelihood, options_.absolute_function_tolerance, &local.end);
    local.evaluations = fine.evaluations;
    local.nlopt_result = static_cast<int>(fine.result);
    local.nlopt_message = coarse_message + fine.message;
    local.log_marginal_likelihood = fine.log_marginal_likelihood;
    summary.evaluations += local.evaluations;
    if (fine.usable) {
      if (summary.best_run < 0 ||
          local.log_marginal_likelihood > summary.runs[summary.best_run].log_marginal_likelihood) {
        summary.best_run = run;
      }
    } else if (first_error.empty()) {
      first_error = "run " + std::to_string(run) + " ended with " + local.nlopt_message;
    }
    summary.runs.push_back(std::move(local));
  }
  summary.max_jitter = objective.max_jitter;

  if (summary.best_run < 0) {
    summary.status = OptimizerStatus::kFailure;
    summary.message = "no local run succeeded; " + first_error;
    summary.log_marginal_likelihood = likelihood.evaluate(warm_start);
    return summary;
  }
  const LocalRun& best = summary.runs[summary.best_run];
  summary.hyperparameters = Hyperparameters::from_log(best.end);
  summary.log_marginal_likelihood = best.log_marginal_likelihood;
  const bool converged =
      best.nlopt_result != NLOPT_MAXEVAL_REACHED && best.nlopt_result != NLOPT_MAXTIME_REACHED;
  summary.status = converged ? OptimizerStatus::kConverged : OptimizerStatus::kNoConvergence;
  summary.message =
      "best run " + std::to_string(summary.best_run) + " ended with " + best.nlopt_message;
  if (!first_error.empty()) summary.message += "; " + first_error;
  if (summary.max_jitter > 0.0) {
    std::ostringstream s;
    s << "; Cholesky jitter up to " << summary.max_jitter << " was needed";
    summary.message += s.str();
  }
  return summary;
}

}  // namespace skyobs::gp
