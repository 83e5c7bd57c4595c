// SPDX-License-Identifier: MIT
#include "skyobs/slam/sim3.hpp"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

namespace skyobs::slam {
namespace {

Sim3 some_sim3() {
  return Sim3(1.7, Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
              Eigen::Vector3d(0.3, -0.2, 1.5));
}

TEST(SlamSim3Test, ComposesAndInverts) {
  const Sim3 S = some_sim3();
  const Eigen::Vector3d x(0.5, -1.0, 2.0);
  EXPECT_LT(((S.inverse() * S) * x - x).norm(), 1e-12);
  EXPECT_LT((S * (S * x) - (S * S) * x).norm(), 1e-12);
  EXPECT_NEAR((S * x - S * Eigen::Vector3d::Zero()).norm(), 1.7 * x.norm(), 1e-12);
  // The isometry of a similarity projects points like it: pi(s R x + t) = pi(R x + t / s).
  const Eigen::Vector3d a = S * x;
  const Eigen::Vector3d b = S.to_isometry() * x;
  EXPECT_NEAR(a.x() / a.z(), b.x() / b.z(), 1e-12);
  EXPECT_NEAR(a.y() / a.z(), b.y() / b.z(), 1e-12);
}

TEST(SlamSim3Test, HornAlignmentRecoversTheSimilarity) {
  const Sim3 S = some_sim3();
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector3d> p, q;
  for (int i = 0; i < 20; ++i) {
    p.emplace_back(n(rng), n(rng), n(rng));
    q.push_back(S * p.back());
  }
  const Sim3 A = align_sim3(p, q);
  EXPECT_NEAR(A.s, 1.7, 1e-9);
  EXPECT_LT((A.R - S.R).norm(), 1e-9);
  EXPECT_LT((A.t - S.t).norm(), 1e-9);
  EXPECT_THROW(align_sim3({p[0], p[1]}, {q[0], q[1]}), std::invalid_argument);
}

// Two cameras 1 m apart over a field of points 8-12 m away; 40 % of the correspondences
// wrong; camera 2's map at half the scale of camera 1's (the scale drift of a monocular loop).
TEST(SlamSim3Test, RansacFindsTheSimilarityDespiteOutliers) {
  PinholeCamera cam;
  const Eigen::Isometry3d X_C1C2 =
      Eigen::Translation3d(1.0, 0.1, 0.0) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ());
  const double s = 2.0;  // p1 = s X_C1C2 p2
  const Sim3 truth(s, X_C1C2.linear(), s * X_C1C2.translation());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> p1, p2;
  std::vector<Eigen::Vector2d> z1, z2;
  std::vector<double> s1, s2;
  for (int i = 0; i < 100; ++i) {
    Eigen::Vector3d c1(4.0 * u(rng), 3.0 * u(rng), 10.0 + 2.0 * u(rng));
    Eigen::Vector3d c2 = truth.inverse() * c1;
    if (i % 5 < 2) c2 = Eigen::Vector3d(4.0 * u(rng), 3.0 * u(rng), 5.0 + u(rng));  // outlier
    p1.push_back(c1);
    p2.push_back(c2);
    z1.push_back(cam.project(truth * (truth.inverse() * c1)));
    z2.push_back(cam.project(truth.inverse() * c1));
    s1.push_back(1.0);
    s2.push_back(1.0);
  }
  const Sim3Result r = ransac_sim3(p1, p2, z1, z2, s1, s2, cam);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.num_inliers, 60);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(r.inliers[static_cast<std::size_t>(i)], i % 5 >= 2) << i;
  EXPECT_NEAR(r.S12.s, 2.0, 1e-9);
  EXPECT_LT((r.S12.t - truth.t).norm(), 1e-8);
  // Deterministic: same seed, same result.
  const Sim3Result again = ransac_sim3(p1, p2, z1, z2, s1, s2, cam);
  EXPECT_EQ(again.S12.s, r.S12.s);
  EXPECT_THROW(ransac_sim3(p1, {}, z1, z2, s1, s2, cam), std::invalid_argument);
}

// A ring of 24 keyframes whose odometry drifts in scale (each step 2 % shorter) and heading:
// the pose graph with the loop edge (the true relative similarity between the last and the
// first) closes the ring, with the first keyframe fixed.
TEST(SlamSim3Test, PoseGraphOptimisationSpreadsTheLoopCorrection) {
  constexpr int kN = 24;
  std::vector<Sim3> truth;  // S_iW
  for (int i = 0; i < kN; ++i) {
    const double a = 2.0 * M_PI * i / kN;
    const Eigen::Matrix3d R_WC = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d p_WC(10.0 * std::cos(a), 10.0 * std::sin(a), 0.0);
    truth.push_back(Sim3(1.0, R_WC.transpose(), -(R_WC.transpose() * p_WC)));
  }
  // Drifting odometry: S_i+1,i measured with scale 0.98 and a 0.01 rad yaw error.
  std::map<long, Sim3> S;
  S[0] = truth[0];
  std::vector<Sim3Edge> edges;
  const Sim3 drift(0.98, Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                   Eigen::Vector3d::Zero());
  for (int i = 0; i + 1 < kN; ++i) {
    Sim3Edge e;
    e.i = i + 1;
    e.j = i;
    e.S_ij = drift * truth[i + 1] * truth[i].inverse();
    edges.push_back(e);
    S[i + 1] = e.S_ij * S[i];  // dead reckoning
  }
  auto error = [&](const std::map<long, Sim3>& est) {
    double worst = 0.0;
    for (int i = 0; i < kN; ++i) {
      const Eigen::Vector3d c_est = est.at(i).inverse() * Eigen::Vector3d::Zero();
      const Eigen::Vector3d c_true = truth[i].inverse() * Eigen::Vector3d::Zero();
      worst = std::max(worst, (c_est - c_true).norm());
    }
    return worst;
  };
  const double before = error(S);
  Sim3Edge loop;
  loop.i = kN - 1;
  loop.j = 0;
  loop.S_ij = truth[kN - 1] * truth[0].inverse();
  edges.push_back(loop);
  const Sim3GraphSummary summary = optimize_sim3_graph(&S, edges, {0}, 50);
  const double after = error(S);
  std::printf(
      "ring of %d keyframes: worst position error %.2f m before, %.2f m after (cost %.3g -> "
      "%.3g)\n",
      kN, before, after, summary.initial_cost, summary.final_cost);
  EXPECT_GT(before, 3.0);
  EXPECT_LT(after, 0.2 * before);
  EXPECT_LT(summary.final_cost, 0.05 * summary.initial_cost);
  EXPECT_EQ(S.at(0).t, truth[0].t);  // fixed
  Sim3Edge bad;
  bad.i = 0;
  bad.j = 99;
  EXPECT_THROW(optimize_sim3_graph(&S, {bad}, {}), std::invalid_argument);
}

// Adjacent legs of a boustrophedon seen from 150 m (depth 1 in map units): two keyframes a
// few ground metres apart, their map points on the field, each at its pixel to 0.3 px but 3 %
// off in depth along its ray (monocular triangulation over short baselines), 10 % wrong
// correspondences. Horn's 3-D fit inherits the depth errors; the refinement on the pixels
// (ORB-SLAM's OptimizeSim3) takes the similarity from the directions (a loop on the 3-D fit
// alone makes the map worse).
TEST(SlamSim3Test, RefinementOnThePixelsBeatsTheThreeDimensionalFit) {
  PinholeCamera cam;
  const Sim3 truth(
      1.02, Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix(),
      Eigen::Vector3d(0.06, -0.03, 0.01));  // p1 = truth p2
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> p1, p2;
  std::vector<Eigen::Vector2d> z1, z2;
  std::vector<double> s1, s2;
  std::vector<bool> use;
  constexpr int kN = 120;
  for (int i = 0; i < kN; ++i) {
    const Eigen::Vector2d px(40.0 + 720.0 * u(rng), 40.0 + 520.0 * u(rng));
    const Eigen::Vector3d c1 =
        cam.unproject(px) * (1.0 + 0.01 * g(rng));  // a field with 1 % relief
    Eigen::Vector3d c2 = truth.inverse() * c1;
    const bool wrong = i % 10 == 0;
    if (wrong)
      c2 = truth.inverse() * (cam.unproject(Eigen::Vector2d(40.0 + 720.0 * u(rng), 300.0)));
    z1.push_back(cam.project(c1) + 0.3 * Eigen::Vector2d(g(rng), g(rng)));
    z2.push_back(cam.project(c2) + 0.3 * Eigen::Vector2d(g(rng), g(rng)));
    p1.push_back(c1 * (1.0 + 0.03 * g(rng)));
    p2.push_back(c2 * (1.0 + 0.03 * g(rng)));
    s1.push_back(1.0);
    s2.push_back(1.0);
    use.push_back(!wrong);
  }
  // The camera-2 centre in camera 1 and the rotation: what a loop correction moves.
  auto centre_error = [&](const Sim3& S) {
    return ((S * Eigen::Vector3d::Zero()) - (truth * Eigen::Vector3d::Zero())).norm();
  };
  auto rotation_error = [&](const Sim3& S) {
    return Eigen::AngleAxisd(S.R * truth.R.transpose()).angle();
  };
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < kN; ++i) {
    if (!use[static_cast<std::size_t>(i)]) continue;
    a.push_back(p2[static_cast<std::size_t>(i)]);
    b.push_back(p1[static_cast<std::size_t>(i)]);
  }
  const Sim3 horn = align_sim3(a, b);
  const Sim3Result r = refine_sim3(horn, p1, p2, z1, z2, s1, s2, use, cam);
  std::printf(
      "3-D fit: centre %.4f, rotation %.5f rad, scale %.4f; refined: centre %.4f, rotation %.5f "
      "rad, "
      "scale %.4f, %d inliers\n",
      centre_error(horn), rotation_error(horn), horn.s, centre_error(r.S12), rotation_error(r.S12),
      r.S12.s, r.num_inliers);
  ASSERT_TRUE(r.success);
  // Measured 0.022 -> 0.0065 (1 ground metre at 150 m) and 0.0196 -> 0.0060 rad; a flat field
  // leaves the tilt and the shift across it correlated, hence the residual.
  EXPECT_LT(centre_error(r.S12), 0.5 * centre_error(horn));
  EXPECT_LT(rotation_error(r.S12), 0.5 * rotation_error(horn));
  // The wrong correspondences are not inliers; nearly all the right ones are.
  for (int i = 0; i < kN; i += 10) EXPECT_FALSE(r.inliers[static_cast<std::size_t>(i)]) << i;
  EXPECT_GE(r.num_inliers, 95);
  // Deterministic; and the sizes are checked.
  const Sim3Result again = refine_sim3(horn, p1, p2, z1, z2, s1, s2, use, cam);
  EXPECT_EQ(again.S12.s, r.S12.s);
  EXPECT_EQ(again.S12.t, r.S12.t);
  EXPECT_THROW(refine_sim3(horn, p1, p2, z1, z2, s1, s2, {}, cam), std::invalid_argument);
}

}  // namespace
}  // namespace skyobs::slam
