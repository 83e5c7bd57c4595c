// SPDX-License-Identifier: MIT
#include "skyobs/error_model/error_model.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "skyobs/error_model/resistance_distance.hpp"

namespace skyobs::error_model {
namespace {

std::vector<int> f_sizes(const ErrorModelConfig& c) {
  std::vector<int> s{c.num_features};
  s.insert(s.end(), c.f_hidden.begin(), c.f_hidden.end());
  s.push_back(c.num_channels);
  return s;
}

std::vector<int> g_sizes(const ErrorModelConfig& c) {
  std::vector<int> s{c.num_channels};
  s.insert(s.end(), c.g_hidden.begin(), c.g_hidden.end());
  s.push_back(1);
  return s;
}

}  // namespace

double softplus(double x) {
  // log(1 + e^x) = max(x, 0) + log1p(e^-|x|)
  return std::max(x, 0.0) + std::log1p(std::exp(-std::abs(x)));
}

double sigmoid(double x) {
  if (x >= 0.0) return 1.0 / (1.0 + std::exp(-x));
  const double ex = std::exp(x);
  return ex / (1.0 + ex);
}

struct ErrorModel::Forward {
  std::vector<std::pair<int, int>> edges;
  Mlp::Cache f_cache;
  Eigen::MatrixXd u;                          // f output, w x m
  std::vector<Eigen::VectorXd> conductances;  // per channel, one per edge
  std::vector<std::unique_ptr<ResistanceDistance>> rd;
  std::vector<std::pair<int, int>> pairs;
  Eigen::MatrixXd log_r;  // w x P
  Mlp::Cache g_cache;
  Eigen::RowVectorXd s;  // g output, clamped
  Eigen::RowVectorXd sigma;
};

ErrorModel::ErrorModel(ErrorModelConfig config)
    : config_(std::move(config)), f_(f_sizes(config_)), g_(g_sizes(config_)) {
  if (!(config_.sigma_floor > 0.0)) {
    throw std::invalid_argument("ErrorModel: sigma_floor " + std::to_string(config_.sigma_floor) +
                                ", expected > 0");
  }
  if (config_.distribution == ErrorDistribution::kStudentT) set_dof(config_.dof);
  theta_ = Eigen::VectorXd::Zero(f_.num_parameters() + g_.num_parameters() + config_.num_channels);
  feature_mean_ = Eigen::VectorXd::Zero(config_.num_features);
  feature_scale_ = Eigen::VectorXd::Ones(config_.num_features);
}

void ErrorModel::set_dof(double dof) {
  if (!(dof > 0.0) || !std::isfinite(dof)) {
    throw std::invalid_argument("ErrorModel: dof " + std::to_string(dof) +
                                ", expected finite and > 0");
  }
  config_.dof = dof;
}

void ErrorModel::set_parameters(const Eigen::VectorXd& theta) {
  if (theta.size() != theta_.size() || !theta.allFinite()) {
    throw std::invalid_argument("ErrorModel::set_parameters: " + std::to_string(theta.size()) +
                                " values (or non-finite ones), expected " +
                                std::to_string(theta_.size()) + " finite values");
  }
  theta_ = theta;
}

void ErrorModel::set_feature_scaling(const Eigen::VectorXd& mean, const Eigen::VectorXd& scale) {
  if (mean.size() != config_.num_features || scale.size() != config_.num_features ||
      !mean.allFinite() || !(scale.array() > 0.0).all() || !scale.allFinite()) {
    throw std::invalid_argument("ErrorModel::set_feature_scaling: expected " +
                                std::to_string(config_.num_features) +
                                " finite means and positive scales");
  }
  feature_mean_ = mean;
  feature_scale_ = scale;
}

void ErrorModel::fit_feature_scaling(const std::vector<GraphSample>& samples) {
  const int d = config_.num_features;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d);
  Eigen::VectorXd sum_sq = Eigen::VectorXd::Zero(d);
  double count = 0.0;
  for (const GraphSample& s : samples) {
    for (const CovisibilityEdge& e : s.edges) {
      if (e.x.size() != d) {
        throw std::invalid_argument("ErrorModel::fit_feature_scaling: an edge has " +
                                    std::to_string(e.x.size()) + " features, expected " +
                                    std::to_string(d));
      }
      sum += e.x;
      sum_sq += e.x.cwiseAbs2();
      count += 1.0;
    }
  }
  if (count == 0.0) {
    throw std::invalid_argument("ErrorModel::fit_feature_scaling: no edges in the samples");
  }
  const Eigen::VectorXd mean = sum / count;
  Eigen::VectorXd scale = (sum_sq / count - mean.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  for (int k = 0; k < d; ++k) {
    if (!(scale(k) > 1e-9)) scale(k) = 1.0;  // a constant feature: leave it as it is
  }
  set_feature_scaling(mean, scale);
}

void ErrorModel::initialize(std::uint64_t seed) {
  // Two streams derived from the seed, so that f and g do not share draws.
  f_.initialize(seed * 2 + 1, theta_.data());
  g_.initialize(seed * 2 + 2, theta_.data() + f_.num_parameters());
  // softplus(rho) = c  <=>  rho = log(e^c - 1)
  const double rho = std::log(std::expm1(kInitialMinConductance));
  theta_.segment(rho_offset(), config_.num_channels).setConstant(rho);
}

void ErrorModel::run_graphs(const GraphSample& sample, Forward* fw, bool for_backward) const {
  validate(sample, config_.num_features);
  const int n = sample.num_keyframes();
  const int m = static_cast<int>(sample.edges.size());
  const int w = config_.num_channels;
  Eigen::MatrixXd x(config_.num_features, m);
  fw->edges.clear();
  for (int e = 0; e < m; ++e) {
    const CovisibilityEdge& edge = sample.edges[static_cast<size_t>(e)];
    x.col(e) = (edge.x - feature_mean_).cwiseQuotient(feature_scale_);
    fw->edges.emplace_back(edge.i, edge.j);
  }
  fw->u = f_.forward(theta_.data(), x, for_backward ? &fw->f_cache : nullptr);
  fw->rd.clear();
  fw->conductances.clear();
  for (int c = 0; c < w; ++c) {
    const double c_min = softplus(theta_(rho_offset() + c));
    Eigen::VectorXd a(m);
    for (int e = 0; e < m; ++e) a(e) = softplus(fw->u(c, e)) + c_min;
    fw->rd.push_back(std::make_unique<ResistanceDistance>(n, fw->edges, a));
    fw->conductances.push_back(std::move(a));
  }
}

void ErrorModel::run_forward(const GraphSample& sample, Forward* fw) const {
  run_graphs(sample, fw, true);
  const int n = sample.num_keyframes();
  const int w = config_.num_channels;
  fw->pairs.clear();
  fw->pairs.reserve(static_cast<size_t>(n * (n - 1) / 2));
  for (int k = 0; k < n; ++k) {
    for (int l = k + 1; l < n; ++l) fw->pairs.emplace_back(k, l);
  }
  const int p = static_cast<int>(fw->pairs.size());
  fw->log_r.resize(w, p);
  for (int c = 0; c < w; ++c) {
    const Eigen::MatrixXd& r = fw->rd[static_cast<size_t>(c)]->resistances();
    for (int q = 0; q < p; ++q) {
      const auto [k, l] = fw->pairs[static_cast<size_t>(q)];
      fw->log_r(c, q) = std::log(r(l, k));  // R > 0 between distinct nodes of a connected graph
    }
  }
  const Eigen::MatrixXd s =
      g_.forward(theta_.data() + f_.num_parameters(), fw->log_r, &fw->g_cache);
  fw->s = s.row(0).cwiseMax(-kMaxLogSigma).cwiseMin(kMaxLogSigma);
  fw->sigma = fw->s.array().exp() + config_.sigma_floor;
}

ErrorModel::Prediction ErrorModel::predict(const GraphSample& sample) const {
  Forward fw;
  run_graphs(sample, &fw, false);
  const int n = sample.num_keyframes();
  const int w = config_.num_channels;
  Prediction out;
  out.sigma = Eigen::MatrixXd::Zero(n, n);
  // g over the pairs (k < l, row by row) a chunk at a time, without the activations that
  // backward would need: a chunk's layers stay in the CPU cache, whereas all 125k pairs of a
  // 500-keyframe graph at once take ~10 MB per layer and spill out of it
  // (docs/results/slam_tuning.md).
  // Each pair's arithmetic is that of run_forward().
  constexpr int kPairsPerChunk = 2048;
  Eigen::MatrixXd log_r(w, kPairsPerChunk);
  std::vector<std::pair<int, int>> chunk;
  chunk.reserve(kPairsPerChunk);
  const double* theta_g = theta_.data() + f_.num_parameters();
  const auto flush = [&]() {
    const int q_count = static_cast<int>(chunk.size());
    for (int c = 0; c < w; ++c) {
      const Eigen::MatrixXd& r = fw.rd[static_cast<size_t>(c)]->resistances();
      for (int q = 0; q < q_count; ++q) {
        const auto [k, l] = chunk[static_cast<size_t>(q)];
        log_r(c, q) = std::log(r(l, k));
      }
    }
    const Eigen::MatrixXd s = g_.forward(theta_g, log_r.leftCols(q_count), nullptr);
    for (int q = 0; q < q_count; ++q) {
      const auto [k, l] = chunk[static_cast<size_t>(q)];
      const double s_q = std::min(std::max(s(0, q), -kMaxLogSigma), kMaxLogSigma);
      out.sigma(k, l) = out.sigma(l, k) = std::exp(s_q) + config_.sigma_floor;
    }
    chunk.clear();
  };
  for (int k = 0; k < n; ++k) {
    for (int l = k + 1; l < n; ++l) {
      chunk.emplace_back(k, l);
      if (static_cast<int>(chunk.size()) == kPairsPerChunk) flush();
    }
  }
  if (!chunk.empty()) flush();
  for (const auto& rd : fw.rd) out.resistances.push_back(rd->resistances());
  out.conductances = std::move(fw.conductances);
  return out;
}

double ErrorModel::loss(const GraphSample& sample, Eigen::VectorXd* grad) const {
  Forward fw;
  run_forward(sample, &fw);
  const Eigen::MatrixXd e = relative_errors(sample);
  const int p = static_cast<int>(fw.pairs.size());
  double total = 0.0;
  Eigen::MatrixXd ds(1, p);  // dl/ds
  for (int q = 0; q < p; ++q) {
    const auto [k, l] = fw.pairs[static_cast<size_t>(q)];
    const double sigma = fw.sigma(q);
    total += negative_log_likelihood(config_.distribution, e(k, l), sigma, config_.dof);
    const double s = fw.s(q);
    const bool clamped = s <= -kMaxLogSigma || s >= kMaxLogSigma;
    // sigma = exp(s) + floor: dsigma/ds = exp(s) = sigma - floor.
    ds(0, q) = clamped ? 0.0
                       : d_negative_log_likelihood_d_sigma(config_.distribution, e(k, l), sigma,
                                                           config_.dof) *
                             (sigma - config_.sigma_floor);
  }
  if (!grad) return total;
  if (grad->size() != theta_.size()) {
    throw std::invalid_argument("ErrorModel::loss: gradient of size " +
                                std::to_string(grad->size()) + ", expected " +
                                std::to_string(theta_.size()));
  }
  const int n = sample.num_keyframes();
  const int m = static_cast<int>(sample.edges.size());
  const int w = config_.num_channels;
  const Eigen::MatrixXd d_log_r = g_.backward(theta_.data() + f_.num_parameters(), fw.g_cache, ds,
                                              grad->data() + f_.num_parameters());
  Eigen::MatrixXd du(w, m);
  for (int c = 0; c < w; ++c) {
    const ResistanceDistance& rd = *fw.rd[static_cast<size_t>(c)];
    Eigen::MatrixXd g_r = Eigen::MatrixXd::Zero(n, n);  // dl/dR_kl, upper triangle
    for (int q = 0; q < p; ++q) {
      const auto [k, l] = fw.pairs[static_cast<size_t>(q)];
      g_r(k, l) = d_log_r(c, q) / rd.resistances()(k, l);  // d log R / dR = 1 / R
    }
    const Eigen::VectorXd da = rd.backward(g_r);
    const int rho_index = rho_offset() + c;
    // a = softplus(u) + softplus(rho)
    (*grad)(rho_index) += da.sum() * sigmoid(theta_(rho_index));
    for (int e = 0; e < m; ++e) du(c, e) = da(e) * sigmoid(fw.u(c, e));
  }
  f_.backward(theta_.data(), fw.f_cache, du, grad->data());
  return total;
}

double ErrorModel::mean_loss(const std::vector<const GraphSample*>& batch,
                             Eigen::VectorXd* grad) const {
  if (batch.empty()) throw std::invalid_argument("ErrorModel::mean_loss: empty batch");
  if (grad) *grad = Eigen::VectorXd::Zero(theta_.size());
  double total = 0.0;
  double pairs = 0.0;
  for (const GraphSample* s : batch) {
    total += loss(*s, grad);
    pairs += num_pairs(*s);
  }
  if (grad) *grad /= pairs;
  return total / pairs;
}

}  // namespace skyobs::error_model
