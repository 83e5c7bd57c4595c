// SPDX-License-Identifier: MIT
// Cost of the pose-only optimisation (optimize_pose), the tracking's largest stage late in a
// long flight (two calls per image; docs/results/slam_tuning.md): a nadir camera at 150 m
// over ground points, matches with 0.5 px of noise and a share of wrong ones, the start
// 0.3 m and 0.2 deg off (a motion model's typical miss). Prints ms per call (the fastest of
// three passes, one thread) per match count for each way of solving its rounds
// (OptimizerConfig::PoseSolver), with the rounds solved and the pose's error.
//   pose_bench [calls] [matches...]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "skyobs/slam/map.hpp"
#include "skyobs/slam/optimizer.hpp"
#include "skyobs/slam/pinhole_camera.hpp"
#include "skyobs/slam/stage_times.hpp"

namespace {

using namespace skyobs::slam;

struct Problem {
  Map map;  // owns the points
  Frame frame;
  Eigen::Isometry3d truth;
};

// n matches of ground points (relief +-2 m), outlier_share of them moved anywhere in the image.
void make_problem(Problem* p, const PinholeCamera& cam, int n, double outlier_share,
                  unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> any_u(0.0, 800.0), any_v(0.0, 600.0), coin(0.0, 1.0),
      h(-2.0, 2.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  X_CM.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_CM.translation() = Eigen::Vector3d(0.0, 0.0, 150.0);
  p->truth = X_CM;
  Frame& f = p->frame;
  f.width = 800;
  f.height = 600;
  f.level_scale = {1.0f, 1.2f, 1.44f, 1.728f};
  f.descriptors = cv::Mat(n, 32, CV_8UC1, cv::Scalar(0));
  std::vector<MapPoint*> points;
  const Eigen::Isometry3d X_MC = X_CM.inverse();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d uv0(any_u(rng), any_v(rng));
    // The ground point seen at uv0 (the ray from the camera to the plane z = relief).
    const Eigen::Vector3d ray_C((uv0.x() - cam.cx) / cam.fx, (uv0.y() - cam.cy) / cam.fy, 1.0);
    const Eigen::Vector3d ray_M = X_MC.linear() * ray_C;
    const double z = h(rng);
    const Eigen::Vector3d p_M =
        X_MC.translation() + ray_M * ((z - X_MC.translation().z()) / ray_M.z());
    Eigen::Vector2d uv = cam.project(X_CM * p_M) + Eigen::Vector2d(noise(rng), noise(rng));
    if (coin(rng) < outlier_share) uv = Eigen::Vector2d(any_u(rng), any_v(rng));
    const int level = static_cast<int>(rng() % 4);
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())),
                             31.0f, 0.0f, 1.0f, level);
    points.push_back(p->map.add_point(p_M, 0));
  }
  f.build_grid();  // clears the matches
  f.map_points = points;
  Eigen::Isometry3d start = X_CM;
  start.translation() += Eigen::Vector3d(0.2, -0.15, 0.15);
  start.linear() =
      Eigen::AngleAxisd(0.2 * M_PI / 180.0, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()) *
      start.linear();
  f.X_CM = start;
}

}  // namespace

int main(int argc, char** argv) {
  const int calls = argc > 1 ? std::atoi(argv[1]) : 200;
  std::vector<int> sizes;
  for (int a = 2; a < argc; ++a) sizes.push_back(std::atoi(argv[a]));
  if (sizes.empty()) sizes = {300, 600, 1200, 2000};
  if (calls < 1) {
    std::fprintf(stderr, "pose_bench: calls must be >= 1\n");
    return 2;
  }
  const PinholeCamera cam = PinholeCamera::from_hfov(800, 600, 61.0 * M_PI / 180.0);
  std::printf("%8s %12s %10s %8s %8s %12s\n", "matches", "solver", "ms/call", "rounds", "inliers",
              "error [m]");
  for (const int n : sizes) {
    Problem p;
    make_problem(&p, cam, n, 0.1, 7);
    const Frame start = p.frame;
    double tiny_ms = 0.0;
    for (const auto solver :
         {OptimizerConfig::PoseSolver::kTinySolver, OptimizerConfig::PoseSolver::kCeresSolve}) {
      OptimizerConfig config;
      config.pose_solver = solver;
      OptimizationSummary s;
      Eigen::Isometry3d result;
      double best = 1e300;
      for (int pass = 0; pass < 3; ++pass) {
        const double t0 = thread_cpu_seconds();
        for (int c = 0; c < calls; ++c) {
          Frame f = start;
          s = optimize_pose(&f, cam, config);
          result = f.X_CM;
        }
        best = std::min(best, 1e3 * (thread_cpu_seconds() - t0) / calls);
      }
      const bool tiny = solver == OptimizerConfig::PoseSolver::kTinySolver;
      if (tiny) tiny_ms = best;
      std::printf("%8d %12s %10.3f %8d %8d %12.4f", n, tiny ? "TinySolver" : "ceres::Solve", best,
                  s.rounds, s.inliers, (result.translation() - p.truth.translation()).norm());
      if (!tiny) std::printf("   (%.2fx the TinySolver's time)", best / tiny_ms);
      std::printf("\n");
    }
  }
  return 0;
}
