// SPDX-License-Identifier: MIT
#include "skyobs/error_model/hessian_baseline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace skyobs::error_model {
namespace {

constexpr double kRoundoff = 1e-9;   // relative: same arithmetic up to summation order
constexpr double kNumerical = 1e-5;  // relative: against a finite-difference Jacobian

SyntheticBundleAdjustmentConfig small_scene() {
  SyntheticBundleAdjustmentConfig c;
  c.num_keyframes = 8;
  c.keyframes_per_leg = 4;
  c.altitude = 80.0;
  c.num_points = 150;
  return c;
}

// The error message of f(), or "" when it does not throw E.
template <typename E, typename F>
std::string message_of(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

TEST(HessianBaselineTest, CovarianceIsSymmetricPsdWithTheGaugeAtKeyframeZero) {
  const BundleAdjustmentDescription ba = make_synthetic_bundle_adjustment(small_scene(), 1);
  const HessianBaseline b = compute_hessian_baseline(ba, BaselineGauge::kFirstKeyframe);
  const Eigen::MatrixXd& s = b.position_covariance_W;
  ASSERT_EQ(b.num_keyframes(), 8);
  ASSERT_TRUE(s.allFinite());
  EXPECT_EQ((s - s.transpose()).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s).eigenvalues();
  EXPECT_GE(ev.minCoeff(), -kRoundoff * ev.maxCoeff());
  EXPECT_GT(ev.maxCoeff(), 0.0);
  // Keyframe 0 defines the map: no uncertainty of its own.
  EXPECT_EQ(s.topLeftCorner(3, 3).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::MatrixXd sigma = b.sigma();
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(sigma(k, k), 0.0);
    for (int l = 0; l < 8; ++l) {
      if (k == l) continue;
      EXPECT_EQ(sigma(k, l), sigma(l, k));
      EXPECT_GT(sigma(k, l), 0.0);
      const Eigen::Matrix3d c = b.relative_covariance(k, l);
      EXPECT_NEAR(sigma(k, l), std::sqrt(c.trace() / 3.0), 1e-15);
      EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvalues().minCoeff(),
                -kRoundoff * c.trace());
    }
  }
  // Uncertainty grows away from the gauge: the far end of the second leg is worse off than
  // keyframe 2 of the first.
  EXPECT_GT(sigma(0, 7), sigma(0, 2));
  EXPECT_THROW(b.relative_covariance(0, 8), std::out_of_range);
}

TEST(HessianBaselineTest, ScalesAsPixelSigmaSquaredAndMapScaleSquared) {
  const BundleAdjustmentDescription ba = make_synthetic_bundle_adjustment(small_scene(), 2);
  const Eigen::MatrixXd s1 = compute_hessian_baseline(ba).position_covariance_W;
  BundleAdjustmentDescription noisier = ba;
  noisier.pixel_sigma = 3.0 * ba.pixel_sigma;
  const Eigen::MatrixXd s3 = compute_hessian_baseline(noisier).position_covariance_W;
  EXPECT_LE((s3 - 9.0 * s1).cwiseAbs().maxCoeff(), kRoundoff * s1.cwiseAbs().maxCoeff());
  // The similarity onto W: s^2 for the scale, traces unchanged by the rotation.
  BundleAdjustmentDescription bigger = ba;
  bigger.map_to_world.scale = 2.0 * ba.map_to_world.scale;
  bigger.map_to_world.R_WM = Eigen::Matrix3d::Identity();
  const HessianBaseline b1 = compute_hessian_baseline(ba);
  const HessianBaseline b2 = compute_hessian_baseline(bigger);
  EXPECT_LE((b2.sigma() - 2.0 * b1.sigma()).cwiseAbs().maxCoeff(),
            kRoundoff * b1.sigma().maxCoeff());
}

// The keyframe positions p_WK = s R_WM p_MK + p_WM.
std::vector<Eigen::Vector3d> positions_W(const BundleAdjustmentDescription& ba) {
  std::vector<Eigen::Vector3d> out;
  for (const BaKeyframe& kf : ba.keyframes) {
    out.push_back(ba.map_to_world.scale * ba.map_to_world.R_WM * (-kf.R_CM.transpose() * kf.p_CM) +
                  ba.map_to_world.p_WM);
  }
  return out;
}

// The 7 infinitesimal similarities of the points, as columns (3K x 7): translation x, y, z;
// rotation w x p about x, y, z; scale p.
Eigen::MatrixXd similarity_columns(const std::vector<Eigen::Vector3d>& p) {
  const int n = static_cast<int>(p.size());
  Eigen::MatrixXd g(3 * n, 7);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& q = p[static_cast<size_t>(k)];
    g.block<3, 3>(3 * k, 0).setIdentity();
    g.block<3, 1>(3 * k, 3) = Eigen::Vector3d::UnitX().cross(q);
    g.block<3, 1>(3 * k, 4) = Eigen::Vector3d::UnitY().cross(q);
    g.block<3, 1>(3 * k, 5) = Eigen::Vector3d::UnitZ().cross(q);
    g.block<3, 1>(3 * k, 6) = q;
  }
  return g;
}

// The scene with its keyframes in the reverse order (observations renumbered).
BundleAdjustmentDescription reversed(const BundleAdjustmentDescription& ba) {
  BundleAdjustmentDescription out = ba;
  const int n = static_cast<int>(ba.keyframes.size());
  for (int k = 0; k < n; ++k)
    out.keyframes[static_cast<size_t>(k)] = ba.keyframes[static_cast<size_t>(n - 1 - k)];
  for (BaObservation& ob : out.observations) ob.keyframe = n - 1 - ob.keyframe;
  return out;
}

// e_kl is measured after the similarity alignment of the estimate on the truth, so the
// default baseline must not depend on which keyframe happened to define the map.
TEST(HessianBaselineTest, SimilarityAlignedCovarianceDoesNotDependOnTheGauge) {
  const BundleAdjustmentDescription ba = make_synthetic_bundle_adjustment(small_scene(), 5);
  const BundleAdjustmentDescription rev = reversed(ba);
  const int n = static_cast<int>(ba.keyframes.size());
  const HessianBaseline a = compute_hessian_baseline(ba);
  const HessianBaseline b = compute_hessian_baseline(rev);
  const HessianBaseline a0 = compute_hessian_baseline(ba, BaselineGauge::kFirstKeyframe);
  const HessianBaseline b0 = compute_hessian_baseline(rev, BaselineGauge::kFirstKeyframe);
  double worst = 0.0, worst_fixed = 0.0;
  for (int k = 0; k < n; ++k) {
    for (int l = 0; l < n; ++l) {
      const Eigen::Matrix3d x = a.position_covariance_W.block<3, 3>(3 * k, 3 * l);
      const Eigen::Matrix3d y =
          b.position_covariance_W.block<3, 3>(3 * (n - 1 - k), 3 * (n - 1 - l));
      worst = std::max(worst, (x - y).cwiseAbs().maxCoeff());
      const Eigen::Matrix3d x0 = a0.position_covariance_W.block<3, 3>(3 * k, 3 * l);
      const Eigen::Matrix3d y0 =
          b0.position_covariance_W.block<3, 3>(3 * (n - 1 - k), 3 * (n - 1 - l));
      worst_fixed = std::max(worst_fixed, (x0 - y0).cwiseAbs().maxCoeff());
    }
  }
  const double scale = a.position_covariance_W.cwiseAbs().maxCoeff();
  EXPECT_LE(worst, 1e-6 * scale);
  // The first-keyframe gauge does depend on it (else the test above would prove nothing).
  EXPECT_GT(worst_fixed, 0.1 * a0.position_covariance_W.cwiseAbs().maxCoeff());
  // Both gauges describe one fit: the aligned covariance is the projection of the fixed one.
  const Eigen::MatrixXd p = similarity_projector(positions_W(ba));
  EXPECT_LE((p * a0.position_covariance_W * p - a.position_covariance_W).cwiseAbs().maxCoeff(),
            1e-9 * scale);
}

TEST(HessianBaselineTest, SimilarityAlignedCovarianceHasTheSimilaritiesInItsNullSpace) {
  const BundleAdjustmentDescription ba = make_synthetic_bundle_adjustment(small_scene(), 6);
  const HessianBaseline b = compute_hessian_baseline(ba);
  const HessianBaseline b0 = compute_hessian_baseline(ba, BaselineGauge::kFirstKeyframe);
  const Eigen::MatrixXd& c = b.position_covariance_W;
  const Eigen::MatrixXd g = similarity_columns(positions_W(ba));
  const Eigen::MatrixXd cg = c * g;
  for (int j = 0; j < 7; ++j) {
    EXPECT_LE(cg.col(j).norm(), 1e-9 * c.norm() * g.col(j).norm()) << "similarity " << j;
  }
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c).eigenvalues();
  EXPECT_GE(ev.minCoeff(), -kRoundoff * ev.maxCoeff());
  EXPECT_LE(std::abs(ev(6)), 1e-9 * ev.maxCoeff());  // 7 zero eigenvalues (ascending order)
  EXPECT_GT(ev(7), 1e-6 * ev.maxCoeff());            // and no more
  // A projection takes variance away: the total, and the pair spanning the map, shrink.
  EXPECT_LT(c.trace(), b0.position_covariance_W.trace());
  EXPECT_LT(b.sigma()(0, 7), b0.sigma()(0, 7));
  for (int k = 0; k < 8; ++k) {
    for (int l = k + 1; l < 8; ++l) EXPECT_GT(b.sigma()(k, l), 0.0) << k << ", " << l;
  }
}

TEST(HessianBaselineTest, SimilarityProjectorOfCollinearPointsRemovesSixDirections) {
  std::vector<Eigen::Vector3d> line, plane;
  for (int k = 0; k < 6; ++k) {
    line.emplace_back(10.0 * k, 5.0 * k, 100.0);
    plane.emplace_back(10.0 * k, 3.0 * (k % 2), 100.0);
  }
  const Eigen::MatrixXd p_line = similarity_projector(line);
  const Eigen::MatrixXd p_plane = similarity_projector(plane);
  EXPECT_NEAR(p_line.trace(), 18.0 - 6.0, 1e-9);
  EXPECT_NEAR(p_plane.trace(), 18.0 - 7.0, 1e-9);
  EXPECT_LE((p_plane * p_plane - p_plane).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((p_plane - p_plane.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((p_plane * similarity_columns(plane)).cwiseAbs().maxCoeff(), 1e-9 * 100.0);
  // A single straight leg: rank 3K - 6, still a clear result.
  SyntheticBundleAdjustmentConfig leg = small_scene();
  leg.keyframes_per_leg = leg.num_keyframes;
  const HessianBaseline b = compute_hessian_baseline(make_synthetic_bundle_adjustment(leg, 8));
  EXPECT_TRUE(b.position_covariance_W.allFinite());
  EXPECT_GT(b.sigma()(0, 7), 0.0);
  EXPECT_NE(message_of<std::invalid_argument>([] {
              similarity_projector(
                  {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 3)});
            }).find("all at one place"),
            std::string::npos);
  EXPECT_NE(message_of<std::invalid_argument>([] {
              similarity_projector({Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 0, 3)});
            }).find("2 points, expected at least 3"),
            std::string::npos);
}

// Reprojection residuals of the test's own parametrisation: per keyframe k >= 1 a rotation
// increment (R_CM exp([d]x)) and its position (keyframe 1 without its scale coordinate), per
// point its position. Keyframe 0 is fixed (the gauge).
struct DenseProblem {
  const BundleAdjustmentDescription* ba;
  int scale_axis;
  int num_parameters;

  Eigen::VectorXd residuals(const Eigen::VectorXd& x) const {
    const int num_k = static_cast<int>(ba->keyframes.size());
    std::vector<Eigen::Matrix3d> r(static_cast<size_t>(num_k));
    std::vector<Eigen::Vector3d> c(static_cast<size_t>(num_k));
    int at = 0;
    for (int k = 0; k < num_k; ++k) {
      const BaKeyframe& kf = ba->keyframes[static_cast<size_t>(k)];
      r[static_cast<size_t>(k)] = kf.R_CM;
      c[static_cast<size_t>(k)] = -kf.R_CM.transpose() * kf.p_CM;
      if (k == 0) continue;
      const Eigen::Vector3d d = x.segment<3>(at);
      at += 3;
      if (d.norm() > 0.0) {
        r[static_cast<size_t>(k)] =
            kf.R_CM * Eigen::AngleAxisd(d.norm(), d.normalized()).toRotationMatrix();
      }
      for (int a = 0; a < 3; ++a) {
        if (k == 1 && a == scale_axis) continue;
        c[static_cast<size_t>(k)](a) += x(at++);
      }
    }
    const int point_offset = at;
    Eigen::VectorXd out(2 * static_cast<Eigen::Index>(ba->observations.size()));
    for (size_t o = 0; o < ba->observations.size(); ++o) {
      const BaObservation& ob = ba->observations[o];
      const Eigen::Vector3d p =
          ba->p_M_points[static_cast<size_t>(ob.point)] + x.segment<3>(point_offset + 3 * ob.point);
      const Eigen::Vector3d x_C =
          r[static_cast<size_t>(ob.keyframe)] * (p - c[static_cast<size_t>(ob.keyframe)]);
      const PinholeIntrinsics& i = ba->intrinsics;
      out(2 * static_cast<Eigen::Index>(o)) =
          (i.fx * x_C.x() / x_C.z() + i.cx - ob.uv.x()) / ba->pixel_sigma;
      out(2 * static_cast<Eigen::Index>(o) + 1) =
          (i.fy * x_C.y() / x_C.z() + i.cy - ob.uv.y()) / ba->pixel_sigma;
    }
    return out;
  }
};

TEST(HessianBaselineTest, AgreesWithADenseInverseOfJtJ) {
  SyntheticBundleAdjustmentConfig cfg;
  cfg.num_keyframes = 4;
  cfg.keyframes_per_leg = 2;
  cfg.leg_spacing = 25.0;
  cfg.altitude = 50.0;
  cfg.num_points = 40;
  const BundleAdjustmentDescription ba = make_synthetic_bundle_adjustment(cfg, 3);
  const int num_k = 4;
  const int num_p = static_cast<int>(ba.p_M_points.size());
  ASSERT_GE(num_p, 10);
  const auto center = [&](int k) -> Eigen::Vector3d {
    const BaKeyframe& kf = ba.keyframes[static_cast<size_t>(k)];
    return -kf.R_CM.transpose() * kf.p_CM;
  };
  int scale_axis = 0;
  (center(1) - center(0)).cwiseAbs().maxCoeff(&scale_axis);
  DenseProblem dp{&ba, scale_axis, 6 * (num_k - 1) - 1 + 3 * num_p};
  // Central-difference Jacobian.
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(dp.num_parameters);
  const Eigen::Index m = dp.residuals(x0).size();
  Eigen::MatrixXd j(m, dp.num_parameters);
  constexpr double kStep = 1e-6;
  for (int q = 0; q < dp.num_parameters; ++q) {
    Eigen::VectorXd xp = x0, xm = x0;
    xp(q) += kStep;
    xm(q) -= kStep;
    j.col(q) = (dp.residuals(xp) - dp.residuals(xm)) / (2 * kStep);
  }
  const Eigen::MatrixXd h = j.transpose() * j;
  const Eigen::LLT<Eigen::MatrixXd> llt(h);
  ASSERT_EQ(llt.info(), Eigen::Success);
  const Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(h.rows(), h.cols()));
  // Covariance of the keyframe positions in M, 3K x 3K, zeros where the gauge holds.
  Eigen::MatrixXd select = Eigen::MatrixXd::Zero(3 * num_k, dp.num_parameters);
  int at = 0;
  for (int k = 1; k < num_k; ++k) {
    at += 3;  // rotation
    for (int a = 0; a < 3; ++a) {
      if (k == 1 && a == scale_axis) continue;
      select(3 * k + a, at++) = 1.0;
    }
  }
  const Eigen::MatrixXd cov_M = select * cov * select.transpose();
  const MapToWorld& s = ba.map_to_world;
  Eigen::MatrixXd expected(3 * num_k, 3 * num_k);
  for (int k = 0; k < num_k; ++k) {
    for (int l = 0; l < num_k; ++l) {
      expected.block<3, 3>(3 * k, 3 * l) =
          s.scale * s.scale * s.R_WM * cov_M.block<3, 3>(3 * k, 3 * l) * s.R_WM.transpose();
    }
  }
  const HessianBaseline b = compute_hessian_baseline(ba, BaselineGauge::kFirstKeyframe);
  EXPECT_LE((b.position_covariance_W - expected).cwiseAbs().maxCoeff(),
            kNumerical * expected.cwiseAbs().maxCoeff());
  // The default gauge: P C P with P = I - G (G^T G)^-1 G^T written out here (normal
  // equations, not the library's QR), G the similarities of the positions in W.
  const Eigen::MatrixXd g = similarity_columns(positions_W(ba));
  const Eigen::MatrixXd p = Eigen::MatrixXd::Identity(3 * num_k, 3 * num_k) -
                            g * (g.transpose() * g).ldlt().solve(g.transpose());
  const Eigen::MatrixXd aligned = p * expected * p;
  const HessianBaseline b_aligned = compute_hessian_baseline(ba);
  EXPECT_LE((b_aligned.position_covariance_W - aligned).cwiseAbs().maxCoeff(),
            kNumerical * aligned.cwiseAbs().maxCoeff());
  for (int k = 0; k < num_k; ++k) {
    for (int l = k + 1; l < num_k; ++l) {
      const Eigen::Matrix3d c =
          expected.block<3, 3>(3 * k, 3 * k) + expected.block<3, 3>(3 * l, 3 * l) -
          expected.block<3, 3>(3 * k, 3 * l) - expected.block<3, 3>(3 * l, 3 * k);
      EXPECT_NEAR(b.sigma()(k, l), std::sqrt(c.trace() / 3.0),
                  kNumerical * std::sqrt(c.trace() / 3.0));
    }
  }
}

// Down-looking keyframes at p_WK (identity map_to_world) observing the listed points, noise
// free.
BundleAdjustmentDescription scene(const std::vector<Eigen::Vector3d>& p_WK,
                                  const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<std::vector<int>>& seen_by) {
  BundleAdjustmentDescription ba;
  ba.intrinsics = PinholeIntrinsics{500.0, 500.0, 320.0, 240.0};
  Eigen::Matrix3d R_CW;
  R_CW << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  for (const Eigen::Vector3d& p : p_WK) ba.keyframes.push_back(BaKeyframe{R_CW, -R_CW * p});
  ba.p_M_points = points;
  for (size_t j = 0; j < points.size(); ++j) {
    for (int k : seen_by[j]) {
      const BaKeyframe& kf = ba.keyframes[static_cast<size_t>(k)];
      const Eigen::Vector3d x = kf.R_CM * points[j] + kf.p_CM;
      ba.observations.push_back(BaObservation{
          k, static_cast<int>(j),
          Eigen::Vector2d(500.0 * x.x() / x.z() + 320.0, 500.0 * x.y() / x.z() + 240.0)});
    }
  }
  return ba;
}

// Keyframes 0 and 1 share points A; keyframe 2, at keyframe 1's position plus `offset`, is
// tied to them by points C seen by all three, and shares points B with keyframe 1 only:
// with offset 0 the depths of B along keyframe 1's rays are not observable (keyframes 1
// and 2 differ by a pure rotation), with a tiny offset barely.
BundleAdjustmentDescription degenerate_scene(double offset) {
  std::vector<Eigen::Vector3d> kf{{0, 0, 50}, {20, 0, 50}, {20 + offset, 0, 50}};
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int>> seen;
  for (int a = 0; a < 12; ++a) {
    points.emplace_back(-5.0 + 3.0 * (a % 4), -6.0 + 4.0 * (a / 4), 0.3 * (a % 3));
    seen.push_back({0, 1});
  }
  for (int c = 0; c < 6; ++c) {
    points.emplace_back(8.0 + 2.0 * (c % 3), -3.0 + 6.0 * (c / 3), 0.4 * (c % 2));
    seen.push_back({0, 1, 2});
  }
  for (int b = 0; b < 12; ++b) {
    points.emplace_back(22.0 + 3.0 * (b % 4), -6.0 + 4.0 * (b / 4), 0.5 * (b % 2));
    seen.push_back({1, 2});
  }
  return scene(kf, points, seen);
}

// Keyframes 0 and 1 share points A; keyframe 2 sees only 4 points, also seen by 0 and 1,
// within `spread` of each other: a resection from a near point-like target leaves its
// position barely observable.
BundleAdjustmentDescription cluster_scene(double spread) {
  std::vector<Eigen::Vector3d> kf{{0, 0, 50}, {20, 0, 50}, {40, 0, 50}};
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int>> seen;
  for (int a = 0; a < 12; ++a) {
    points.emplace_back(-5.0 + 3.0 * (a % 4), -6.0 + 4.0 * (a / 4), 0.3 * (a % 3));
    seen.push_back({0, 1});
  }
  const Eigen::Vector3d corners[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.2, 1}};
  for (const Eigen::Vector3d& c : corners) {
    points.push_back(Eigen::Vector3d(15.0, 2.0, 0.0) + spread * c);
    seen.push_back({0, 1, 2});
  }
  return scene(kf, points, seen);
}

TEST(HessianBaselineTest, RankDeficientOrIllConditionedInputIsAClearError) {
  EXPECT_NO_THROW(compute_hessian_baseline(cluster_scene(10.0)));
  for (double spread : {1e-5, 1e-7}) {
    const std::string what =
        message_of<std::runtime_error>([&] { compute_hessian_baseline(cluster_scene(spread)); });
    EXPECT_TRUE(what.find("rank deficient") != std::string::npos ||
                what.find("ill-conditioned") != std::string::npos)
        << "spread " << spread << ": '" << what << "'";
  }
  // The well-posed version of the scene works.
  EXPECT_NO_THROW(compute_hessian_baseline(degenerate_scene(5.0)));
  for (double offset : {0.0, 1e-10}) {
    const std::string what =
        message_of<std::runtime_error>([&] { compute_hessian_baseline(degenerate_scene(offset)); });
    EXPECT_TRUE(what.find("rank deficient") != std::string::npos ||
                what.find("ill-conditioned") != std::string::npos)
        << "offset " << offset << ": '" << what << "'";
  }
  // Caught before Ceres, with the culprit named.
  BundleAdjustmentDescription once = degenerate_scene(5.0);
  once.observations.pop_back();  // the last point is now seen by keyframe 1 only
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              compute_hessian_baseline(once);
            }).find("point 29 is observed by 1 keyframe"),
            std::string::npos);
  BundleAdjustmentDescription same = degenerate_scene(5.0);
  same.keyframes[1] = same.keyframes[0];
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              compute_hessian_baseline(same);
            }).find("keyframes 0 and 1 at the same position"),
            std::string::npos);
  BundleAdjustmentDescription bad = degenerate_scene(5.0);
  bad.pixel_sigma = 0.0;
  EXPECT_THROW(compute_hessian_baseline(bad), std::invalid_argument);
  bad = degenerate_scene(5.0);
  bad.observations[0].keyframe = 3;
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              compute_hessian_baseline(bad);
            }).find("observation 0"),
            std::string::npos);
  bad = degenerate_scene(5.0);
  bad.p_M_points[0].z() = 60.0;  // above the cameras
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              compute_hessian_baseline(bad);
            }).find("behind keyframe"),
            std::string::npos);
}

// Not bit for bit: SuiteSparseQR's BLAS kernels round differently with the alignment of
// the buffers they get (measured: 7e-15 relative between calls of one process; two runs of
// one program agree bit for bit).
TEST(HessianBaselineTest, SameInputSameBits) {
  // Bit for bit, also within one process (the dense Schur path; Ceres' SPARSE_QR covariance
  // differs in the last bits from one call to the next).
  const BundleAdjustmentDescription ba = make_synthetic_bundle_adjustment(small_scene(), 4);
  for (BaselineGauge gauge : {BaselineGauge::kSimilarityAligned, BaselineGauge::kFirstKeyframe}) {
    const Eigen::MatrixXd a = compute_hessian_baseline(ba, gauge).position_covariance_W;
    std::vector<double> noise(1000, 1.0);  // another heap layout for the second call
    const Eigen::MatrixXd b = compute_hessian_baseline(ba, gauge).position_covariance_W;
    EXPECT_TRUE(a == b);
    EXPECT_GT(noise.size(), 0u);
  }
}

}  // namespace
}  // namespace skyobs::error_model
