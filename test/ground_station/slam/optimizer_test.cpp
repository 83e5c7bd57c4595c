// SPDX-License-Identifier: MIT
#include "skyobs/slam/optimizer.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "skyobs/slam/geometry.hpp"

namespace skyobs::slam {
namespace {

constexpr double kJacobianTol = 1e-6;  // [-] relative, central differences of step ~1e-6

PinholeCamera crop_camera() {
  return PinholeCamera::from_hfov(800, 600, 61.0 * M_PI / 180.0);
}

Eigen::Isometry3d pose(double roll, double pitch, double yaw, const Eigen::Vector3d& t) {
  return make_isometry((Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                           .toRotationMatrix(),
                       t);
}

TEST(SlamOptimizerTest, ParamsRoundTrip) {
  const Eigen::Isometry3d X = pose(0.1, -0.2, 2.5, Eigen::Vector3d(1, 2, 3));
  const auto p = to_params(X);
  EXPECT_TRUE(from_params(p.data()).isApprox(X, 1e-12));
}

// Central differences of the reprojection functor, step 1e-6 on every parameter. (Ceres'
// NumericDiffCostFunction scales its step by |x|, which leaves too small a step at x = 0 for
// the identity pose below.)
void central_differences(const ReprojectionError& e, const double* pose, const double* point,
                         double* r, double** J) {
  constexpr double h = 1e-6;
  e(pose, point, r);
  for (int b = 0; b < 2; ++b) {
    const int n = b == 0 ? 6 : 3;
    for (int j = 0; j < n; ++j) {
      double x_plus[6], x_minus[6];
      std::copy(b == 0 ? pose : point, (b == 0 ? pose : point) + n, x_plus);
      std::copy(b == 0 ? pose : point, (b == 0 ? pose : point) + n, x_minus);
      x_plus[j] += h;
      x_minus[j] -= h;
      double r_plus[2], r_minus[2];
      e(b == 0 ? x_plus : pose, b == 0 ? point : x_plus, r_plus);
      e(b == 0 ? x_minus : pose, b == 0 ? point : x_minus, r_minus);
      for (int i = 0; i < 2; ++i) J[b][i * n + j] = (r_plus[i] - r_minus[i]) / (2.0 * h);
    }
  }
}

// The analytic Jacobians of the reprojection (ReprojectionCost) against central differences
// and against Ceres' automatic differentiation of the same functor, at poses that exercise
// both branches of the SO(3) left Jacobian: a large rotation, one near pi (the nadir camera
// of the crop missions), one below the series threshold |w| = 1e-2 and the identity.
TEST(SlamOptimizerTest, AnalyticReprojectionJacobiansMatchNumericalAndAutomaticOnes) {
  const PinholeCamera cam = crop_camera();
  const ReprojectionError e(Eigen::Vector2d(410.0, 280.0), 1.2, cam);
  const ReprojectionCost analytic(e);
  ceres::AutoDiffCostFunction<ReprojectionError, 2, 6, 3> automatic(new ReprojectionError(e));
  const std::vector<std::array<double, 6>> poses = {
      to_params(pose(0.02, -0.03, 0.4, Eigen::Vector3d(0.5, -0.3, 1.0))),
      to_params(pose(M_PI - 0.03, 0.02, 1.3, Eigen::Vector3d(1.0, -2.0, 150.0))),
      {0.004, -0.003, 0.002, 0.2, 0.1, -0.5},
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  for (std::size_t c = 0; c < poses.size(); ++c) {
    SCOPED_TRACE("pose " + std::to_string(c));
    // In front of the camera for every pose: for the nadir one (z down-range) a ground point.
    const double point[3] = {3.0, -2.0, c == 1 ? 0.5 : 140.0};
    const double* blocks[2] = {poses[c].data(), point};
    double ra[2], rn[2], rd[2], ja0[12], ja1[6], jn0[12], jn1[6], jd0[12], jd1[6];
    double* ja[2] = {ja0, ja1};
    double* jn[2] = {jn0, jn1};
    double* jd[2] = {jd0, jd1};
    ASSERT_TRUE(analytic.Evaluate(blocks, ra, ja));
    central_differences(e, poses[c].data(), point, rn, jn);
    ASSERT_TRUE(automatic.Evaluate(blocks, rd, jd));
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(ra[k], rd[k], 1e-9 * (1.0 + std::abs(rd[k]))) << k;
    for (int k = 0; k < 12; ++k) {
      EXPECT_NEAR(ja0[k], jn0[k], kJacobianTol * (1.0 + std::abs(ja0[k]))) << k;
      EXPECT_NEAR(ja0[k], jd0[k], 1e-9 * (1.0 + std::abs(jd0[k]))) << k;
    }
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(ja1[k], jn1[k], kJacobianTol * (1.0 + std::abs(ja1[k]))) << k;
      EXPECT_NEAR(ja1[k], jd1[k], 1e-9 * (1.0 + std::abs(jd1[k]))) << k;
    }
    // The pose-only cost is the same function of the pose with the point held.
    const PoseReprojectionCost pose_only(e, Eigen::Vector3d(point[0], point[1], point[2]));
    const double* pose_block[1] = {poses[c].data()};
    double rp[2], jp0[12];
    double* jp[1] = {jp0};
    ASSERT_TRUE(pose_only.Evaluate(pose_block, rp, jp));
    for (int k = 0; k < 2; ++k) EXPECT_EQ(rp[k], ra[k]);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(jp0[k], ja0[k]);
    // Without Jacobians, the same residual.
    double r_only[2];
    ASSERT_TRUE(analytic.Evaluate(blocks, r_only, nullptr));
    for (int k = 0; k < 2; ++k) EXPECT_EQ(r_only[k], ra[k]);
  }
}

// The cache of R(w) and J_l(w) serves only the w it was computed from, and a cost function
// that uses it gives the same bits as one that computes its own.
TEST(SlamOptimizerTest, PoseLinearisationsServeOnlyTheirPointAndChangeNoBit) {
  const PinholeCamera cam = crop_camera();
  const ReprojectionError e(Eigen::Vector2d(410.0, 280.0), 1.2, cam);
  std::array<double, 6> x =
      to_params(pose(M_PI - 0.03, 0.02, 1.3, Eigen::Vector3d(1.0, -2.0, 150.0)));
  PoseLinearisations cache;
  const int k = cache.add(x.data());
  EXPECT_EQ(cache.rotation(k, x.data()), nullptr);  // nothing before Ceres prepares
  cache.PrepareForEvaluation(false, true);
  ASSERT_NE(cache.rotation(k, x.data()), nullptr);
  EXPECT_EQ(cache.left_jacobian(k, x.data()), nullptr);  // residuals only were asked for
  cache.PrepareForEvaluation(true, false);
  ASSERT_NE(cache.left_jacobian(k, x.data()), nullptr);
  EXPECT_EQ(cache.rotation(k + 1, x.data()), nullptr);
  const ReprojectionCost own(e), shared(e, &cache, k);
  const double point[3] = {3.0, -2.0, 0.5};
  const double* blocks[2] = {x.data(), point};
  double r0[2], r1[2], j00[12], j01[6], j10[12], j11[6];
  double* j0[2] = {j00, j01};
  double* j1[2] = {j10, j11};
  ASSERT_TRUE(own.Evaluate(blocks, r0, j0));
  ASSERT_TRUE(shared.Evaluate(blocks, r1, j1));
  for (int i = 0; i < 2; ++i) EXPECT_EQ(r0[i], r1[i]);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(j00[i], j10[i]);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(j01[i], j11[i]);
  // The pose moved without a new PrepareForEvaluation: the stale entry is not used.
  x[0] += 1e-3;
  EXPECT_EQ(cache.rotation(k, x.data()), nullptr);
  ASSERT_TRUE(own.Evaluate(blocks, r0, j0));
  ASSERT_TRUE(shared.Evaluate(blocks, r1, j1));
  for (int i = 0; i < 2; ++i) EXPECT_EQ(r0[i], r1[i]);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(j00[i], j10[i]);
}

// A frame observing n ground points from X_CM, 0.5 px noise, a share of them wrong.
struct PoseProblem {
  Map map;  // owns the points
  Frame frame;
  std::vector<bool> corrupted;
};

void make_pose_problem(PoseProblem* p, const Eigen::Isometry3d& X_CM, int n, double outlier_share) {
  const PinholeCamera cam = crop_camera();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-80.0, 80.0), w(-60.0, 60.0), any(20.0, 780.0);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  Frame& f = p->frame;
  f.width = 800;
  f.height = 600;
  f.level_scale = {1.0f};
  f.descriptors = cv::Mat(n, 32, CV_8UC1, cv::Scalar(0));
  std::vector<MapPoint*> points;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_M(u(rng), w(rng), 0.0);
    Eigen::Vector2d uv = cam.project(X_CM * p_M) + Eigen::Vector2d(noise(rng), noise(rng));
    const bool bad = coin(rng) < outlier_share;
    if (bad) uv = Eigen::Vector2d(any(rng), any(rng) * 0.75);
    p->corrupted.push_back(bad);
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())),
                             31.0f, 0.0f, 1.0f, 0);
    points.push_back(p->map.add_point(p_M, 0));
  }
  f.build_grid();
  f.map_points = points;
}

TEST(SlamOptimizerTest, PoseOptimisationRecoversThePoseAndFlagsOutliers) {
  // Camera 150 m above the ground, looking down (C: x right, y down, z down-range).
  const Eigen::Isometry3d X_CM = pose(M_PI + 0.02, 0.01, 0.3, Eigen::Vector3d(1.0, -2.0, 150.0));
  PoseProblem p;
  make_pose_problem(&p, X_CM, 400, 0.15);
  Eigen::Isometry3d start = X_CM;
  start.translation() += Eigen::Vector3d(1.5, -1.0, 2.0);
  start.linear() =
      Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix() * start.linear();
  p.frame.X_CM = start;
  const OptimizationSummary s = optimize_pose(&p.frame, crop_camera());
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_LT((p.frame.X_CM.translation() - X_CM.translation()).norm(), 0.3);  // [m] at 150 m
  EXPECT_LT(Eigen::AngleAxisd(p.frame.X_CM.linear() * X_CM.linear().transpose()).angle(), 1e-3);
  int caught = 0, wrong = 0, corrupted = 0;
  for (std::size_t i = 0; i < p.corrupted.size(); ++i) {
    corrupted += p.corrupted[i] ? 1 : 0;
    caught += p.corrupted[i] && p.frame.outliers[i] ? 1 : 0;
    wrong += !p.corrupted[i] && p.frame.outliers[i] ? 1 : 0;
  }
  EXPECT_GE(caught, corrupted * 95 / 100);
  EXPECT_LE(wrong, 400 / 20);  // chi2 95 %: about 5 % of the good ones
  EXPECT_EQ(s.inliers + s.outliers, 400);
}

// The pose optimisation stops once a round changes no outlier: the rounds it skips would not
// have moved the pose. Against ORB-SLAM's four rounds, all of them solved
// (pose_stop_when_settled = false).
TEST(SlamOptimizerTest, PoseOptimisationStopsWhenTheOutliersSettle) {
  const Eigen::Isometry3d X_CM = pose(M_PI + 0.02, 0.01, 0.3, Eigen::Vector3d(1.0, -2.0, 150.0));
  OptimizerConfig every_round;  // ORB-SLAM's: all 4 rounds, whatever
  every_round.pose_stop_when_settled = false;
  for (const double share : {0.0, 0.15}) {
    SCOPED_TRACE("outlier share " + std::to_string(share));
    PoseProblem p;
    make_pose_problem(&p, X_CM, 400, share);
    Eigen::Isometry3d start = X_CM;
    start.translation() += Eigen::Vector3d(1.5, -1.0, 2.0);
    p.frame.X_CM = start;
    Frame full = p.frame;
    const OptimizationSummary s = optimize_pose(&p.frame, crop_camera());
    const OptimizationSummary f = optimize_pose(&full, crop_camera(), every_round);
    EXPECT_EQ(f.rounds, every_round.pose_rounds);
    EXPECT_GE(s.rounds, 1);
    EXPECT_LT(s.rounds, f.rounds);
    if (share == 0.0) {
      EXPECT_EQ(s.rounds, 1);  // nothing to flag: the first round settles it
    }
    EXPECT_LT((p.frame.X_CM.translation() - full.X_CM.translation()).norm(), 1e-6);  // [m]
    EXPECT_LT(Eigen::AngleAxisd(p.frame.X_CM.linear() * full.X_CM.linear().transpose()).angle(),
              1e-8);
    EXPECT_EQ(p.frame.outliers, full.outliers);
    EXPECT_EQ(s.inliers, f.inliers);
  }
}

// The pose optimisation's rounds solved by ceres::TinySolver (the default, the Huber loss
// folded into its residuals) end where ceres::Solve's do, outliers included, from near and
// far starts (30 m and 3 degrees off: 140 px); all rounds run in both.
TEST(SlamOptimizerTest, PoseOptimisationTinySolverAgreesWithCeresSolve) {
  const Eigen::Isometry3d X_CM = pose(M_PI + 0.02, 0.01, 0.3, Eigen::Vector3d(1.0, -2.0, 150.0));
  OptimizerConfig config;
  config.pose_stop_when_settled = false;
  ASSERT_EQ(config.pose_solver, OptimizerConfig::PoseSolver::kTinySolver);
  OptimizerConfig reference = config;
  reference.pose_solver = OptimizerConfig::PoseSolver::kCeresSolve;
  for (const double share : {0.0, 0.15, 0.4}) {
    for (const double off : {0.3, 3.0, 8.0, 15.0, 30.0}) {  // [m], and as many tenths of a degree
      SCOPED_TRACE("outlier share " + std::to_string(share) + ", start " + std::to_string(off) +
                   " m off");
      PoseProblem p;
      make_pose_problem(&p, X_CM, 400, share);
      Eigen::Isometry3d start = X_CM;
      start.translation() += off * Eigen::Vector3d(0.6, -0.5, 0.6);
      start.linear() =
          Eigen::AngleAxisd(0.1 * off * M_PI / 180.0, Eigen::Vector3d(1.0, 0.5, 0.0).normalized()) *
          start.linear();
      p.frame.X_CM = start;
      Frame ref = p.frame;
      const OptimizationSummary r = optimize_pose(&ref, crop_camera(), reference);
      const OptimizationSummary s = optimize_pose(&p.frame, crop_camera(), config);
      EXPECT_EQ(s.rounds, config.pose_rounds);
      EXPECT_EQ(r.rounds, config.pose_rounds);
      // The two stop on different tests (Ceres: cost change relative to the cost below 1e-6;
      // TinySolver: absolute), up to 8e-5 m and 1.5e-6 rad apart here (1e-3 px at 150 m),
      // against 0.5 px of noise.
      EXPECT_LT((p.frame.X_CM.translation() - ref.X_CM.translation()).norm(), 2e-4);  // [m]
      EXPECT_LT(Eigen::AngleAxisd(p.frame.X_CM.linear() * ref.X_CM.linear().transpose()).angle(),
                4e-6);
      EXPECT_EQ(p.frame.outliers, ref.outliers);
      EXPECT_EQ(s.inliers, r.inliers);
      EXPECT_NEAR(s.final_cost, r.final_cost, 1e-6 * r.final_cost);
      EXPECT_LT((p.frame.X_CM.translation() - X_CM.translation()).norm(), 0.3);  // [m] at 150 m
    }
  }
}

// Four nadir keyframes 8 m apart at 150 m over 300 points, all seen by all: the last two
// keyframes and every point perturbed by 0.3 m, pixels by 0.5 px (seeded).
struct FourKeyframes {
  Map map;
  std::vector<KeyFrame*> kfs;
  std::vector<Eigen::Isometry3d> truth;
};

void make_four_keyframes(const PinholeCamera& cam, FourKeyframes* out) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-60.0, 60.0), w(-40.0, 40.0), h(-2.0, 2.0);
  std::normal_distribution<double> noise(0.0, 0.5), drift(0.0, 0.3);
  std::vector<Eigen::Isometry3d>& truth = out->truth;
  for (int k = 0; k < 4; ++k)
    truth.push_back(
        pose(M_PI, 0.0, 0.0, Eigen::Vector3d(0.0, 0.0, 150.0)) *
        make_isometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-8.0 * k, 0.0, 0.0)));
  std::vector<Eigen::Vector3d> p_M;
  for (int i = 0; i < 300; ++i) p_M.emplace_back(u(rng), w(rng), h(rng));
  Map& map = out->map;
  std::vector<KeyFrame*>& kfs = out->kfs;
  for (int k = 0; k < 4; ++k) {
    Frame f;
    f.id = k;
    f.width = 800;
    f.height = 600;
    f.level_scale = {1.0f};
    f.descriptors = cv::Mat(static_cast<int>(p_M.size()), 32, CV_8UC1, cv::Scalar(0));
    for (const Eigen::Vector3d& p : p_M) {
      const Eigen::Vector2d uv = cam.project(truth[static_cast<std::size_t>(k)] * p) +
                                 Eigen::Vector2d(noise(rng), noise(rng));
      f.keypoints.emplace_back(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())),
                               31.0f, 0.0f, 1.0f, 0);
    }
    f.build_grid();
    f.X_CM = truth[static_cast<std::size_t>(k)];
    if (k >= 2) f.X_CM.translation() += Eigen::Vector3d(drift(rng), drift(rng), drift(rng));
    kfs.push_back(map.add_keyframe(f));
  }
  for (std::size_t i = 0; i < p_M.size(); ++i) {
    MapPoint* mp = map.add_point(p_M[i] + Eigen::Vector3d(drift(rng), drift(rng), drift(rng)), 0);
    for (KeyFrame* kf : kfs) map.add_observation(kf, static_cast<int>(i), mp);
    map.update_point(mp);
  }
  for (KeyFrame* kf : kfs) map.update_connections(kf);
}

TEST(SlamOptimizerTest, LocalBundleAdjustmentReducesTheReprojectionError) {
  const PinholeCamera cam = crop_camera();
  FourKeyframes scene;
  make_four_keyframes(cam, &scene);
  Map& map = scene.map;
  const std::vector<KeyFrame*>& kfs = scene.kfs;
  const std::vector<Eigen::Isometry3d>& truth = scene.truth;
  const Eigen::Isometry3d before = kfs[3]->X_CM();
  const OptimizationSummary s = local_bundle_adjustment(&map, kfs[3], cam);
  EXPECT_TRUE(s.converged);
  // Ceres' termination is kept, so that a solve that is not usable says why.
  EXPECT_TRUE(s.termination.rfind("CONVERGENCE: ", 0) == 0 ||
              s.termination.rfind("NO_CONVERGENCE: ", 0) == 0)
      << s.termination;
  EXPECT_LT(s.final_cost, 0.2 * s.initial_cost);
  // Keyframes 0 (the gauge) stays; 3 moves towards the truth.
  EXPECT_TRUE(kfs[0]->X_CM().isApprox(truth[0], 1e-12));
  EXPECT_LT((kfs[3]->X_CM().translation() - truth[3].translation()).norm(),
            (before.translation() - truth[3].translation()).norm());
  EXPECT_GT(s.inliers, 1100);
}

// Capped at one covisible keyframe, the local BA of keyframe 3 frees 3 and 0, and 0 is the
// gauge: keyframes 1 and 2 are held, bit for bit, and only 3 moves.
TEST(SlamOptimizerTest, LocalBundleAdjustmentCappedFreesOnlyTheBestCovisible) {
  const PinholeCamera cam = crop_camera();
  FourKeyframes scene;
  make_four_keyframes(cam, &scene);
  const std::vector<KeyFrame*>& kfs = scene.kfs;
  const Eigen::Isometry3d before1 = kfs[1]->X_CM(), before2 = kfs[2]->X_CM(),
                          before3 = kfs[3]->X_CM();
  ASSERT_EQ(kfs[3]->best_covisible(1), std::vector<long>{kfs[0]->id()});  // equal weights: by id
  const OptimizationSummary s =
      local_bundle_adjustment(&scene.map, kfs[3], cam, OptimizerConfig{}, 1);
  EXPECT_TRUE(s.converged);
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_TRUE(kfs[1]->X_CM().matrix() == before1.matrix());
  EXPECT_TRUE(kfs[2]->X_CM().matrix() == before2.matrix());
  // Keyframe 3 moves (where to depends on the held keyframe 2, itself 0.3 m off: not
  // necessarily towards the truth).
  EXPECT_FALSE(kfs[3]->X_CM().matrix() == before3.matrix());
  // Uncapped, keyframe 2 (perturbed) is freed and moves.
  FourKeyframes all;
  make_four_keyframes(cam, &all);
  local_bundle_adjustment(&all.map, all.kfs[3], cam);
  EXPECT_FALSE(all.kfs[2]->X_CM().matrix() == before2.matrix());
}

// Past OptimizerConfig::dense_schur_max_keyframes free keyframes the bundle adjustment solves
// with a sparse Cholesky (the global BA of a large map), CHOLMOD's or Eigen's: the same
// minimum as the dense one, and the same bits when run again.
TEST(SlamOptimizerTest, SparseAndDenseSchurBundleAdjustmentsAgree) {
  const PinholeCamera cam = crop_camera();
  FourKeyframes dense;
  make_four_keyframes(cam, &dense);
  const OptimizationSummary d = global_bundle_adjustment(&dense.map, cam, 10, OptimizerConfig{});
  ASSERT_TRUE(d.converged);
  EXPECT_FALSE(d.sparse);
  for (const auto solver : {OptimizerConfig::LargeSolver::kSuiteSparseSchur,
                            OptimizerConfig::LargeSolver::kEigenSparseSchur}) {
    SCOPED_TRACE(solver == OptimizerConfig::LargeSolver::kSuiteSparseSchur ? "CHOLMOD" : "Eigen");
    FourKeyframes sparse, again;
    make_four_keyframes(cam, &sparse);
    make_four_keyframes(cam, &again);
    OptimizerConfig sparse_config;
    sparse_config.dense_schur_max_keyframes = 2;  // 3 free keyframes: sparse
    sparse_config.large_solver = solver;
    const OptimizationSummary s = global_bundle_adjustment(&sparse.map, cam, 10, sparse_config);
    ASSERT_TRUE(s.converged);
    EXPECT_TRUE(s.sparse);
    EXPECT_EQ(s.observations, 1200);
    EXPECT_GT(s.iterations, 0);
    EXPECT_LT(s.final_cost, 0.2 * s.initial_cost);
    EXPECT_NEAR(d.initial_cost, s.initial_cost, 1e-12 * d.initial_cost);  // summed in another order
    EXPECT_NEAR(s.final_cost, d.final_cost, 1e-6 * d.final_cost);
    EXPECT_EQ(s.inliers, d.inliers);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_LT((sparse.kfs[k]->X_CM().translation() - dense.kfs[k]->X_CM().translation()).norm(),
                1e-6)
          << k;
    }
    const OptimizationSummary a = global_bundle_adjustment(&again.map, cam, 10, sparse_config);
    EXPECT_EQ(a.final_cost, s.final_cost);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(std::memcmp(again.kfs[k]->X_CM().matrix().data(),
                            sparse.kfs[k]->X_CM().matrix().data(), 16 * sizeof(double)),
                0)
          << k;
    }
  }
}

}  // namespace
}  // namespace skyobs::slam
