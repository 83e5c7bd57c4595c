// SPDX-License-Identifier: MIT
#include "skyobs/error_model/synthetic_graphs.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "skyobs/error_model/edge_features.hpp"
#include "skyobs/error_model/mlp.hpp"
#include "skyobs/error_model/resistance_distance.hpp"

namespace skyobs::error_model {
namespace {

constexpr double kAlongLegSpacing = 20.0;  // [m]
constexpr double kLegSpacing = 40.0;       // [m]
constexpr double kHeight = 150.0;          // [m] thesis 3.5.1

std::array<double, EdgeFeatures::kBins> random_histogram(NormalSampler& rng) {
  std::array<double, EdgeFeatures::kBins> h{};
  double sum = 0.0;
  for (double& v : h) {
    v = -std::log(1.0 - rng.uniform());  // exponential: normalised, a flat Dirichlet
    sum += v;
  }
  for (double& v : h) v /= sum;
  return h;
}

}  // namespace

SyntheticGraph make_synthetic_graph(const SyntheticGraphConfig& config, std::uint64_t seed) {
  if (config.min_keyframes < 2 || config.max_keyframes < config.min_keyframes ||
      config.keyframes_per_leg < 2 || !(config.error_scale > 0.0)) {
    throw std::invalid_argument("make_synthetic_graph: keyframes [" +
                                std::to_string(config.min_keyframes) + ", " +
                                std::to_string(config.max_keyframes) + "], per leg " +
                                std::to_string(config.keyframes_per_leg) +
                                ", expected 2 <= min <= max, per leg >= 2, error_scale > 0");
  }
  if (config.distribution == ErrorDistribution::kStudentT &&
      !(config.dof >= 1.0 && config.dof <= 1000.0 && config.dof == std::floor(config.dof))) {
    throw std::invalid_argument("make_synthetic_graph: dof " + std::to_string(config.dof) +
                                ", expected an integer in [1, 1000] (a sum of squared normals)");
  }
  NormalSampler rng(seed);
  const int n = config.min_keyframes +
                static_cast<int>(rng.uniform() * (config.max_keyframes - config.min_keyframes + 1));
  const int per_leg = config.keyframes_per_leg;
  SyntheticGraph out;
  GraphSample& s = out.sample;
  auto leg_of = [&](int k) { return k / per_leg; };
  auto along_of = [&](int k) {
    const int a = k % per_leg;
    return leg_of(k) % 2 == 0 ? a : per_leg - 1 - a;  // back and forth
  };
  for (int k = 0; k < n; ++k) {
    s.p_WK_truth.emplace_back(along_of(k) * kAlongLegSpacing, leg_of(k) * kLegSpacing, kHeight);
  }
  std::vector<std::pair<int, int>> topology;
  for (int k = 0; k + 1 < n; ++k) {
    topology.emplace_back(k, k + 1);
    if (k + 2 < n && rng.uniform() < 0.5) topology.emplace_back(k, k + 2);
  }
  for (int k = 0; k < n; ++k) {
    for (int l = k + 2; l < n; ++l) {
      if (leg_of(l) == leg_of(k) + 1 && along_of(l) == along_of(k) && l != k + 1 &&
          rng.uniform() < config.cross_leg_probability) {
        topology.emplace_back(k, l);
      }
    }
  }
  Eigen::VectorXd a_true(static_cast<Eigen::Index>(topology.size()));
  for (size_t e = 0; e < topology.size(); ++e) {
    EdgeFeatures f;
    f.num_covisible = 10 + static_cast<int>(rng.uniform() * 191.0);
    f.parallax = random_histogram(rng);
    f.distance = random_histogram(rng);
    f.other_observations = random_histogram(rng);
    f.saliency = random_histogram(rng);
    f.overlap_area = 5.0e3 + 2.0e4 * rng.uniform();
    double h = 0.0;
    for (int b = 3; b < EdgeFeatures::kBins; ++b) h += f.parallax[static_cast<size_t>(b)];
    a_true(static_cast<Eigen::Index>(e)) = (f.num_covisible / 50.0) * (0.25 + h);
    s.edges.push_back(CovisibilityEdge{topology[e].first, topology[e].second, f.to_vector()});
  }
  const ResistanceDistance truth(n, topology, a_true);
  out.true_sigma = config.error_scale * truth.resistances().cwiseSqrt();
  // d = error_scale U^-1 z with U^T U = L + J/n: cov(d) = error_scale^2 (L + J/n)^-1.
  Eigen::MatrixXd l_plus_j = truth.laplacian_pseudoinverse();
  l_plus_j.array() += 1.0 / n;
  l_plus_j = l_plus_j.inverse().eval();  // back to L + J/n, well conditioned by construction
  const Eigen::LLT<Eigen::MatrixXd> llt(l_plus_j);
  const int axes = config.distribution == ErrorDistribution::kHalfNormal ? 1 : 3;
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(n, 3);
  for (int axis = 0; axis < axes; ++axis) {
    for (int k = 0; k < n; ++k) z(k, axis) = rng();
  }
  double graph_scale = 1.0;  // Student t: one chi-square draw for the whole graph
  if (config.distribution == ErrorDistribution::kStudentT) {
    double w = 0.0;
    for (int q = 0; q < static_cast<int>(config.dof); ++q) {
      const double x = rng();
      w += x * x;
    }
    graph_scale = std::sqrt(config.dof / w);
  }
  const Eigen::MatrixXd d = graph_scale * config.error_scale * llt.matrixU().solve(z);
  for (int k = 0; k < n; ++k) {
    s.p_WK_estimate.push_back(s.p_WK_truth[static_cast<size_t>(k)] + d.row(k).transpose());
  }
  return out;
}

std::vector<SyntheticGraph> make_synthetic_dataset(const SyntheticGraphConfig& config, int count,
                                                   std::uint64_t seed) {
  std::vector<SyntheticGraph> out;
  for (int k = 0; k < count; ++k) {
    out.push_back(make_synthetic_graph(config, seed * 1000003ULL + static_cast<std::uint64_t>(k)));
  }
  return out;
}

}  // namespace skyobs::error_model
