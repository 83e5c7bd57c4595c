// SPDX-License-Identifier: MIT
#include "skyobs/slam/sim3.hpp"

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "skyobs/slam/optimizer.hpp"

namespace skyobs::slam {

Eigen::Isometry3d Sim3::to_isometry() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = t / s;
  return X;
}

Sim3 align_sim3(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q) {
  if (p.size() != q.size() || p.size() < 3) {
    throw std::invalid_argument("align_sim3: " + std::to_string(p.size()) + " and " +
                                std::to_string(q.size()) +
                                " points, expected equal numbers, at least 3");
  }
  const long n = static_cast<long>(p.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (long i = 0; i < n; ++i) {
    src.col(i) = p[static_cast<std::size_t>(i)];
    dst.col(i) = q[static_cast<std::size_t>(i)];
  }
  // Umeyama 1991, eqs. 38-42, written out (Eigen::umeyama's assembly of its 4x4 result
  // trips GCC 12's -Warray-bounds at -march=x86-64-v3, a false positive no pragma silences):
  // with the means mu, the centred sets and the cross-covariance
  // Sigma = (1/n) sum (q_i - mu_q)(p_i - mu_p)^T = U D V^T, S = diag(1, 1, det(U) det(V)),
  // R = U S V^T, s = tr(D S) / sigma_p^2, t = mu_q - s R mu_p.
  const Eigen::Vector3d mu_p = src.rowwise().mean();
  const Eigen::Vector3d mu_q = dst.rowwise().mean();
  const Eigen::Matrix3Xd a = src.colwise() - mu_p;
  const Eigen::Matrix3Xd b = dst.colwise() - mu_q;
  const double inv_n = 1.0 / static_cast<double>(n);
  const Eigen::Matrix3d sigma = inv_n * b * a.transpose();
  const double var_p = inv_n * a.squaredNorm();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d S = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S(2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixU() * S.asDiagonal() * svd.matrixV().transpose();
  const double s = var_p > 0.0 ? svd.singularValues().dot(S) / var_p : 1.0;
  return Sim3(s, R, mu_q - s * R * mu_p);
}

namespace {

// Marks in *in the correspondences (p1[i] in camera 1, p2[i] in camera 2) that S12 maps in
// front of the other camera within chi2 sigma^2 of the keypoint, both ways; returns how
// many. The inlier test of ransac_sim3 and refine_sim3.
int classify_sim3_inliers(const Sim3& S12, const std::vector<Eigen::Vector3d>& p1,
                          const std::vector<Eigen::Vector3d>& p2,
                          const std::vector<Eigen::Vector2d>& z1,
                          const std::vector<Eigen::Vector2d>& z2,
                          const std::vector<double>& sigma2_1, const std::vector<double>& sigma2_2,
                          const PinholeCamera& cam, double chi2, std::vector<bool>* in) {
  const Sim3 S21 = S12.inverse();
  int count = 0;
  for (std::size_t i = 0; i < p1.size(); ++i) {
    const Eigen::Vector3d a = S12 * p2[i];
    const Eigen::Vector3d b = S21 * p1[i];
    bool ok = a.z() > 0.0 && b.z() > 0.0;
    ok = ok && (cam.project(a) - z1[i]).squaredNorm() < chi2 * sigma2_1[i];
    ok = ok && (cam.project(b) - z2[i]).squaredNorm() < chi2 * sigma2_2[i];
    (*in)[i] = ok;
    count += ok ? 1 : 0;
  }
  return count;
}

}  // namespace

Sim3Result ransac_sim3(const std::vector<Eigen::Vector3d>& p1,
                       const std::vector<Eigen::Vector3d>& p2,
                       const std::vector<Eigen::Vector2d>& z1,
                       const std::vector<Eigen::Vector2d>& z2, const std::vector<double>& sigma2_1,
                       const std::vector<double>& sigma2_2, const PinholeCamera& cam,
                       const Sim3RansacConfig& config) {
  const std::size_t n = p1.size();
  if (p2.size() != n || z1.size() != n || z2.size() != n || sigma2_1.size() != n ||
      sigma2_2.size() != n) {
    throw std::invalid_argument("ransac_sim3: " + std::to_string(n) + " points in camera 1 but " +
                                std::to_string(p2.size()) + " in camera 2, " +
                                std::to_string(z1.size()) + "/" + std::to_string(z2.size()) +
                                " keypoints, expected equal numbers");
  }
  Sim3Result best;
  best.inliers.assign(n, false);
  if (static_cast<int>(n) < std::max(3, config.min_inliers)) return best;
  auto classify = [&](const Sim3& S, std::vector<bool>* in) {
    return classify_sim3_inliers(S, p1, p2, z1, z2, sigma2_1, sigma2_2, cam, config.chi2, in);
  };
  std::mt19937_64 rng(config.seed);
  std::vector<bool> in(n);
  for (int it = 0; it < config.iterations; ++it) {
    std::size_t idx[3];
    idx[0] = rng() % n;
    do idx[1] = rng() % n;
    while (idx[1] == idx[0]);
    do idx[2] = rng() % n;
    while (idx[2] == idx[0] || idx[2] == idx[1]);
    const std::vector<Eigen::Vector3d> a{p2[idx[0]], p2[idx[1]], p2[idx[2]]};
    const std::vector<Eigen::Vector3d> b{p1[idx[0]], p1[idx[1]], p1[idx[2]]};
    const Sim3 S12 = align_sim3(a, b);
    if (!(S12.s > 0.0) || !std::isfinite(S12.s)) continue;
    const int count = classify(S12, &in);
    if (count > best.num_inliers) {
      best.num_inliers = count;
      best.S12 = S12;
      best.inliers = in;
    }
  }
  if (best.num_inliers < std::max(3, config.min_inliers)) return best;
  // Refit on the inliers, keep the refit if it does not lose any.
  std::vector<Eigen::Vector3d> a, b;
  for (std::size_t i = 0; i < n; ++i) {
    if (best.inliers[i]) {
      a.push_back(p2[i]);
      b.push_back(p1[i]);
    }
  }
  const Sim3 refit = align_sim3(a, b);
  const int count = classify(refit, &in);
  if (count >= best.num_inliers) {
    best.S12 = refit;
    best.num_inliers = count;
    best.inliers = in;
  }
  best.success = true;
  return best;
}

namespace {

// Parameters (w, t, ln s) of a similarity and back.
std::array<double, 7> to_params(const Sim3& S) {
  std::array<double, 7> p{};
  const Eigen::Matrix3d R = S.R;  // column-major, as ceres' rotation functions read it
  ceres::RotationMatrixToAngleAxis(R.data(), p.data());
  p[3] = S.t.x();
  p[4] = S.t.y();
  p[5] = S.t.z();
  p[6] = std::log(S.s);
  return p;
}

Sim3 from_params(const std::array<double, 7>& p) {
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(p.data(), R.data());
  return Sim3(std::exp(p[6]), R, Eigen::Vector3d(p[3], p[4], p[5]));
}

// r = (log R_E, t_E, ln s_E), E = S_ij S_jW S_iW^-1.
struct Sim3EdgeError {
  Sim3EdgeError(const Sim3& S_ij, double weight) : S_ij_(S_ij), sqrt_w_(std::sqrt(weight)) {}

  template <typename T>
  bool operator()(const T* pi, const T* pj, T* r) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    using V3 = Eigen::Matrix<T, 3, 1>;
    M3 Ri, Rj;
    ceres::AngleAxisToRotationMatrix(pi, Ri.data());
    ceres::AngleAxisToRotationMatrix(pj, Rj.data());
    const V3 ti(pi[3], pi[4], pi[5]);
    const V3 tj(pj[3], pj[4], pj[5]);
    const T si = ceres::exp(pi[6]);
    const T sj = ceres::exp(pj[6]);
    // S_jW S_iW^-1 = (sj / si, Rj Ri^T, tj - (sj / si) Rj Ri^T ti)
    const T s_ji = sj / si;
    const M3 R_ji = Rj * Ri.transpose();
    const V3 t_ji = tj - s_ji * (R_ji * ti);
    // E = S_ij (S_jW S_iW^-1)
    const M3 Rm = S_ij_.R.cast<T>();
    const V3 tm = S_ij_.t.cast<T>();
    const T sm = T(S_ij_.s);
    const M3 RE = Rm * R_ji;
    const V3 tE = sm * (Rm * t_ji) + tm;
    const T sE = sm * s_ji;
    T w[3];
    ceres::RotationMatrixToAngleAxis(RE.data(), w);
    for (int k = 0; k < 3; ++k) {
      r[k] = T(sqrt_w_) * w[k];
      r[3 + k] = T(sqrt_w_) * tE[k];
    }
    r[6] = T(sqrt_w_) * ceres::log(sE);
    return true;
  }

  Sim3 S_ij_;
  double sqrt_w_;
};

// Reprojection of a correspondence through S12 (params (w, t, ln s)): of p2 into image 1
// (side 1), or of p1 through S12^-1 into image 2 (side 2), in units of sigma.
struct Sim3ReprojectionError {
  Sim3ReprojectionError(const Eigen::Vector3d& p, const Eigen::Vector2d& z, double sigma,
                        bool into_1, const PinholeCamera& cam)
      : p_(p), z_(z), inv_sigma_(1.0 / sigma), into_1_(into_1), cam_(cam) {}

  template <typename T>
  bool operator()(const T* x, T* r) const {
    const T s = ceres::exp(x[6]);
    T a[3];
    if (into_1_) {
      const T p[3] = {T(p_.x()), T(p_.y()), T(p_.z())};
      ceres::AngleAxisRotatePoint(x, p, a);
      for (int k = 0; k < 3; ++k) a[k] = s * a[k] + x[3 + k];
    } else {
      // S12^-1 p1 = R^T (p1 - t) / s: the inverse rotation is the angle-axis negated.
      const T minus_w[3] = {-x[0], -x[1], -x[2]};
      const T d[3] = {T(p_.x()) - x[3], T(p_.y()) - x[4], T(p_.z()) - x[5]};
      ceres::AngleAxisRotatePoint(minus_w, d, a);
      for (int k = 0; k < 3; ++k) a[k] = a[k] / s;
    }
    r[0] = (T(cam_.fx) * a[0] / a[2] + T(cam_.cx) - T(z_.x())) * T(inv_sigma_);
    r[1] = (T(cam_.fy) * a[1] / a[2] + T(cam_.cy) - T(z_.y())) * T(inv_sigma_);
    return true;
  }

  Eigen::Vector3d p_;
  Eigen::Vector2d z_;
  double inv_sigma_;
  bool into_1_;
  PinholeCamera cam_;
};

}  // namespace

Sim3Result refine_sim3(const Sim3& S12, const std::vector<Eigen::Vector3d>& p1,
                       const std::vector<Eigen::Vector3d>& p2,
                       const std::vector<Eigen::Vector2d>& z1,
                       const std::vector<Eigen::Vector2d>& z2, const std::vector<double>& sigma2_1,
                       const std::vector<double>& sigma2_2, const std::vector<bool>& use,
                       const PinholeCamera& cam, const Sim3RansacConfig& config, int iterations) {
  const std::size_t n = p1.size();
  if (p2.size() != n || z1.size() != n || z2.size() != n || sigma2_1.size() != n ||
      sigma2_2.size() != n || use.size() != n) {
    throw std::invalid_argument("refine_sim3: " + std::to_string(n) + " points in camera 1 but " +
                                std::to_string(p2.size()) + " in camera 2, " +
                                std::to_string(z1.size()) + "/" + std::to_string(z2.size()) +
                                " keypoints, " + std::to_string(use.size()) +
                                " flags, expected equal numbers");
  }
  std::array<double, 7> x = to_params(S12);
  auto classify = [&](const Sim3& S, std::vector<bool>* in) {
    return classify_sim3_inliers(S, p1, p2, z1, z2, sigma2_1, sigma2_2, cam, config.chi2, in);
  };
  auto solve = [&](const std::vector<bool>& which) {
    ceres::Problem problem;
    int used = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!which[i]) continue;
      ++used;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Sim3ReprojectionError, 2, 7>(
              new Sim3ReprojectionError(p2[i], z1[i], std::sqrt(sigma2_1[i]), true, cam)),
          new ceres::HuberLoss(std::sqrt(config.chi2)), x.data());
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Sim3ReprojectionError, 2, 7>(
              new Sim3ReprojectionError(p1[i], z2[i], std::sqrt(sigma2_2[i]), false, cam)),
          new ceres::HuberLoss(std::sqrt(config.chi2)), x.data());
    }
    if (used < 3) return false;
    ceres::Solver::Options options;
    options.max_num_iterations = iterations;
    options.linear_solver_type = ceres::DENSE_QR;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return summary.IsSolutionUsable();
  };
  Sim3Result out;
  out.S12 = S12;
  out.inliers.assign(n, false);
  if (!solve(use)) return out;
  std::vector<bool> in(n, false);
  classify(from_params(x), &in);
  if (!solve(in)) return out;
  out.S12 = from_params(x);
  out.num_inliers = classify(out.S12, &out.inliers);
  out.success = out.num_inliers >= std::max(3, config.min_inliers) && std::isfinite(out.S12.s) &&
                out.S12.s > 0.0;
  return out;
}

Sim3GraphSummary optimize_sim3_graph(std::map<long, Sim3>* S_iW, const std::vector<Sim3Edge>& edges,
                                     const std::set<long>& fixed, int iterations) {
  std::map<long, std::array<double, 7>> params;
  for (const auto& [id, S] : *S_iW) params[id] = to_params(S);
  ceres::Problem problem;
  for (const Sim3Edge& e : edges) {
    const auto a = params.find(e.i);
    const auto b = params.find(e.j);
    if (a == params.end() || b == params.end()) {
      throw std::invalid_argument("optimize_sim3_graph: edge " + std::to_string(e.i) + "-" +
                                  std::to_string(e.j) +
                                  " names a keyframe without a pose, expected both in S_iW");
    }
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Sim3EdgeError, 7, 7, 7>(
                                 new Sim3EdgeError(e.S_ij, e.weight)),
                             nullptr, a->second.data(), b->second.data());
  }
  for (const long id : fixed) {
    const auto it = params.find(id);
    if (it != params.end() && problem.HasParameterBlock(it->second.data()))
      problem.SetParameterBlockConstant(it->second.data());
  }
  Sim3GraphSummary out;
  if (edges.empty()) return out;
  ceres::Solver::Options options;
  options.max_num_iterations = iterations;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;  // CHOLMOD
  options.num_threads = 1;
  limit_blas_to_one_thread();
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size());
  for (auto& [id, S] : *S_iW) S = from_params(params.at(id));
  return out;
}

}  // namespace skyobs::slam
