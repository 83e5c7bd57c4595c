// SPDX-License-Identifier: MIT
#include "skyobs/error_model/mlp.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include "skyobs/math/constants.hpp"

namespace skyobs::error_model {
namespace {
using skyobs::math::kTwoPi;
}  // namespace

NormalSampler::NormalSampler(std::uint64_t seed) : engine_(seed) {}

double NormalSampler::uniform() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double NormalSampler::operator()() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

Mlp::Mlp(std::vector<int> sizes) : sizes_(std::move(sizes)) {
  if (sizes_.size() < 2) {
    throw std::invalid_argument("Mlp: " + std::to_string(sizes_.size()) +
                                " layer sizes, expected input and output at least");
  }
  for (size_t l = 0; l < sizes_.size(); ++l) {
    if (sizes_[l] < 1) {
      throw std::invalid_argument("Mlp: layer " + std::to_string(l) + " has size " +
                                  std::to_string(sizes_[l]) + ", expected >= 1");
    }
  }
  for (size_t l = 1; l < sizes_.size(); ++l) {
    offsets_.push_back(num_parameters_);
    num_parameters_ += sizes_[l] * sizes_[l - 1] + sizes_[l];
  }
}

void Mlp::initialize(std::uint64_t seed, double* theta) const {
  NormalSampler normal(seed);
  for (size_t l = 1; l < sizes_.size(); ++l) {
    const int in = sizes_[l - 1];
    const int out = sizes_[l];
    const double scale = std::sqrt(2.0 / in);  // He et al. 2015, for ReLU
    double* w = theta + offsets_[l - 1];
    for (int k = 0; k < out * in; ++k) w[k] = scale * normal();
    for (int k = 0; k < out; ++k) w[out * in + k] = 0.0;
  }
}

Eigen::MatrixXd Mlp::forward(const double* theta, const Eigen::MatrixXd& x, Cache* cache) const {
  if (x.rows() != input_size()) {
    throw std::invalid_argument("Mlp::forward: input has " + std::to_string(x.rows()) +
                                " rows, expected " + std::to_string(input_size()));
  }
  if (cache) cache->a.clear();
  Eigen::MatrixXd a = x;
  const size_t num_layers = sizes_.size() - 1;
  for (size_t l = 0; l < num_layers; ++l) {
    const int in = sizes_[l];
    const int out = sizes_[l + 1];
    Eigen::Map<const Eigen::MatrixXd> w(theta + offsets_[l], out, in);
    Eigen::Map<const Eigen::VectorXd> b(theta + offsets_[l] + out * in, out);
    Eigen::MatrixXd z = w * a;
    z.colwise() += b;
    if (cache) cache->a.push_back(std::move(a));
    a = (l + 1 < num_layers) ? Eigen::MatrixXd(z.cwiseMax(0.0)) : z;
  }
  return a;
}

Eigen::MatrixXd Mlp::backward(const double* theta, const Cache& cache, const Eigen::MatrixXd& dy,
                              double* grad_theta) const {
  const size_t num_layers = sizes_.size() - 1;
  if (cache.a.size() != num_layers || dy.rows() != output_size() ||
      dy.cols() != cache.a.front().cols()) {
    throw std::invalid_argument("Mlp::backward: cache or dL/dY (" + std::to_string(dy.rows()) +
                                " x " + std::to_string(dy.cols()) +
                                ") does not match the forward pass");
  }
  Eigen::MatrixXd dz = dy;  // dL/dz_l, starting at the linear output
  for (size_t l = num_layers; l-- > 0;) {
    const int in = sizes_[l];
    const int out = sizes_[l + 1];
    const Eigen::MatrixXd& a_in = cache.a[l];
    Eigen::Map<const Eigen::MatrixXd> w(theta + offsets_[l], out, in);
    Eigen::Map<Eigen::MatrixXd> dw(grad_theta + offsets_[l], out, in);
    Eigen::Map<Eigen::VectorXd> db(grad_theta + offsets_[l] + out * in, out);
    dw.noalias() += dz * a_in.transpose();
    db += dz.rowwise().sum();
    Eigen::MatrixXd da = w.transpose() * dz;
    if (l > 0) {
      // a_in = max(0, z_{l-1}): the ReLU passes the gradient where its output is positive.
      dz = (a_in.array() > 0.0).select(da, 0.0);
    } else {
      return da;
    }
  }
  return Eigen::MatrixXd();  // unreachable: num_layers >= 1
}

}  // namespace skyobs::error_model
