// SPDX-License-Identifier: MIT
// The global bundle adjustment after a loop closure on a map of a whole mission's size
// (thousands of keyframes: minutes of CPU, during which a BA in the loop's step tracks
// nothing), on a synthetic map built like the crop missions' ones: nadir keyframes at 150 m
// along boustrophedon legs, the 800x600 camera of 61 deg, about 1200 points seen per keyframe,
// pixels with 0.7 px of noise and 1 % of outliers, the poses off by a drift that grows
// along each leg and the points by 0.3 m. Prints, for each solver of the reduced camera
// system (OptimizerConfig::LargeSolver), the CPU seconds, Ceres' split and the cost and
// pose error reached.
//   global_ba_bench [legs] [keyframes_per_leg] [iterations] [solver...]  (all three by default)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "skyobs/slam/geometry.hpp"
#include "skyobs/slam/map.hpp"
#include "skyobs/slam/optimizer.hpp"
#include "skyobs/slam/trajectory_error.hpp"

namespace {

using namespace skyobs::slam;

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr double kAltitude = 150.0;     // [m]
constexpr double kKeyframeStep = 30.0;  // [m] along a leg
constexpr double kLegSpacing = 90.0;    // [m] (the footprint is 132.5 m across: 32 % side overlap)
constexpr double kDensity = 0.0513;     // [points / m^2]: 1200 in a 176.7 x 132.5 m footprint
constexpr double kCell = 20.0;          // [m] of the point grid

struct Scene {
  Map map;
  std::vector<Eigen::Isometry3d> truth;  // X_CM per keyframe
};

// Nadir camera over centre c: camera x along the map's x, camera z down.
Eigen::Isometry3d nadir(const Eigen::Vector3d& c) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return make_isometry(R, -(R * c));
}

void build(int legs, int per_leg, const PinholeCamera& cam, Scene* scene) {
  std::mt19937 rng(2026);
  std::normal_distribution<double> pixel_noise(0.0, 0.7), point_noise(0.0, 0.3), step(0.0, 0.05),
      tilt(0.0, 5e-4);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double length = kKeyframeStep * (per_leg - 1);
  // Points over the legs' footprints, on a ground within +-2 m.
  const double x0 = -100.0, x1 = length + 100.0, y0 = -80.0, y1 = kLegSpacing * (legs - 1) + 80.0;
  const auto n_points = static_cast<std::size_t>(kDensity * (x1 - x0) * (y1 - y0));
  std::vector<Eigen::Vector3d> p_true(n_points);
  std::unordered_map<long, std::vector<std::size_t>> grid;
  const auto cell = [](double x, double y) {
    return static_cast<long>(std::floor(x / kCell)) * 100000L +
           static_cast<long>(std::floor(y / kCell));
  };
  for (std::size_t i = 0; i < n_points; ++i) {
    p_true[i] = {x0 + (x1 - x0) * unit(rng), y0 + (y1 - y0) * unit(rng), -2.0 + 4.0 * unit(rng)};
    grid[cell(p_true[i].x(), p_true[i].y())].push_back(i);
  }
  std::vector<MapPoint*> points(n_points, nullptr);
  std::vector<std::vector<std::pair<KeyFrame*, int>>> seen(n_points);
  long id = 0;
  for (int leg = 0; leg < legs; ++leg) {
    Eigen::Vector3d drift = Eigen::Vector3d::Zero();
    for (int k = 0; k < per_leg; ++k, ++id) {
      const double along = kKeyframeStep * (leg % 2 == 0 ? k : per_leg - 1 - k);
      const Eigen::Isometry3d X_CM = nadir(Eigen::Vector3d(along, kLegSpacing * leg, kAltitude));
      scene->truth.push_back(X_CM);
      Frame f;
      f.id = id;
      f.width = 800;
      f.height = 600;
      f.level_scale = {1.0f, 1.2f, 1.44f};
      std::vector<std::size_t> visible;
      const Eigen::Vector3d c(along, kLegSpacing * leg, 0.0);
      for (double x = c.x() - 100.0; x <= c.x() + 100.0; x += kCell) {
        for (double y = c.y() - 80.0; y <= c.y() + 80.0; y += kCell) {
          const auto it = grid.find(cell(x, y));
          if (it == grid.end()) continue;
          for (const std::size_t i : it->second) {
            const Eigen::Vector2d uv = cam.project(X_CM * p_true[i]);
            if (uv.x() >= 5.0 && uv.x() < 795.0 && uv.y() >= 5.0 && uv.y() < 595.0)
              visible.push_back(i);
          }
        }
      }
      for (const std::size_t i : visible) {
        Eigen::Vector2d uv = cam.project(X_CM * p_true[i]);
        uv += unit(rng) < 0.01 ? Eigen::Vector2d(40.0 * (unit(rng) - 0.5), 40.0 * (unit(rng) - 0.5))
                               : Eigen::Vector2d(pixel_noise(rng), pixel_noise(rng));
        f.keypoints.emplace_back(
            cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())), 31.0f, 0.0f, 1.0f,
            static_cast<int>(i % 3));
      }
      f.descriptors = cv::Mat(static_cast<int>(visible.size()), 32, CV_8UC1, cv::Scalar(0));
      f.build_grid();
      // The estimate: the drift of a leg grows as a random walk from its start.
      drift += Eigen::Vector3d(step(rng), step(rng), step(rng));
      f.X_CM = X_CM;
      if (id != 0) {
        f.X_CM.translation() += drift;
        f.X_CM.linear() = (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                           Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()))
                              .toRotationMatrix() *
                          f.X_CM.linear();
      }
      KeyFrame* kf = scene->map.add_keyframe(f);
      for (std::size_t j = 0; j < visible.size(); ++j)
        seen[visible[j]].emplace_back(kf, static_cast<int>(j));
    }
  }
  for (std::size_t i = 0; i < n_points; ++i) {
    if (seen[i].size() < 2) continue;
    const Eigen::Vector3d p =
        p_true[i] + Eigen::Vector3d(point_noise(rng), point_noise(rng), point_noise(rng));
    MapPoint* mp = scene->map.add_point(p, seen[i].front().first->id());
    for (const auto& [kf, j] : seen[i]) scene->map.add_observation(kf, j, mp);
  }
}

// ATE of the keyframe centres after a Sim(3) alignment to the truth [m].
double ate(const Scene& scene) {
  std::vector<Eigen::Vector3d> p_M, p_W;
  for (const auto& [id, kf] : scene.map.keyframes()) {
    p_M.push_back(kf->X_CM().inverse().translation());
    p_W.push_back(scene.truth[static_cast<std::size_t>(id)].inverse().translation());
  }
  return absolute_trajectory_error(p_M, p_W).ate_rmse;
}

}  // namespace

int main(int argc, char** argv) {
  const int legs = argc > 1 ? std::atoi(argv[1]) : 37;
  const int per_leg = argc > 2 ? std::atoi(argv[2]) : 100;
  const int iterations = argc > 3 ? std::atoi(argv[3]) : 10;
  if (legs < 1 || per_leg < 2 || iterations < 1) {
    std::fprintf(stderr,
                 "usage: global_ba_bench [legs >= 1] [keyframes_per_leg >= 2] [iterations >= 1]\n");
    return 2;
  }
  const PinholeCamera cam = PinholeCamera::from_hfov(800, 600, 61.0 * M_PI / 180.0);
  struct Variant {
    const char* name;
    OptimizerConfig::LargeSolver solver;
  };
  const Variant variants[] = {
      {"eigen_sparse_schur", OptimizerConfig::LargeSolver::kEigenSparseSchur},
      {"suitesparse_schur", OptimizerConfig::LargeSolver::kSuiteSparseSchur},
      {"iterative_schur", OptimizerConfig::LargeSolver::kIterativeSchur}};
  for (const Variant& v : variants) {
    bool wanted = argc <= 4;
    for (int a = 4; a < argc; ++a) wanted = wanted || std::string(argv[a]) == v.name;
    if (!wanted) continue;
    Scene scene;
    const double t0 = cpu_seconds();
    build(legs, per_leg, cam, &scene);
    const double t1 = cpu_seconds();
    const double before = ate(scene);
    OptimizerConfig config;
    config.large_solver = v.solver;
    const OptimizationSummary s = global_bundle_adjustment(&scene.map, cam, iterations, config);
    const double t2 = cpu_seconds();
    std::printf(
        "%-19s %ld keyframes, %zu points, %d observations (built in %.2f CPU s): %d iterations in "
        "%.2f CPU s "
        "(Ceres: jacobians %.2f s, linear solver %.2f s, total %.2f s wall); cost %.4g -> %.4g; "
        "keyframe "
        "ATE %.3f -> %.3f m; sparse %d\n",
        v.name, static_cast<long>(scene.map.num_keyframes()), scene.map.num_points(),
        s.observations, t1 - t0, s.iterations, t2 - t1, s.jacobian_s, s.linear_solver_s, s.total_s,
        s.initial_cost, s.final_cost, before, ate(scene), s.sparse ? 1 : 0);
    std::fflush(stdout);
    if (!s.converged) {
      std::fprintf(stderr, "global_ba_bench: %s gave no usable solution\n", v.name);
      return 1;
    }
  }
  return 0;
}
