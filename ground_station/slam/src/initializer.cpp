// SPDX-License-Identifier: MIT
#include "skyobs/slam/initializer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "skyobs/math/constants.hpp"
#include "skyobs/slam/geometry.hpp"

namespace skyobs::slam {
namespace {
using skyobs::math::kPi;
constexpr double kChi2Dof1 = 3.841;          // [-] chi2 95 %, 1 dof (point to epipolar line)
constexpr double kChi2Dof2 = 5.991;          // [-] chi2 95 %, 2 dof (point to point)
constexpr double kMinCosParallax = 0.99998;  // [-] points of less parallax are not counted

struct Candidate {
  Eigen::Isometry3d X_C2C1 = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> p_C1;
  std::vector<bool> good;
  int num_good = 0;
  double parallax_deg = 0.0;
};

// ORB-SLAM's CheckRT: triangulates the inliers and counts those in front of both cameras
// whose reprojection error is below 2 sigma in both views.
void check_solution(Candidate* c, const std::vector<Eigen::Vector2d>& x1,
                    const std::vector<Eigen::Vector2d>& x2, const std::vector<double>& sigma2,
                    const std::vector<bool>& inliers, const PinholeCamera& cam) {
  const std::size_t n = x1.size();
  c->p_C1.assign(n, Eigen::Vector3d::Zero());
  c->good.assign(n, false);
  c->num_good = 0;
  const Eigen::Vector3d c1 = Eigen::Vector3d::Zero();
  const Eigen::Vector3d c2 = c->X_C2C1.inverse().translation();
  std::vector<double> parallaxes;
  for (std::size_t i = 0; i < n; ++i) {
    if (!inliers[i]) continue;
    const auto p = triangulate(cam.unproject(x1[i]), cam.unproject(x2[i]), c->X_C2C1);
    if (!p) continue;
    const Eigen::Vector3d p2 = c->X_C2C1 * *p;
    if (p->z() <= 0.0 || p2.z() <= 0.0) continue;
    const double th2 = 4.0 * sigma2[i];
    if ((cam.project(*p) - x1[i]).squaredNorm() > th2) continue;
    if ((cam.project(p2) - x2[i]).squaredNorm() > th2) continue;
    const double a = parallax(*p, c1, c2);
    ++c->num_good;
    c->p_C1[i] = *p;
    if (std::cos(a) < kMinCosParallax) {
      c->good[i] = true;
      parallaxes.push_back(a);
    }
  }
  if (!parallaxes.empty()) {
    std::nth_element(parallaxes.begin(),
                     parallaxes.begin() + static_cast<long>(parallaxes.size() / 2),
                     parallaxes.end());
    c->parallax_deg = parallaxes[parallaxes.size() / 2] * 180.0 / kPi;
  }
}

std::vector<cv::Point2f> to_cv(const std::vector<Eigen::Vector2d>& x) {
  std::vector<cv::Point2f> out;
  out.reserve(x.size());
  for (const auto& p : x) out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return out;
}

double homography_error(const Eigen::Matrix3d& H, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector3d h = H * a.homogeneous();
  return (h.hnormalized() - b).squaredNorm();
}

// Squared distance of b to the epipolar line F a.
double epipolar_error(const Eigen::Matrix3d& F, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b) {
  const Eigen::Vector3d l = F * a.homogeneous();
  const double num = l.dot(b.homogeneous());
  return num * num / (l.x() * l.x() + l.y() * l.y());
}
}  // namespace

void InitializerConfig::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("InitializerConfig: " + what);
  };
  if (!(sigma > 0.0)) fail("sigma " + std::to_string(sigma) + " px, expected > 0");
  if (!(min_parallax_deg >= 0.0 && min_parallax_deg < 90.0))
    fail("min_parallax_deg " + std::to_string(min_parallax_deg) + ", expected in [0, 90)");
  if (min_triangulated < 8)
    fail("min_triangulated " + std::to_string(min_triangulated) + ", expected >= 8");
  if (!(homography_ratio > 0.0 && homography_ratio < 1.0))
    fail("homography_ratio " + std::to_string(homography_ratio) + ", expected in (0, 1)");
  if (!(ambiguity_ratio > 0.0 && ambiguity_ratio <= 1.0))
    fail("ambiguity_ratio " + std::to_string(ambiguity_ratio) + ", expected in (0, 1]");
}

double homography_score(const Eigen::Matrix3d& H21, const std::vector<Eigen::Vector2d>& x1,
                        const std::vector<Eigen::Vector2d>& x2, const std::vector<double>& sigma2) {
  const Eigen::Matrix3d H12 = H21.inverse();
  double score = 0.0;
  for (std::size_t i = 0; i < x1.size(); ++i) {
    const double e2 = homography_error(H21, x1[i], x2[i]) / sigma2[i];
    const double e1 = homography_error(H12, x2[i], x1[i]) / sigma2[i];
    if (e2 < kChi2Dof2) score += kChi2Dof2 - e2;
    if (e1 < kChi2Dof2) score += kChi2Dof2 - e1;
  }
  return score;
}

double fundamental_score(const Eigen::Matrix3d& F21, const std::vector<Eigen::Vector2d>& x1,
                         const std::vector<Eigen::Vector2d>& x2,
                         const std::vector<double>& sigma2) {
  double score = 0.0;
  for (std::size_t i = 0; i < x1.size(); ++i) {
    const double e2 = epipolar_error(F21, x1[i], x2[i]) / sigma2[i];
    const double e1 = epipolar_error(F21.transpose(), x2[i], x1[i]) / sigma2[i];
    // ORB-SLAM scores F with the 2-dof constant so that S_F and S_H compare.
    if (e2 < kChi2Dof1) score += kChi2Dof2 - e2;
    if (e1 < kChi2Dof1) score += kChi2Dof2 - e1;
  }
  return score;
}

TwoViewResult reconstruct_two_views(const std::vector<Eigen::Vector2d>& x1,
                                    const std::vector<Eigen::Vector2d>& x2,
                                    const std::vector<double>& sigma2, const PinholeCamera& cam,
                                    const InitializerConfig& config) {
  config.validate();
  if (x1.size() != x2.size() || x1.size() != sigma2.size()) {
    throw std::invalid_argument("reconstruct_two_views: " + std::to_string(x1.size()) + " x1, " +
                                std::to_string(x2.size()) + " x2, " +
                                std::to_string(sigma2.size()) + " sigma2, expected equal lengths");
  }
  TwoViewResult out;
  const std::size_t n = x1.size();
  if (static_cast<int>(n) < config.min_triangulated) {
    out.message = "only " + std::to_string(n) + " matches";
    return out;
  }
  std::vector<double> s2(n);
  for (std::size_t i = 0; i < n; ++i) s2[i] = sigma2[i] * config.sigma * config.sigma;
  const std::vector<cv::Point2f> p1 = to_cv(x1), p2 = to_cv(x2);
  cv::Mat h_mask, f_mask;
  const cv::Mat Hcv = cv::findHomography(p1, p2, cv::RANSAC, std::sqrt(kChi2Dof2) * config.sigma,
                                         h_mask, 2000, 0.999);
  const cv::Mat Fcv = cv::findFundamentalMat(p1, p2, cv::FM_RANSAC,
                                             std::sqrt(kChi2Dof1) * config.sigma, 0.999, f_mask);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero(), F = Eigen::Matrix3d::Zero();
  if (Hcv.rows == 3 && Hcv.cols == 3) cv::cv2eigen(Hcv, H);
  if (Fcv.rows == 3 && Fcv.cols == 3) cv::cv2eigen(Fcv, F);
  const double sh = H.isZero() ? 0.0 : homography_score(H, x1, x2, s2);
  const double sf = F.isZero() ? 0.0 : fundamental_score(F, x1, x2, s2);
  if (sh + sf <= 0.0) {
    out.message = "neither a homography nor a fundamental matrix fits";
    return out;
  }
  out.score_ratio = sh / (sh + sf);

  std::vector<Candidate> candidates;
  std::vector<bool> inliers(n, false);
  const Eigen::Matrix3d K = cam.K();
  if (out.score_ratio > config.homography_ratio) {
    out.model = TwoViewResult::Model::kHomography;
    for (std::size_t i = 0; i < n; ++i)
      inliers[i] = homography_error(H, x1[i], x2[i]) < kChi2Dof2 * s2[i];
    cv::Mat Kcv;
    cv::eigen2cv(K, Kcv);
    std::vector<cv::Mat> Rs, ts, ns;
    cv::decomposeHomographyMat(Hcv, Kcv, Rs, ts, ns);
    for (std::size_t k = 0; k < Rs.size(); ++k) {
      Eigen::Matrix3d R;
      Eigen::Vector3d t;
      cv::cv2eigen(Rs[k], R);
      cv::cv2eigen(ts[k], t);
      if (!(t.norm() > 0.0)) continue;
      Candidate c;
      c.X_C2C1 = make_isometry(R, t.normalized());
      candidates.push_back(std::move(c));
    }
  } else {
    out.model = TwoViewResult::Model::kFundamental;
    for (std::size_t i = 0; i < n; ++i)
      inliers[i] = epipolar_error(F, x1[i], x2[i]) < kChi2Dof1 * s2[i];
    const Eigen::Matrix3d E = K.transpose() * F * K;
    cv::Mat Ecv, R1, R2, t;
    cv::eigen2cv(E, Ecv);
    cv::decomposeEssentialMat(Ecv, R1, R2, t);
    for (const cv::Mat& Rc : {R1, R2}) {
      for (const double sign : {1.0, -1.0}) {
        Eigen::Matrix3d R;
        Eigen::Vector3d tt;
        cv::cv2eigen(Rc, R);
        cv::cv2eigen(t, tt);
        Candidate c;
        c.X_C2C1 = make_isometry(R, sign * tt.normalized());
        candidates.push_back(std::move(c));
      }
    }
  }
  if (candidates.empty()) {
    out.message = "no decomposition of the chosen model";
    return out;
  }
  for (Candidate& c : candidates) check_solution(&c, x1, x2, s2, inliers, cam);
  std::size_t best = 0;
  for (std::size_t k = 1; k < candidates.size(); ++k) {
    if (candidates[k].num_good > candidates[best].num_good) best = k;
  }
  const int best_good = candidates[best].num_good;
  std::vector<std::size_t> rivals;  // solutions as good as the best, up to the ratio
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (k != best && candidates[k].num_good > config.ambiguity_ratio * best_good)
      rivals.push_back(k);
  }
  if (!rivals.empty()) {
    out.message = "ambiguous: " + std::to_string(rivals.size() + 1) +
                  " solutions explain the matches (best " + std::to_string(best_good) + " points)";
    return out;
  }
  Candidate& c = candidates[best];
  out.parallax_deg = c.parallax_deg;
  if (c.num_good < config.min_triangulated) {
    out.message = "only " + std::to_string(c.num_good) + " points triangulated, expected " +
                  std::to_string(config.min_triangulated);
    return out;
  }
  if (c.parallax_deg < config.min_parallax_deg) {
    out.message = "median parallax " + std::to_string(c.parallax_deg) + " deg, expected " +
                  std::to_string(config.min_parallax_deg);
    return out;
  }
  out.success = true;
  out.X_C2C1 = c.X_C2C1;
  out.p_C1 = std::move(c.p_C1);
  out.triangulated = std::move(c.good);
  out.num_triangulated = 0;
  for (const bool g : out.triangulated) out.num_triangulated += g ? 1 : 0;
  out.message =
      std::string(out.model == TwoViewResult::Model::kHomography ? "homography" : "fundamental") +
      ", R_H = " + std::to_string(out.score_ratio) + ", " + std::to_string(out.num_triangulated) +
      " points";
  return out;
}

}  // namespace skyobs::slam
