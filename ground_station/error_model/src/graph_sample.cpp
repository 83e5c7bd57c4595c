// SPDX-License-Identifier: MIT
#include "skyobs/error_model/graph_sample.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skyobs::error_model {

bool is_connected(int n, const std::vector<CovisibilityEdge>& edges) {
  if (n <= 0) return false;
  std::vector<std::vector<int>> adjacent(static_cast<size_t>(n));
  for (const CovisibilityEdge& e : edges) {
    adjacent[static_cast<size_t>(e.i)].push_back(e.j);
    adjacent[static_cast<size_t>(e.j)].push_back(e.i);
  }
  std::vector<bool> seen(static_cast<size_t>(n), false);
  std::vector<int> stack{0};
  seen[0] = true;
  int reached = 1;
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    for (int l : adjacent[static_cast<size_t>(k)]) {
      if (!seen[static_cast<size_t>(l)]) {
        seen[static_cast<size_t>(l)] = true;
        ++reached;
        stack.push_back(l);
      }
    }
  }
  return reached == n;
}

std::vector<int> keep_largest_component(GraphSample* sample) {
  const int n = sample->num_keyframes();
  std::vector<int> identity(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) identity[static_cast<size_t>(k)] = k;
  for (const CovisibilityEdge& e : sample->edges) {
    if (e.i < 0 || e.i >= n || e.j < 0 || e.j >= n) return identity;
  }
  if (n == 0 || is_connected(n, sample->edges)) return identity;
  // Components by union-find, each labelled by its smallest index.
  std::vector<int> parent = identity;
  auto root = [&parent](int k) {
    while (parent[static_cast<size_t>(k)] != k) {
      int& up = parent[static_cast<size_t>(k)];
      up = parent[static_cast<size_t>(up)];  // path halving
      k = up;
    }
    return k;
  };
  for (const CovisibilityEdge& e : sample->edges) {
    const int a = root(e.i), b = root(e.j);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<int> size(static_cast<size_t>(n), 0);
  for (int k = 0; k < n; ++k) ++size[static_cast<size_t>(root(k))];
  int best = 0;
  for (int k = 0; k < n; ++k) {
    if (size[static_cast<size_t>(k)] > size[static_cast<size_t>(best)])
      best = k;  // first of the largest
  }
  std::vector<int> index(static_cast<size_t>(n), -1);
  std::vector<int> kept;
  for (int k = 0; k < n; ++k) {
    if (root(k) != best) continue;
    index[static_cast<size_t>(k)] = static_cast<int>(kept.size());
    kept.push_back(k);
  }
  GraphSample out;
  for (const int k : kept) {
    out.p_WK_estimate.push_back(sample->p_WK_estimate.at(static_cast<size_t>(k)));
    out.p_WK_truth.push_back(sample->p_WK_truth.at(static_cast<size_t>(k)));
  }
  for (const CovisibilityEdge& e : sample->edges) {
    if (index[static_cast<size_t>(e.i)] < 0) continue;  // (then both ends are out)
    CovisibilityEdge f = e;
    f.i = index[static_cast<size_t>(e.i)];
    f.j = index[static_cast<size_t>(e.j)];
    out.edges.push_back(std::move(f));
  }
  if (sample->has_baseline()) {
    const auto m = static_cast<Eigen::Index>(kept.size());
    out.baseline_sigma.resize(m, m);
    for (Eigen::Index a = 0; a < m; ++a) {
      for (Eigen::Index b = 0; b < m; ++b) {
        out.baseline_sigma(a, b) =
            sample->baseline_sigma(kept[static_cast<size_t>(a)], kept[static_cast<size_t>(b)]);
      }
    }
  }
  *sample = std::move(out);
  return index;
}

void validate(const GraphSample& sample, int num_features) {
  const int n = sample.num_keyframes();
  if (n < 2) {
    throw std::invalid_argument("GraphSample: " + std::to_string(n) +
                                " keyframes, expected at least 2");
  }
  if (sample.p_WK_estimate.size() != sample.p_WK_truth.size()) {
    throw std::invalid_argument("GraphSample: " + std::to_string(sample.p_WK_estimate.size()) +
                                " estimated positions for " + std::to_string(n) +
                                " true ones, expected as many");
  }
  for (int k = 0; k < n; ++k) {
    if (!sample.p_WK_estimate[static_cast<size_t>(k)].allFinite() ||
        !sample.p_WK_truth[static_cast<size_t>(k)].allFinite()) {
      throw std::invalid_argument("GraphSample: keyframe " + std::to_string(k) +
                                  " has a non-finite position");
    }
  }
  for (size_t e = 0; e < sample.edges.size(); ++e) {
    const CovisibilityEdge& edge = sample.edges[e];
    if (edge.i < 0 || edge.i >= n || edge.j < 0 || edge.j >= n || edge.i == edge.j) {
      throw std::invalid_argument("GraphSample: edge " + std::to_string(e) + " (" +
                                  std::to_string(edge.i) + ", " + std::to_string(edge.j) +
                                  ") expected two distinct keyframes in [0, " + std::to_string(n) +
                                  ")");
    }
    if (edge.x.size() != num_features || !edge.x.allFinite()) {
      throw std::invalid_argument("GraphSample: edge " + std::to_string(e) + " has " +
                                  std::to_string(edge.x.size()) +
                                  " features (or non-finite ones), expected " +
                                  std::to_string(num_features) + " finite values");
    }
  }
  if (!is_connected(n, sample.edges)) {
    throw std::invalid_argument("GraphSample: the covisibility graph of " + std::to_string(n) +
                                " keyframes is disconnected; the resistance distance between "
                                "components is infinite (split the sample)");
  }
  if (sample.has_baseline()) {
    const Eigen::MatrixXd& b = sample.baseline_sigma;
    if (b.rows() != n || b.cols() != n) {
      throw std::invalid_argument("GraphSample: baseline_sigma is " + std::to_string(b.rows()) +
                                  " x " + std::to_string(b.cols()) + ", expected " +
                                  std::to_string(n) + " x " + std::to_string(n));
    }
    for (int k = 0; k < n; ++k) {
      for (int l = 0; l < n; ++l) {
        const double v = b(k, l);
        const bool ok = k == l ? v == 0.0 : (std::isfinite(v) && v > 0.0 && v == b(l, k));
        if (!ok) {
          throw std::invalid_argument(
              "GraphSample: baseline_sigma(" + std::to_string(k) + ", " + std::to_string(l) +
              ") = " + std::to_string(v) +
              ", expected 0 on the diagonal, finite, > 0 and symmetric off it");
        }
      }
    }
  }
}

Eigen::MatrixXd relative_errors(const GraphSample& sample) {
  const int n = sample.num_keyframes();
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d d_k =
        sample.p_WK_estimate[static_cast<size_t>(k)] - sample.p_WK_truth[static_cast<size_t>(k)];
    for (int l = k + 1; l < n; ++l) {
      const Eigen::Vector3d d_l =
          sample.p_WK_estimate[static_cast<size_t>(l)] - sample.p_WK_truth[static_cast<size_t>(l)];
      // thesis eq. 3.5: (p^_k - p^_l) - (p_k - p_l) = (p^_k - p_k) - (p^_l - p_l).
      e(k, l) = e(l, k) = (d_k - d_l).norm();
    }
  }
  return e;
}

}  // namespace skyobs::error_model
