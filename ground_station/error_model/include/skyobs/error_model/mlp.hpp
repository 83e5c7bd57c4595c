// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace skyobs::error_model {

/// A fully connected network: ReLU on every hidden layer, linear output.
///   a_0 = x,  z_l = W_l a_{l-1} + b_l,  a_l = max(0, z_l) (l < L),  y = z_L.
/// Its parameters live outside it, in one flat vector (W_1 column-major, b_1, W_2, ...), so
/// that a model concatenates several networks and one optimiser updates them all.
/// Samples are the columns of the input matrix.
class Mlp {
 public:
  /// Cached activations of one forward pass, for backward().
  struct Cache {
    std::vector<Eigen::MatrixXd> a;  ///< a_0 ... a_{L-1}: the inputs of each layer
  };

  /// @param sizes input size, hidden sizes..., output size (at least 2 entries, all >= 1).
  /// @throws std::invalid_argument otherwise.
  explicit Mlp(std::vector<int> sizes);

  const std::vector<int>& sizes() const { return sizes_; }
  int input_size() const { return sizes_.front(); }
  int output_size() const { return sizes_.back(); }
  int num_parameters() const { return num_parameters_; }

  /// He initialisation (normal with variance 2 / fan_in, zero biases) from a seeded
  /// generator; writes num_parameters() values at theta.
  void initialize(std::uint64_t seed, double* theta) const;

  /// Y = f(X). X: input_size() x N. Fills cache when not null.
  /// @throws std::invalid_argument on a wrong number of rows.
  Eigen::MatrixXd forward(const double* theta, const Eigen::MatrixXd& x, Cache* cache) const;

  /// Reverse mode: given dL/dY (output_size() x N), adds dL/dtheta to grad_theta and returns
  /// dL/dX (input_size() x N).
  Eigen::MatrixXd backward(const double* theta, const Cache& cache, const Eigen::MatrixXd& dy,
                           double* grad_theta) const;

 private:
  std::vector<int> sizes_;
  std::vector<int> offsets_;  // start of W_l in theta; b_l follows it
  int num_parameters_ = 0;
};

/// Standard normal draws by Box-Muller over std::mt19937_64 (whose output the standard
/// fixes), spelled out because std::normal_distribution differs between libraries: the
/// same seed gives the same numbers everywhere.
class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed);
  double operator()();
  /// Uniform in [0, 1).
  double uniform();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace skyobs::error_model
