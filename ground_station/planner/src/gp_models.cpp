// SPDX-License-Identifier: MIT
#include "skyobs/planner/gp_models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>

#include "skyobs/gp/information_metrics.hpp"

namespace skyobs::planner {
namespace {

// r^2 beyond which the kernel is taken as exactly 0, as gp::SeArdKernel does (2 x 46):
// clamping there keeps exp() away from subnormal numbers.
constexpr double kMaxSquaredDistance = 2.0 * gp::kMaxHalfSquaredDistance;  // [-]

}  // namespace

GpWindModel::GpWindModel(const gp::GaussianProcess& gp_x, const gp::GaussianProcess& gp_y,
                         const gp::GaussianProcess& gp_z) {
  components_.push_back(snapshot(gp_x));
  components_.push_back(snapshot(gp_y));
  components_.push_back(snapshot(gp_z));
}

GpWindModel::Component GpWindModel::snapshot(const gp::GaussianProcess& gp) {
  Component c;
  const gp::Hyperparameters& h = gp.hyperparameters();
  c.inverse_length_scales = h.length_scales.array().inverse();
  const int n = gp.size();
  c.scaled_inputs = gp.inputs().array().rowwise() * c.inverse_length_scales.transpose();
  // Relative to the mean sample position so that single precision keeps its digits far
  // from the origin: (x - X) = (x - o) - (X - o).
  c.origin = n > 0 ? Eigen::Array3d(c.scaled_inputs.leftCols(3).colwise().mean().transpose())
                   : Eigen::Array3d::Zero();
  c.scaled_space = (c.scaled_inputs.leftCols(3).rowwise() - c.origin.transpose()).cast<float>();
  if (n == 0) {
    c.weights.resize(0);
    return c;
  }
  // K = K_f(X, X) + (sigma_n^2 + jitter) I, the matrix the GP factors (eq. 1.2).
  Eigen::MatrixXd K = gp.kernel().matrix(gp.inputs(), gp.inputs());
  K.diagonal().array() += gp.kernel().noise_variance() + gp.jitter();
  gp::RobustCholesky factor;
  factor.factor(K);
  Eigen::VectorXd alpha = gp.targets();
  factor.matrixL().triangularView<Eigen::Lower>().solveInPlace(alpha);
  factor.matrixL().triangularView<Eigen::Lower>().transpose().solveInPlace(alpha);
  c.weights = gp.kernel().prior_variance() * alpha;
  return c;
}

const std::vector<Eigen::VectorXf>& GpWindModel::time_weights(double t) const {
  for (std::size_t i = 0; i < cached_times_.size(); ++i) {
    if (cached_times_[i] == t) return cached_weights_[i];
  }
  constexpr std::size_t kMaxCachedTimes = 256;  // [-] a plan needs m = 20
  if (cached_times_.size() >= kMaxCachedTimes) {
    cached_times_.clear();
    cached_weights_.clear();
  }
  std::vector<Eigen::VectorXf> weights;
  for (const Component& c : components_) {
    const Eigen::ArrayXd dt2 = (c.scaled_inputs.col(3) - t * c.inverse_length_scales[3]).square();
    weights.push_back(
        ((-0.5 * dt2.min(kMaxSquaredDistance)).exp() * c.weights.array()).cast<float>().matrix());
  }
  cached_times_.push_back(t);
  cached_weights_.push_back(std::move(weights));
  return cached_weights_.back();
}

Eigen::Vector3d GpWindModel::mean_wind(const Eigen::Vector3d& p_W, double t) const {
  const std::vector<Eigen::VectorXf>& weights = time_weights(t);
  Eigen::Vector3d v_W;
  for (int k = 0; k < 3; ++k) {
    const Component& c = components_[k];
    if (c.weights.size() == 0) {
      v_W[k] = 0.0;  // empty GP: the prior mean
      continue;
    }
    // k_f(x*, X) = sigma_f^2 exp(-1/2 (r_space^2 + r_time^2)); sigma_f^2 and the time
    // factor are in `weights`. Single precision here (see the class comment).
    const float x = static_cast<float>(p_W.x() * c.inverse_length_scales[0] - c.origin[0]);
    const float y = static_cast<float>(p_W.y() * c.inverse_length_scales[1] - c.origin[1]);
    const float z = static_cast<float>(p_W.z() * c.inverse_length_scales[2] - c.origin[2]);
    r2_ = (c.scaled_space.col(0) - x).square() + (c.scaled_space.col(1) - y).square() +
          (c.scaled_space.col(2) - z).square();
    r2_ = (-0.5f * r2_.min(static_cast<float>(kMaxSquaredDistance))).exp();
    v_W[k] = static_cast<double>(r2_.matrix().dot(weights[k]));
  }
  return v_W;
}

GpInformationModel::GpInformationModel(const std::vector<const gp::GaussianProcess*>& gps,
                                       const Options& options)
    : options_(options) {
  if (gps.empty()) throw std::invalid_argument("planner::GpInformationModel: no GP");
  if (options_.max_conditioning_samples < 0) {
    throw std::invalid_argument("planner::GpInformationModel: max_conditioning_samples = " +
                                std::to_string(options_.max_conditioning_samples) +
                                ", expected >= 0");
  }
  gp::InformationNormalizer::Options n;
  n.airspeed = options_.airspeed;
  n.sample_period = options_.sample_period;
  n.num_samples = options_.samples_per_uav;
  n.max_climb_rate = options_.max_climb_rate;
  for (std::size_t k = 0; k < gps.size(); ++k) {
    if (gps[k] == nullptr) {
      throw std::invalid_argument("planner::GpInformationModel: GP " + std::to_string(k) +
                                  " is null");
    }
    const gp::GaussianProcess& g = *gps[k];
    Component c{gp::SeArdKernel(g.hyperparameters()),
                gp::InformationNormalizer(g.hyperparameters(), n),
                g.inputs(),
                gp::Inputs(),
                Eigen::ArrayXXd(),
                gp::RobustCholesky()};
    const int keep = std::min<int>(g.size(), options_.max_conditioning_samples);
    c.subset = c.all_inputs.bottomRows(keep);
    factor(&c);
    components_.push_back(std::move(c));
  }
}

void GpInformationModel::kernel_matrix(const Eigen::ArrayXXd& A, const Eigen::ArrayXXd& B,
                                       double prior, Eigen::MatrixXd* K) {
  K->resize(A.rows(), B.rows());
  Eigen::ArrayXd half_r2(A.rows());
  for (Eigen::Index j = 0; j < B.rows(); ++j) {
    half_r2 = 0.5 * ((A.col(0) - B(j, 0)).square() + (A.col(1) - B(j, 1)).square() +
                     (A.col(2) - B(j, 2)).square() + (A.col(3) - B(j, 3)).square());
    K->col(j) = (half_r2 > gp::kMaxHalfSquaredDistance)
                    .select(0.0, prior * (-half_r2.min(gp::kMaxHalfSquaredDistance)).exp())
                    .matrix();
  }
}

void GpInformationModel::factor(Component* c) const {
  const Eigen::Array4d inverse_l = c->kernel.hyperparameters().length_scales.array().inverse();
  c->scaled_subset = c->subset.array().rowwise() * inverse_l.transpose();
  if (c->subset.rows() == 0) return;
  Eigen::MatrixXd K = c->kernel.matrix(c->subset, c->subset);
  K.diagonal().array() += c->kernel.noise_variance();
  c->factor.factor(K);
}

void GpInformationModel::prepare(const SamplePoints& starts, double reach) {
  if (starts.rows() == 0 || !(reach >= 0.0)) {
    throw std::invalid_argument(
        "planner::GpInformationModel::prepare: " + std::to_string(starts.rows()) +
        " starts, reach " + std::to_string(reach) + " m, expected >= 1 start, reach >= 0");
  }
  for (Component& c : components_) {
    const int n = static_cast<int>(c.all_inputs.rows());
    const int keep = std::min(n, options_.max_conditioning_samples);
    if (keep == n) continue;  // all samples kept; the factor is already that of all of them
    const gp::Input& l = c.kernel.hyperparameters().length_scales;
    std::vector<std::pair<double, int>> score(n);
    for (int s = 0; s < n; ++s) {
      double best = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < starts.rows(); ++j) {
        double d2 = 0.0;
        for (int d = 0; d < 3; ++d) {
          const double gap =
              std::max(0.0, std::abs(c.all_inputs(s, d) - starts(j, d)) - reach) / l[d];
          d2 += gap * gap;
        }
        const double dt = std::max(0.0, starts(j, 3) - c.all_inputs(s, 3)) / l[3];
        best = std::min(best, d2 + dt * dt);
      }
      score[s] = {best, -s};  // ties: newer (larger index) first
    }
    std::partial_sort(score.begin(), score.begin() + keep, score.end());
    std::vector<int> chosen(keep);
    for (int i = 0; i < keep; ++i) chosen[i] = -score[i].second;
    std::sort(chosen.begin(), chosen.end());
    c.subset.resize(keep, gp::kInputDim);
    for (int i = 0; i < keep; ++i) c.subset.row(i) = c.all_inputs.row(chosen[i]);
    factor(&c);
  }
}

double GpInformationModel::utility(const SamplePoints& X_new, int num_uavs) const {
  if (num_uavs < 1 || X_new.rows() % num_uavs != 0) {
    throw std::invalid_argument(
        "planner::GpInformationModel::utility: " + std::to_string(X_new.rows()) + " samples for " +
        std::to_string(num_uavs) + " UAVs, expected a positive multiple of the UAV count");
  }
  double sum = 0.0;
  for (const Component& c : components_) {
    const gp::Hyperparameters& h = c.kernel.hyperparameters();
    scaled_new_ = X_new.array().rowwise() * h.length_scales.array().inverse().transpose();
    // Sigma_new|S = K_f(X_new, X_new) - V^T V, V = L^-1 K_f(S, X_new) (eq. 1.5).
    kernel_matrix(scaled_new_, scaled_new_, c.kernel.prior_variance(), &sigma_);
    if (c.subset.rows() > 0) {
      kernel_matrix(c.scaled_subset, scaled_new_, c.kernel.prior_variance(), &V_);
      c.factor.matrixL().triangularView<Eigen::Lower>().solveInPlace(V_);
      sigma_.selfadjointView<Eigen::Lower>().rankUpdate(V_.transpose(), -1.0);
    }
    const double v = gp::t_optimality(sigma_, h.sigma_n) / num_uavs;
    sum += c.normalizer.utility(v);
  }
  return sum / static_cast<double>(components_.size());
}

}  // namespace skyobs::planner
