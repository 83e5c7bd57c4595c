// SPDX-License-Identifier: MIT
#include "skyobs/error_model/hessian_baseline.hpp"

#include <algorithm>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include "skyobs/error_model/mlp.hpp"

namespace skyobs::error_model {
namespace {

// A position standard deviation above this many times the extent of the map means that
// the bundle adjustment does not observe it: SPARSE_QR's rank test only catches exact
// deficiency, a near-singular J^T J would otherwise come out as astronomically large (but
// finite) numbers.
constexpr double kMaxStdOverMapExtent = 1e3;
// Smallest eigenvalue of the symmetric result allowed, relative to the largest, before it
// is taken for a failed inversion rather than a PSD covariance.
constexpr double kPsdTolerance = 1e-9;

// r = (pi(R_CM (p_M - p_MK)) - uv) / sigma: with the camera's position p_MK as parameter,
// x_C = R_CM p_M + p_CM = R_CM (p_M - p_MK).
struct ReprojectionResidual {
  PinholeIntrinsics k;
  Eigen::Vector2d uv;
  double inv_sigma;

  template <typename T>
  bool operator()(const T* q_CM, const T* p_MK, const T* p_M, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_CM);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> c(p_MK);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(p_M);
    const Eigen::Matrix<T, 3, 1> x_C = q * (p - c);
    r[0] = (k.fx * x_C.x() / x_C.z() + k.cx - uv.x()) * inv_sigma;
    r[1] = (k.fy * x_C.y() / x_C.z() + k.cy - uv.y()) * inv_sigma;
    return true;
  }
};

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("compute_hessian_baseline: " + what);
}

bool is_rotation(const Eigen::Matrix3d& r) {
  return r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         r.determinant() > 0.0;
}

void validate(const BundleAdjustmentDescription& ba) {
  const int num_k = static_cast<int>(ba.keyframes.size());
  const int num_p = static_cast<int>(ba.p_M_points.size());
  if (num_k < 2) fail(std::to_string(num_k) + " keyframes, expected at least 2");
  const PinholeIntrinsics& k = ba.intrinsics;
  if (!(k.fx > 0.0 && k.fy > 0.0 && std::isfinite(k.fx) && std::isfinite(k.fy) &&
        std::isfinite(k.cx) && std::isfinite(k.cy))) {
    fail("intrinsics fx " + std::to_string(k.fx) + ", fy " + std::to_string(k.fy) +
         ", expected finite and > 0");
  }
  if (!(ba.pixel_sigma > 0.0 && std::isfinite(ba.pixel_sigma))) {
    fail("pixel_sigma " + std::to_string(ba.pixel_sigma) + ", expected finite and > 0");
  }
  const MapToWorld& s = ba.map_to_world;
  if (!(s.scale > 0.0 && std::isfinite(s.scale)) || !is_rotation(s.R_WM) || !s.p_WM.allFinite()) {
    fail("map_to_world: scale " + std::to_string(s.scale) +
         ", expected a finite scale > 0 and a rotation R_WM");
  }
  for (int i = 0; i < num_k; ++i) {
    const BaKeyframe& kf = ba.keyframes[static_cast<size_t>(i)];
    if (!is_rotation(kf.R_CM) || !kf.p_CM.allFinite()) {
      fail("keyframe " + std::to_string(i) + ": expected a rotation R_CM and a finite p_CM");
    }
  }
  for (int j = 0; j < num_p; ++j) {
    if (!ba.p_M_points[static_cast<size_t>(j)].allFinite()) {
      fail("point " + std::to_string(j) + " is not finite");
    }
  }
  std::vector<int> per_keyframe(static_cast<size_t>(num_k), 0);
  std::vector<int> per_point(static_cast<size_t>(num_p), 0);
  for (size_t o = 0; o < ba.observations.size(); ++o) {
    const BaObservation& ob = ba.observations[o];
    if (ob.keyframe < 0 || ob.keyframe >= num_k || ob.point < 0 || ob.point >= num_p ||
        !ob.uv.allFinite() || !(ob.sigma >= 0.0 && std::isfinite(ob.sigma))) {
      fail("observation " + std::to_string(o) + " (keyframe " + std::to_string(ob.keyframe) +
           ", point " + std::to_string(ob.point) + "): expected keyframe in [0, " +
           std::to_string(num_k) + "), point in [0, " + std::to_string(num_p) +
           "), a finite pixel and a finite sigma >= 0");
    }
    const BaKeyframe& kf = ba.keyframes[static_cast<size_t>(ob.keyframe)];
    const double z = (kf.R_CM * ba.p_M_points[static_cast<size_t>(ob.point)] + kf.p_CM).z();
    if (!(z > 0.0)) {
      fail("observation " + std::to_string(o) + ": point " + std::to_string(ob.point) +
           " is behind keyframe " + std::to_string(ob.keyframe) + " (z_C = " + std::to_string(z) +
           "), expected z_C > 0");
    }
    ++per_keyframe[static_cast<size_t>(ob.keyframe)];
    ++per_point[static_cast<size_t>(ob.point)];
  }
  for (int i = 0; i < num_k; ++i) {
    // 6 unknowns per pose: fewer than 3 observations (6 residuals) cannot fix it.
    if (per_keyframe[static_cast<size_t>(i)] < 3) {
      fail("keyframe " + std::to_string(i) + " has " +
           std::to_string(per_keyframe[static_cast<size_t>(i)]) +
           " observations, expected at least 3 (its pose is not observable)");
    }
  }
  for (int j = 0; j < num_p; ++j) {
    if (per_point[static_cast<size_t>(j)] == 1) {
      fail("point " + std::to_string(j) +
           " is observed by 1 keyframe, expected 0 (unused) or at least 2 (its depth is not "
           "observable)");
    }
  }
}

}  // namespace

Eigen::Matrix3d HessianBaseline::relative_covariance(int k, int l) const {
  const int n = num_keyframes();
  if (k < 0 || k >= n || l < 0 || l >= n) {
    throw std::out_of_range("HessianBaseline::relative_covariance: pair (" + std::to_string(k) +
                            ", " + std::to_string(l) + "), expected indices in [0, " +
                            std::to_string(n) + ")");
  }
  const auto& s = position_covariance_W;
  return s.block<3, 3>(3 * k, 3 * k) + s.block<3, 3>(3 * l, 3 * l) - s.block<3, 3>(3 * k, 3 * l) -
         s.block<3, 3>(3 * l, 3 * k);
}

Eigen::MatrixXd HessianBaseline::sigma() const {
  const int n = num_keyframes();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    for (int l = k + 1; l < n; ++l) {
      // trace(C_kk + C_ll - C_kl - C_lk), clamped at 0 against rounding.
      out(k, l) = out(l, k) = std::sqrt(std::max(relative_covariance(k, l).trace(), 0.0) / 3.0);
    }
  }
  return out;
}

namespace {

// An orthonormal basis (3n x rank, rank 7, or 6 for collinear points) of the span of the
// infinitesimal similarities of the points p.
Eigen::MatrixXd similarity_basis(const std::vector<Eigen::Vector3d>& p) {
  const int n = static_cast<int>(p.size());
  if (n < 3) {
    throw std::invalid_argument("similarity_projector: " + std::to_string(n) +
                                " points, expected at least 3 (a similarity has 7 dof)");
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& q : p) centroid += q;
  centroid /= n;
  double extent = 0.0;
  for (const Eigen::Vector3d& q : p) extent = std::max(extent, (q - centroid).norm());
  if (!(extent > 0.0) || !std::isfinite(extent)) {
    throw std::invalid_argument("similarity_projector: the " + std::to_string(n) +
                                " points are all at one place (or not finite): no rotation or "
                                "scale to project out");
  }
  // G: columns translation x, y, z; rotation about x, y, z (w x q); scale (q), for the
  // points q_k centred and scaled to unit extent (same span, well-conditioned columns).
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(3 * n, 7);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d q = (p[static_cast<size_t>(k)] - centroid) / extent;
    g.block<3, 3>(3 * k, 0).setIdentity();
    for (int a = 0; a < 3; ++a) g.block<3, 1>(3 * k, 3 + a) = Eigen::Vector3d::Unit(a).cross(q);
    g.block<3, 1>(3 * k, 6) = q;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(g);
  qr.setThreshold(1e-9);  // collinear points: the rotation about their line is ~1e-16
  const int rank = static_cast<int>(qr.rank());
  return qr.householderQ() * Eigen::MatrixXd::Identity(3 * n, rank);  // orthonormal columns
}

}  // namespace

Eigen::MatrixXd similarity_projector(const std::vector<Eigen::Vector3d>& p) {
  const Eigen::MatrixXd q = similarity_basis(p);
  return Eigen::MatrixXd::Identity(q.rows(), q.rows()) - q * q.transpose();
}

HessianBaseline compute_hessian_baseline(const BundleAdjustmentDescription& ba,
                                         BaselineGauge gauge) {
  validate(ba);
  const int num_k = static_cast<int>(ba.keyframes.size());
  if (gauge == BaselineGauge::kSimilarityAligned && num_k < 3) {
    fail(std::to_string(num_k) +
         " keyframes, expected at least 3 for the similarity-aligned gauge (7 dof)");
  }
  // Parameters, owned here, stable addresses for Ceres: q_CM (x, y, z, w), p_MK, p_M.
  std::vector<Eigen::Vector4d> q(static_cast<size_t>(num_k));
  std::vector<Eigen::Vector3d> c(static_cast<size_t>(num_k));
  for (int i = 0; i < num_k; ++i) {
    const BaKeyframe& kf = ba.keyframes[static_cast<size_t>(i)];
    q[static_cast<size_t>(i)] = Eigen::Quaterniond(kf.R_CM).normalized().coeffs();
    c[static_cast<size_t>(i)] = -kf.R_CM.transpose() * kf.p_CM;
  }
  std::vector<Eigen::Vector3d> p = ba.p_M_points;

  const Eigen::Vector3d baseline = c[1] - c[0];
  int scale_axis = 0;
  const double baseline_length = baseline.cwiseAbs().maxCoeff(&scale_axis);
  double extent = 0.0;
  for (const Eigen::Vector3d& ci : c) extent = std::max(extent, (ci - c[0]).norm());
  if (!(baseline_length > 1e-9 * std::max(extent, 1.0))) {
    fail("keyframes 0 and 1 at the same position: the scale gauge (their baseline) is undefined");
  }

  // The Gauss-Newton information J^T J, landmarks marginalised by their Schur complement,
  // then inverted densely with Eigen. (Ceres' Covariance with SPARSE_QR gives the same
  // numbers to ~1e-14, but not the same bits twice in one process: SuiteSparseQR's BLAS
  // rounds as its buffers happen to be aligned; this path is deterministic and faster:
  // docs/results/slam_tuning.md.) Pose parameters per keyframe: a rotation increment (Ceres'
  // EigenQuaternionManifold chart: the position covariance does not depend on the chart)
  // and the position p_MK; landmarks 3 each.
  const std::vector<double> inv_sigma = [&ba] {
    std::vector<double> v;
    for (const BaObservation& ob : ba.observations) {
      v.push_back(1.0 / (ob.sigma > 0.0 ? ob.sigma : ba.pixel_sigma));
    }
    return v;
  }();
  const int num_p = static_cast<int>(p.size());
  const int n_pose = 6 * num_k;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n_pose, n_pose);
  // Per observation: J_pose (2 x 6) and J_point (2 x 3), grouped by landmark.
  struct ObservationJacobian {
    int keyframe = 0;
    Eigen::Matrix<double, 2, 6> J_pose;
    Eigen::Matrix<double, 2, 3> J_point;
  };
  std::vector<std::vector<ObservationJacobian>> by_point(static_cast<size_t>(num_p));
  const ceres::EigenQuaternionManifold chart;
  for (size_t o = 0; o < ba.observations.size(); ++o) {
    const BaObservation& ob = ba.observations[o];
    const ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 4, 3, 3> cost(
        new ReprojectionResidual{ba.intrinsics, ob.uv, inv_sigma[o]});
    const size_t k = static_cast<size_t>(ob.keyframe);
    const double* params[3] = {q[k].data(), c[k].data(), p[static_cast<size_t>(ob.point)].data()};
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 4, Eigen::RowMajor> J_q;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J_c, J_p;
    double* jacobians[3] = {J_q.data(), J_c.data(), J_p.data()};
    cost.Evaluate(params, r.data(), jacobians);
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
    chart.PlusJacobian(q[k].data(), plus.data());
    ObservationJacobian j;
    j.keyframe = ob.keyframe;
    j.J_pose << J_q * plus, J_c;
    j.J_point = J_p;
    H.block<6, 6>(6 * ob.keyframe, 6 * ob.keyframe) += j.J_pose.transpose() * j.J_pose;
    by_point[static_cast<size_t>(ob.point)].push_back(j);
  }
  for (int pt = 0; pt < num_p; ++pt) {
    const auto& obs = by_point[static_cast<size_t>(pt)];
    if (obs.empty()) continue;
    Eigen::Matrix3d H_ll = Eigen::Matrix3d::Zero();
    for (const ObservationJacobian& j : obs) H_ll += j.J_point.transpose() * j.J_point;
    const Eigen::LLT<Eigen::Matrix3d> llt(H_ll);
    const Eigen::Vector3d d = H_ll.diagonal();
    if (llt.info() != Eigen::Success || !(llt.matrixL()(2, 2) > 1e-9 * std::sqrt(d.maxCoeff()))) {
      throw std::runtime_error("compute_hessian_baseline: J^T J is rank deficient: landmark " +
                               std::to_string(pt) + " (" + std::to_string(obs.size()) +
                               " observations) has no depth information (no parallax)");
    }
    // H_pp -= H_pl H_ll^-1 H_lp over the keyframes observing the landmark.
    std::vector<Eigen::Matrix<double, 6, 3>> W;  // H_pl per observation
    std::vector<Eigen::Matrix<double, 6, 3>> V;  // H_pl H_ll^-1
    for (const ObservationJacobian& j : obs) {
      W.push_back(j.J_pose.transpose() * j.J_point);
      V.push_back(llt.solve(W.back().transpose()).transpose());
    }
    for (size_t a = 0; a < obs.size(); ++a) {
      for (size_t b = 0; b < obs.size(); ++b) {
        H.block<6, 6>(6 * obs[a].keyframe, 6 * obs[b].keyframe) -= V[a] * W[b].transpose();
      }
    }
  }
  // Gauge (see the header): keyframe 0's pose, and keyframe 1's largest baseline coordinate.
  std::vector<int> free;
  for (int i = 6; i < n_pose; ++i) {
    if (i != 6 + 3 + scale_axis) free.push_back(i);
  }
  const int n_free = static_cast<int>(free.size());
  Eigen::MatrixXd S(n_free, n_free);
  for (int a = 0; a < n_free; ++a) {
    for (int b = 0; b < n_free; ++b)
      S(a, b) = H(free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]);
  }
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  const Eigen::VectorXd l_diag = llt.matrixLLT().diagonal();
  if (llt.info() != Eigen::Success || !(l_diag.minCoeff() > 1e-7 * l_diag.maxCoeff())) {
    throw std::runtime_error(
        "compute_hessian_baseline: J^T J of " + std::to_string(num_k) + " keyframes, " +
        std::to_string(ba.observations.size()) +
        " observations is rank deficient: some pose or landmark is not observable beyond the "
        "fixed gauge");
  }
  // The positions' columns of S^-1 (keyframe 0 and the fixed coordinate stay zero).
  std::vector<int> row_of(static_cast<size_t>(n_pose), -1);
  for (int a = 0; a < n_free; ++a) row_of[static_cast<size_t>(free[static_cast<size_t>(a)])] = a;
  std::vector<int> position_rows;  // index in S of coordinate d of keyframe i, or -1
  for (int i = 0; i < num_k; ++i) {
    for (int d = 0; d < 3; ++d) position_rows.push_back(row_of[static_cast<size_t>(6 * i + 3 + d)]);
  }
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n_free, 3 * num_k);
  for (int m = 0; m < 3 * num_k; ++m) {
    if (position_rows[static_cast<size_t>(m)] >= 0)
      E(position_rows[static_cast<size_t>(m)], m) = 1.0;
  }
  const Eigen::MatrixXd X = llt.solve(E);
  Eigen::MatrixXd cov_M = Eigen::MatrixXd::Zero(3 * num_k, 3 * num_k);
  for (int m = 0; m < 3 * num_k; ++m) {
    const int row = position_rows[static_cast<size_t>(m)];
    if (row >= 0) cov_M.row(m) = X.row(row);
  }

  // Cov_W = s^2 (I_K (x) R_WM) Cov_M (I_K (x) R_WM)^T, block by block.
  const MapToWorld& sim = ba.map_to_world;
  const double s2 = sim.scale * sim.scale;
  HessianBaseline out;
  out.position_covariance_W.resize(3 * num_k, 3 * num_k);
  for (int i = 0; i < num_k; ++i) {
    for (int j = 0; j < num_k; ++j) {
      out.position_covariance_W.block<3, 3>(3 * i, 3 * j) =
          s2 * sim.R_WM * cov_M.block<3, 3>(3 * i, 3 * j) * sim.R_WM.transpose();
    }
  }
  Eigen::MatrixXd& cov = out.position_covariance_W;
  cov = 0.5 * (cov + cov.transpose()).eval();

  const double extent_W = sim.scale * extent;
  const double max_variance = cov.diagonal().maxCoeff();
  if (!cov.allFinite() ||
      !(max_variance <= std::pow(kMaxStdOverMapExtent * std::max(extent_W, 1e-12), 2))) {
    throw std::runtime_error(
        "compute_hessian_baseline: ill-conditioned J^T J: largest position standard deviation " +
        std::to_string(std::sqrt(max_variance)) + " m against a map extent of " +
        std::to_string(extent_W) + " m (expected at most " + std::to_string(kMaxStdOverMapExtent) +
        " times it, finite)");
  }
  if (gauge == BaselineGauge::kSimilarityAligned) {
    // Cov = P C0 P (see the header): the positions' covariance after the least-squares
    // similarity alignment, whatever gauge C0 was computed in.
    std::vector<Eigen::Vector3d> p_WK;
    for (const Eigen::Vector3d& ci : c) p_WK.push_back(sim.scale * sim.R_WM * ci + sim.p_WM);
    // With P = I - Q Q^T: P C P = C - Q (Q^T C) - (C Q) Q^T + Q (Q^T C Q) Q^T, O(K^2) for
    // the 7 columns of Q instead of the O(K^3) products with P.
    const Eigen::MatrixXd q = similarity_basis(p_WK);
    const Eigen::MatrixXd cq = cov * q;
    const Eigen::MatrixXd qcq = q.transpose() * cq;
    const Eigen::MatrixXd cq_minus = cq - 0.5 * q * qcq;  // C Q - Q (Q^T C Q) / 2
    cov -= cq_minus * q.transpose() + q * cq_minus.transpose();
    cov = 0.5 * (cov + cov.transpose()).eval();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff();
  const double hi = eig.eigenvalues().maxCoeff();
  if (!(lo >= -kPsdTolerance * hi)) {
    throw std::runtime_error(
        "compute_hessian_baseline: ill-conditioned J^T J: covariance has "
        "eigenvalue " +
        std::to_string(lo) + " against a largest " + std::to_string(hi) + " (expected PSD)");
  }
  return out;
}

BundleAdjustmentDescription make_synthetic_bundle_adjustment(
    const SyntheticBundleAdjustmentConfig& config, std::uint64_t seed,
    std::vector<Eigen::Vector3d>* p_WK_truth) {
  if (config.num_keyframes < 2 || config.keyframes_per_leg < 1 || config.num_points < 1 ||
      !(config.altitude > 0.0) || !(config.scale > 0.0) || !(config.pixel_sigma > 0.0)) {
    throw std::invalid_argument(
        "make_synthetic_bundle_adjustment: expected >= 2 keyframes, >= 1 per leg, >= 1 point "
        "and positive altitude, scale and pixel_sigma");
  }
  constexpr double kFocal = 500.0;   // [px]
  constexpr double kWidth = 640.0;   // [px]
  constexpr double kHeight = 480.0;  // [px]
  NormalSampler rng(seed);
  BundleAdjustmentDescription ba;
  ba.intrinsics = PinholeIntrinsics{kFocal, kFocal, kWidth / 2, kHeight / 2};
  ba.pixel_sigma = config.pixel_sigma;
  ba.map_to_world.scale = config.scale;
  ba.map_to_world.R_WM = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ba.map_to_world.p_WM = Eigen::Vector3d(5.0, -3.0, 1.0);
  const MapToWorld& sim = ba.map_to_world;
  const auto to_map = [&](const Eigen::Vector3d& p_W) -> Eigen::Vector3d {
    return sim.R_WM.transpose() * (p_W - sim.p_WM) / sim.scale;
  };
  // Camera looking down: x_C along +x_W, y_C along -y_W, z_C along -z_W.
  Eigen::Matrix3d R_WC;
  R_WC << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d R_CM = (sim.R_WM.transpose() * R_WC).transpose();
  std::vector<Eigen::Vector3d> p_WK;
  for (int k = 0; k < config.num_keyframes; ++k) {
    const int leg = k / config.keyframes_per_leg;
    const int along = k % config.keyframes_per_leg;
    const int x_index = leg % 2 == 0 ? along : config.keyframes_per_leg - 1 - along;
    p_WK.emplace_back(x_index * config.keyframe_spacing, leg * config.leg_spacing,
                      config.altitude + 0.5 * (rng.uniform() - 0.5));
    ba.keyframes.push_back(BaKeyframe{R_CM, -R_CM * to_map(p_WK.back())});
  }
  const int num_legs = (config.num_keyframes - 1) / config.keyframes_per_leg + 1;
  const double margin = 0.5 * config.altitude * kWidth / kFocal;
  const double x_max = (config.keyframes_per_leg - 1) * config.keyframe_spacing;
  const double y_max = (num_legs - 1) * config.leg_spacing;
  for (int j = 0; j < config.num_points; ++j) {
    const Eigen::Vector3d p_W(-margin + (x_max + 2 * margin) * rng.uniform(),
                              -margin + (y_max + 2 * margin) * rng.uniform(),
                              4.0 * (rng.uniform() - 0.5));
    const Eigen::Vector3d p_M = to_map(p_W);
    std::vector<BaObservation> seen;
    for (int k = 0; k < config.num_keyframes; ++k) {
      const BaKeyframe& kf = ba.keyframes[static_cast<size_t>(k)];
      const Eigen::Vector3d x_C = kf.R_CM * p_M + kf.p_CM;
      const Eigen::Vector2d uv(kFocal * x_C.x() / x_C.z() + kWidth / 2,
                               kFocal * x_C.y() / x_C.z() + kHeight / 2);
      if (x_C.z() > 0.0 && uv.x() >= 0.0 && uv.x() < kWidth && uv.y() >= 0.0 && uv.y() < kHeight) {
        seen.push_back(BaObservation{k, 0, uv});
      }
    }
    if (seen.size() < 2) continue;
    const int index = static_cast<int>(ba.p_M_points.size());
    ba.p_M_points.push_back(p_M);
    for (BaObservation& ob : seen) {
      ob.point = index;
      ob.uv += config.pixel_sigma * Eigen::Vector2d(rng(), rng());
      ba.observations.push_back(ob);
    }
  }
  if (p_WK_truth) *p_WK_truth = p_WK;
  return ba;
}

}  // namespace skyobs::error_model
