// SPDX-License-Identifier: MIT
#include "skyobs/error_model/trainer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "skyobs/error_model/mlp.hpp"

namespace skyobs::error_model {
namespace {

// Dimension of the error under the assumed distribution (NLL = d log sigma + e^2/2sigma^2).
double dimensions(ErrorDistribution d) {
  return d == ErrorDistribution::kHalfNormal ? 1.0 : 3.0;
}

// d/d(log a) of sum log p_t(e | a sigma, nu) = sum [(nu + 3) u^2 / (nu + u^2) - 3], u = e / (a
// sigma): decreasing in a.
double d_log_likelihood_d_log_scale(const std::vector<double>& u, double nu, double a) {
  double g = 0.0;
  for (double x : u) {
    const double v = x / a;
    g += (nu + 3.0) * v * v / (nu + v * v) - 3.0;
  }
  return g;
}

// e_kl / sigma_kl of every pair, after checking the pairs; `who` names the caller.
std::vector<double> normalised_errors(const PairErrors& pairs, const std::string& who) {
  if (pairs.e.size() != pairs.sigma.size()) {
    throw std::invalid_argument(who + ": " + std::to_string(pairs.e.size()) + " errors and " +
                                std::to_string(pairs.sigma.size()) + " sigmas, expected as many");
  }
  if (pairs.e.empty()) throw std::invalid_argument(who + ": no pairs");
  std::vector<double> u;
  u.reserve(pairs.e.size());
  for (size_t p = 0; p < pairs.e.size(); ++p) {
    if (!(pairs.e[p] > 0.0) || !(pairs.sigma[p] > 0.0) || !std::isfinite(pairs.e[p]) ||
        !std::isfinite(pairs.sigma[p])) {
      throw std::invalid_argument(
          who + ": pair " + std::to_string(p) + " has e = " + std::to_string(pairs.e[p]) +
          ", sigma = " + std::to_string(pairs.sigma[p]) + ", expected both > 0, finite");
    }
    u.push_back(pairs.e[p] / pairs.sigma[p]);
  }
  return u;
}

PairErrors pairs_of(const ErrorModel& model, const std::vector<GraphSample>& samples) {
  PairErrors out;
  for (const GraphSample& s : samples) out.add(model, s);
  return out;
}

// The grid of nu of both fits: 1.25^q, q = 0..31 (1 to ~1000, the last ~Maxwell).
constexpr int kDofGridSize = 32;
double grid_dof(int q) {
  return std::pow(1.25, q);
}

// Mean log density of the pairs under |t_nu(0, (a sigma)^2 I_3)|.
double mean_log_density(const PairErrors& pairs, double nu, double a) {
  double total = 0.0;
  for (size_t p = 0; p < pairs.size(); ++p) {
    total += log_density(ErrorDistribution::kStudentT, pairs.e[p], a * pairs.sigma[p], nu);
  }
  return total / static_cast<double>(pairs.size());
}

// The Student t's fractions within k = 1..3 sigma.
std::array<double, 3> expected_fractions(double nu) {
  return {expected_fraction_within(ErrorDistribution::kStudentT, 1.0, nu),
          expected_fraction_within(ErrorDistribution::kStudentT, 2.0, nu),
          expected_fraction_within(ErrorDistribution::kStudentT, 3.0, nu)};
}

// sum over k = 1..3 of (realized - expected fraction within k a sigma)^2; sorted_u ascending.
double calibration_sse(const std::vector<double>& sorted_u, const std::array<double, 3>& expected,
                       double a) {
  double sse = 0.0;
  for (int k = 1; k <= 3; ++k) {
    const auto within =
        std::upper_bound(sorted_u.begin(), sorted_u.end(), k * a) - sorted_u.begin();
    const double d =
        static_cast<double>(within) / static_cast<double>(sorted_u.size()) - expected[k - 1];
    sse += d * d;
  }
  return sse;
}

}  // namespace

void PairErrors::add(const ErrorModel& model, const GraphSample& sample) {
  const Eigen::MatrixXd sigma_kl = model.predict(sample).sigma;
  const Eigen::MatrixXd e_kl = relative_errors(sample);
  for (int k = 0; k < e_kl.rows(); ++k) {
    for (int l = k + 1; l < e_kl.cols(); ++l) {
      if (!(e_kl(k, l) > 0.0)) {
        throw std::invalid_argument("PairErrors: pair (" + std::to_string(k) + ", " +
                                    std::to_string(l) + ") has e = 0, expected > 0");
      }
      e.push_back(e_kl(k, l));
      sigma.push_back(sigma_kl(k, l));
    }
  }
}

StudentTLawFit fit_student_t_law(const ErrorModel& model, const std::vector<GraphSample>& samples) {
  return fit_student_t_law(pairs_of(model, samples));
}

StudentTLawFit fit_student_t_law_to_calibration(const ErrorModel& model,
                                                const std::vector<GraphSample>& samples) {
  return fit_student_t_law_to_calibration(pairs_of(model, samples));
}

void apply_student_t_law(const StudentTLawFit& law, ErrorModel* model) {
  if (model->config().distribution != ErrorDistribution::kStudentT || !(law.dof > 0.0) ||
      !(law.scale > 0.0) || !std::isfinite(law.scale)) {
    throw std::invalid_argument("apply_student_t_law: nu " + std::to_string(law.dof) + ", scale " +
                                std::to_string(law.scale) + " on a " +
                                to_string(model->config().distribution) +
                                " model: expected a student_t model, nu > 0 and scale > 0");
  }
  model->set_dof(law.dof);
  Eigen::VectorXd theta = model->parameters();
  theta(model->g_output_bias_index()) += std::log(law.scale);
  model->set_parameters(theta);
}

StudentTLawFit fit_student_t_law(const PairErrors& pairs) {
  const std::vector<double> u = normalised_errors(pairs, "fit_student_t_law");
  std::vector<double> sorted_u = u;
  std::sort(sorted_u.begin(), sorted_u.end());
  StudentTLawFit best;
  best.mean_log_density = -std::numeric_limits<double>::infinity();
  best.pairs = static_cast<long long>(pairs.size());
  for (int q = 0; q < kDofGridSize; ++q) {
    const double nu = grid_dof(q);
    double lo = -12.0, hi = 12.0;  // log a
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (d_log_likelihood_d_log_scale(u, nu, std::exp(mid)) > 0.0) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    const double a = std::exp(0.5 * (lo + hi));
    const double mean = mean_log_density(pairs, nu, a);
    if (mean > best.mean_log_density) {
      best.dof = nu;
      best.scale = a;
      best.mean_log_density = mean;
    }
  }
  best.calibration_sse = calibration_sse(sorted_u, expected_fractions(best.dof), best.scale);
  return best;
}

StudentTLawFit fit_student_t_law_to_calibration(const PairErrors& pairs) {
  std::vector<double> sorted_u = normalised_errors(pairs, "fit_student_t_law_to_calibration");
  std::sort(sorted_u.begin(), sorted_u.end());
  // The scale is searched over e^-6 .. e^4 times the median of e / sigma (the median of
  // |t_nu| at unit scale is 1.1-1.6 over the grid of nu).
  const double log_median = std::log(sorted_u[sorted_u.size() / 2]);
  StudentTLawFit best;
  best.calibration_sse = std::numeric_limits<double>::infinity();
  best.pairs = static_cast<long long>(pairs.size());
  for (int q = 0; q < kDofGridSize; ++q) {
    const double nu = grid_dof(q);
    const std::array<double, 3> expected = expected_fractions(nu);
    for (int i = 0; i <= 5000; ++i) {
      const double a = std::exp(log_median - 6.0 + 0.002 * i);
      const double sse = calibration_sse(sorted_u, expected, a);
      if (sse < best.calibration_sse) {
        best.dof = nu;
        best.scale = a;
        best.calibration_sse = sse;
      }
    }
  }
  best.mean_log_density = mean_log_density(pairs, best.dof, best.scale);
  return best;
}

std::string to_string(TrainerConfig::LawFit f) {
  return f == TrainerConfig::LawFit::kCalibration ? "calibration" : "mle";
}

TrainerConfig::LawFit law_fit_from_string(const std::string& name) {
  if (name == "mle") return TrainerConfig::LawFit::kMaximumLikelihood;
  if (name == "calibration") return TrainerConfig::LawFit::kCalibration;
  throw std::invalid_argument("law fit '" + name + "': expected mle or calibration");
}

Trainer::Trainer(TrainerConfig config) : config_(std::move(config)) {
  if (config_.batch_size < 1 || config_.epochs < 0 || !(config_.learning_rate > 0.0) ||
      !(config_.beta1 >= 0.0 && config_.beta1 < 1.0) ||
      !(config_.beta2 >= 0.0 && config_.beta2 < 1.0) || !(config_.epsilon > 0.0) ||
      config_.max_restarts < 0 || config_.initialisations < 1) {
    throw std::invalid_argument(
        "Trainer: batch_size " + std::to_string(config_.batch_size) + ", epochs " +
        std::to_string(config_.epochs) + ", learning_rate " +
        std::to_string(config_.learning_rate) +
        ": expected batch_size >= 1, epochs >= 0, learning_rate > 0, betas in [0, 1), "
        "epsilon > 0, max_restarts >= 0, initialisations >= 1");
  }
}

Trainer::ConstantSigma Trainer::constant_sigma(const std::vector<GraphSample>& samples,
                                               const ErrorModelConfig& config) {
  const ErrorDistribution dist = config.distribution;
  const double dim = dimensions(dist);
  // Constant-sigma optimum: sigma^2 = mean(e^2) / dim, NLL = dim log sigma + dim / 2.
  double sum_sq = 0.0;
  double pairs = 0.0;
  for (const GraphSample& s : samples) {
    const Eigen::MatrixXd e = relative_errors(s);
    sum_sq += 0.5 * e.squaredNorm();  // each pair appears twice
    pairs += ErrorModel::num_pairs(s);
  }
  ConstantSigma c;
  c.sigma = std::sqrt(std::max(sum_sq / pairs / dim, 1e-20));
  c.loss = dim * std::log(c.sigma) + 0.5 * dim;
  if (dist == ErrorDistribution::kStudentT) {
    // The t law at the Gaussian's sigma (a start, not its optimum): its NLL, pair by pair.
    double total = 0.0;
    for (const GraphSample& s : samples) {
      const Eigen::MatrixXd e = relative_errors(s);
      for (int k = 0; k < e.rows(); ++k) {
        for (int l = k + 1; l < e.cols(); ++l) {
          total += negative_log_likelihood(dist, e(k, l), c.sigma, config.dof);
        }
      }
    }
    c.loss = total / pairs;
  }
  return c;
}

double Trainer::mean_loss(const ErrorModel& model, const std::vector<GraphSample>& samples) {
  std::vector<const GraphSample*> all;
  for (const GraphSample& s : samples) all.push_back(&s);
  return model.mean_loss(all, nullptr);
}

TrainingSummary Trainer::train(const std::vector<GraphSample>& samples, ErrorModel* model,
                               const std::vector<GraphSample>& validation) const {
  if (samples.empty()) throw std::invalid_argument("Trainer::train: no training samples");
  for (size_t k = 0; k < samples.size(); ++k) {
    try {
      validate(samples[k], model->config().num_features);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("Trainer::train: sample " + std::to_string(k) + ": " + e.what());
    }
  }
  // The same for every initialisation: the feature scaling and the constant-sigma baseline.
  model->fit_feature_scaling(samples);
  const ConstantSigma baseline = constant_sigma(samples, model->config());
  TrainingSummary summary;
  std::vector<double> criteria;
  for (int k = 0; k < config_.initialisations; ++k) {
    // The first draws from the seed itself: one initialisation is the single training.
    const std::uint64_t seed =
        k == 0 ? config_.seed
               : config_.seed ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(k));
    ErrorModel candidate = *model;
    TrainingSummary s = descend(samples, &candidate, validation, baseline, seed);
    double criterion = std::numeric_limits<double>::infinity();
    if (s.converged) {
      if (s.best_epoch >= 0) {
        criterion = s.validation_loss[static_cast<size_t>(s.best_epoch)];
      } else {
        criterion = s.epoch_loss.empty() ? s.initial_loss : s.epoch_loss.back();
      }
    }
    criteria.push_back(criterion);
    // Ties keep the earlier; a failed first initialisation is still reported if all fail.
    const bool better =
        k == 0 || criterion < criteria[static_cast<size_t>(summary.kept_initialisation)];
    if (better) {
      summary = std::move(s);
      summary.kept_initialisation = k;
      *model = std::move(candidate);
    }
  }
  summary.initialisation_nll = criteria;
  if (!summary.converged) return summary;

  const ErrorDistribution dist = model->config().distribution;
  if (dist == ErrorDistribution::kStudentT && config_.fit_law) {
    summary.law_fitted_on_validation = !validation.empty();
    summary.law_fit = config_.law_fit;
    const std::vector<GraphSample>& fitted = validation.empty() ? samples : validation;
    summary.law = config_.law_fit == TrainerConfig::LawFit::kCalibration
                      ? fit_student_t_law_to_calibration(*model, fitted)
                      : fit_student_t_law(*model, fitted);
    apply_student_t_law(summary.law, model);
  }
  if (config_.initialisations > 1) {
    summary.message += "; kept initialisation " + std::to_string(summary.kept_initialisation + 1) +
                       " of " + std::to_string(config_.initialisations);
  }
  return summary;
}

TrainingSummary Trainer::descend(const std::vector<GraphSample>& samples, ErrorModel* model,
                                 const std::vector<GraphSample>& validation,
                                 const ConstantSigma& baseline, std::uint64_t seed) const {
  TrainingSummary summary;
  summary.baseline_loss = baseline.loss;
  const double sigma_const = baseline.sigma;

  std::vector<const GraphSample*> first_batch;
  for (size_t k = 0; k < samples.size() && static_cast<int>(k) < config_.batch_size; ++k) {
    first_batch.push_back(&samples[k]);
  }
  bool accepted = false;
  for (int attempt = 0; attempt <= config_.max_restarts && !accepted; ++attempt) {
    const std::uint64_t init_seed = seed * 7919ULL + static_cast<std::uint64_t>(attempt);
    model->initialize(init_seed);
    try {
      // Shift g's output bias so that the mean predicted log sigma is log sigma_const.
      double sum_s = 0.0;
      double count = 0.0;
      for (const GraphSample* s : first_batch) {
        const Eigen::MatrixXd sigma = model->predict(*s).sigma;
        const int n = s->num_keyframes();
        for (int k = 0; k < n; ++k) {
          for (int l = k + 1; l < n; ++l) {
            sum_s += std::log(std::max(sigma(k, l) - model->config().sigma_floor, 1e-300));
            count += 1.0;
          }
        }
      }
      Eigen::VectorXd theta = model->parameters();
      theta(model->g_output_bias_index()) += std::log(sigma_const) - sum_s / count;
      model->set_parameters(theta);
      const double first = model->mean_loss(first_batch, nullptr);
      accepted =
          std::isfinite(first) && first <= summary.baseline_loss + config_.max_initial_excess;
    } catch (const std::invalid_argument&) {
      accepted = false;  // ill-conditioned at this initialisation: draw again
    }
    if (accepted) {
      summary.init_seed = init_seed;
    } else {
      ++summary.restarts;
    }
  }
  if (!accepted) {
    summary.message = "no acceptable initialisation in " + std::to_string(summary.restarts) +
                      " attempts (first-batch NLL above baseline + " +
                      std::to_string(config_.max_initial_excess) + ")";
    return summary;
  }
  summary.initial_loss = mean_loss(*model, samples);

  // Adam.
  const int p = model->num_parameters();
  Eigen::VectorXd m1 = Eigen::VectorXd::Zero(p);
  Eigen::VectorXd m2 = Eigen::VectorXd::Zero(p);
  Eigen::VectorXd grad(p);
  long long step = 0;
  Eigen::VectorXd best_theta;
  double best_validation = std::numeric_limits<double>::infinity();
  NormalSampler shuffle_rng(seed * 104729ULL + 17ULL);
  std::vector<int> order(samples.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    for (size_t k = order.size(); k > 1; --k) {  // Fisher-Yates, our own draws
      const size_t j = static_cast<size_t>(shuffle_rng.uniform() * static_cast<double>(k));
      std::swap(order[k - 1], order[std::min(j, k - 1)]);
    }
    for (size_t start = 0; start < order.size(); start += static_cast<size_t>(config_.batch_size)) {
      std::vector<const GraphSample*> batch;
      for (size_t k = start;
           k < order.size() && k < start + static_cast<size_t>(config_.batch_size); ++k) {
        batch.push_back(&samples[static_cast<size_t>(order[k])]);
      }
      try {
        model->mean_loss(batch, &grad);
      } catch (const std::invalid_argument&) {
        ++summary.skipped_batches;
        continue;
      }
      if (!grad.allFinite()) {
        ++summary.skipped_batches;
        continue;
      }
      ++step;
      m1 = config_.beta1 * m1 + (1.0 - config_.beta1) * grad;
      m2 = config_.beta2 * m2 + (1.0 - config_.beta2) * grad.cwiseAbs2();
      const double c1 = 1.0 - std::pow(config_.beta1, static_cast<double>(step));
      const double c2 = 1.0 - std::pow(config_.beta2, static_cast<double>(step));
      const Eigen::VectorXd update =
          config_.learning_rate *
          (m1 / c1).cwiseQuotient(((m2 / c2).cwiseSqrt().array() + config_.epsilon).matrix());
      model->set_parameters(model->parameters() - update);
    }
    summary.epoch_loss.push_back(mean_loss(*model, samples));
    if (!validation.empty()) {
      const double v = mean_loss(*model, validation);
      summary.validation_loss.push_back(v);
      if (v < best_validation) {
        best_validation = v;
        best_theta = model->parameters();
        summary.best_epoch = epoch;
      }
    }
  }
  if (summary.best_epoch >= 0) model->set_parameters(best_theta);
  summary.converged = true;
  summary.message =
      "trained " + std::to_string(config_.epochs) + " epochs, " + std::to_string(step) + " steps";
  return summary;
}

}  // namespace skyobs::error_model
