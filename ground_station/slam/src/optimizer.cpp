// SPDX-License-Identifier: MIT
#include "skyobs/slam/optimizer.hpp"

#include <map>
#include <memory>
#include <set>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

namespace skyobs::slam {

namespace {

// The reprojection of a fixed point: only the pose is free.
struct FixedPointError {
  FixedPointError(const ReprojectionError& e, const Eigen::Vector3d& p_M) : e_(e), p_M_(p_M) {}
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const T p[3] = {T(p_M_.x()), T(p_M_.y()), T(p_M_.z())};
    return e_(pose, p, r);
  }
  ReprojectionError e_;
  Eigen::Vector3d p_M_;
};

ceres::Solver::Options solver_options(int iterations, ceres::LinearSolverType type) {
  ceres::Solver::Options o;
  o.max_num_iterations = iterations;
  o.linear_solver_type = type;
  o.num_threads = 1;  // deterministic: one thread, whatever the machine
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

double squared_residual(const ReprojectionError& e, const double* pose, const double* p) {
  double r[2];
  e(pose, p, r);
  return r[0] * r[0] + r[1] * r[1];
}

}  // namespace

std::array<double, 6> to_params(const Eigen::Isometry3d& X_CM) {
  std::array<double, 6> p{};
  const Eigen::Matrix3d R = X_CM.linear();
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(R.data()), p.data());
  p[3] = X_CM.translation().x();
  p[4] = X_CM.translation().y();
  p[5] = X_CM.translation().z();
  return p;
}

Eigen::Isometry3d from_params(const double* params) {
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(params, ceres::ColumnMajorAdapter3x3(R.data()));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = Eigen::Vector3d(params[3], params[4], params[5]);
  return X;
}

OptimizationSummary optimize_pose(Frame* f, const PinholeCamera& cam, const OptimizerConfig& config) {
  OptimizationSummary s;
  std::vector<std::size_t> matched;
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (f->map_points[i] != nullptr && !f->map_points[i]->bad()) matched.push_back(i);
    else f->map_points[i] = nullptr;
  }
  if (matched.size() < 3) {
    s.outliers = static_cast<int>(matched.size());
    return s;
  }
  std::array<double, 6> pose = to_params(f->X_CM);
  std::vector<ReprojectionError> errors;
  errors.reserve(matched.size());
  for (const std::size_t i : matched) errors.emplace_back(f->pixel(i), std::sqrt(f->sigma2(i)), cam);
  for (const std::size_t i : matched) f->outliers[i] = false;
  // The cost functions and the loss are made once and lent to each round's problem (the
  // rounds used to allocate them anew, which showed in the profile of the tracking).
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  costs.reserve(matched.size());
  for (std::size_t k = 0; k < matched.size(); ++k) {
    costs.emplace_back(new ceres::AutoDiffCostFunction<FixedPointError, 2, 6>(
        new FixedPointError(errors[k], f->map_points[matched[k]]->p_M())));
  }
  ceres::HuberLoss huber(config.huber_delta);
  ceres::Problem::Options borrowed;
  borrowed.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  borrowed.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  for (int round = 0; round < config.pose_rounds; ++round) {
    ceres::Problem problem(borrowed);
    int used = 0;
    for (std::size_t k = 0; k < matched.size(); ++k) {
      if (f->outliers[matched[k]]) continue;
      ++used;
      ceres::LossFunction* loss = round + 1 < config.pose_rounds ? &huber : nullptr;
      problem.AddResidualBlock(costs[k].get(), loss, pose.data());
    }
    if (used < 3) break;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options(config.pose_iterations, ceres::DENSE_QR), &problem, &summary);
    if (round == 0) s.initial_cost = summary.initial_cost;
    s.final_cost = summary.final_cost;
    s.converged = summary.termination_type == ceres::CONVERGENCE ||
                  summary.termination_type == ceres::NO_CONVERGENCE;
    s.inliers = s.outliers = 0;
    for (std::size_t k = 0; k < matched.size(); ++k) {
      const Eigen::Vector3d& p = f->map_points[matched[k]]->p_M();
      const double e2 = squared_residual(errors[k], pose.data(), p.data());
      const Eigen::Vector3d p_C = from_params(pose.data()) * p;
      const bool out = e2 > config.chi2_outlier || p_C.z() <= 0.0;
      f->outliers[matched[k]] = out;
      (out ? s.outliers : s.inliers)++;
    }
    if (s.inliers < 10) break;
  }
  f->X_CM = from_params(pose.data());
  return s;
}

namespace {

OptimizationSummary bundle_adjust(Map* map, const std::set<long>& free_kfs, const std::set<long>& fixed_kfs,
                                  const std::vector<MapPoint*>& points, const PinholeCamera& cam,
                                  int iterations, const OptimizerConfig& config) {
  OptimizationSummary s;
  std::map<long, std::array<double, 6>> poses;
  for (const long id : free_kfs) poses[id] = to_params(map->keyframe(id)->X_CM());
  for (const long id : fixed_kfs) poses[id] = to_params(map->keyframe(id)->X_CM());
  std::vector<Eigen::Vector3d> p(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) p[k] = points[k]->p_M();

  struct Obs {
    std::size_t point;
    long kf;
    ReprojectionError error;
  };
  std::vector<Obs> obs;
  ceres::Problem problem;
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (const auto& [kf_id, i] : points[k]->observations()) {
      const auto it = poses.find(kf_id);
      if (it == poses.end()) continue;
      const KeyFrame* kf = map->keyframe(kf_id);
      ReprojectionError e(kf->frame().pixel(static_cast<std::size_t>(i)),
                          std::sqrt(kf->frame().sigma2(static_cast<std::size_t>(i))), cam);
      obs.push_back(Obs{k, kf_id, e});
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionError, 2, 6, 3>(new ReprojectionError(e)),
                               new ceres::HuberLoss(config.huber_delta), it->second.data(), p[k].data());
    }
  }
  if (obs.empty()) return s;
  for (const long id : fixed_kfs) problem.SetParameterBlockConstant(poses[id].data());
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(iterations, ceres::DENSE_SCHUR), &problem, &summary);
  s.initial_cost = summary.initial_cost;
  s.final_cost = summary.final_cost;
  s.converged = summary.IsSolutionUsable();
  if (!s.converged) return s;

  for (const long id : free_kfs) map->keyframe(id)->set_X_CM(from_params(poses[id].data()));
  for (std::size_t k = 0; k < points.size(); ++k) points[k]->set_p_M(p[k]);
  // Erase the outlier observations (ORB-SLAM does so after its second pass).
  for (const Obs& o : obs) {
    MapPoint* mp = points[o.point];
    if (mp->bad()) continue;
    const double e2 = squared_residual(o.error, poses[o.kf].data(), p[o.point].data());
    const Eigen::Vector3d p_C = map->keyframe(o.kf)->X_CM() * p[o.point];
    if (e2 > config.chi2_outlier || p_C.z() <= 0.0) {
      map->erase_observation(map->keyframe(o.kf), mp);
      ++s.outliers;
    } else {
      ++s.inliers;
    }
  }
  for (MapPoint* mp : points) map->update_point(mp);
  return s;
}

}  // namespace

OptimizationSummary local_bundle_adjustment(Map* map, KeyFrame* kf, const PinholeCamera& cam,
                                            const OptimizerConfig& config) {
  const long root = map->keyframes().begin()->first;
  std::set<long> local{kf->id()};
  for (const long id : kf->best_covisible(-1)) local.insert(id);
  std::vector<MapPoint*> points;
  const long pass = map->new_pass();
  for (const long id : local) {
    for (MapPoint* mp : map->keyframe(id)->frame().map_points) {
      if (mp != nullptr && !mp->bad() && mp->first_visit(pass)) points.push_back(mp);
    }
  }
  std::sort(points.begin(), points.end(), [](const MapPoint* a, const MapPoint* b) { return a->id() < b->id(); });
  std::set<long> fixed;
  for (const MapPoint* mp : points) {
    for (const auto& [id, i] : mp->observations()) {
      if (local.count(id) == 0) fixed.insert(id);
    }
  }
  if (local.erase(root) != 0) fixed.insert(root);
  if (local.empty()) return {};
  return bundle_adjust(map, local, fixed, points, cam, config.ba_iterations, config);
}

OptimizationSummary global_bundle_adjustment(Map* map, const PinholeCamera& cam, int iterations,
                                             const OptimizerConfig& config) {
  std::set<long> free_kfs, fixed;
  for (const auto& [id, kf] : map->keyframes()) free_kfs.insert(id);
  const long root = map->keyframes().begin()->first;
  free_kfs.erase(root);
  fixed.insert(root);
  return bundle_adjust(map, free_kfs, fixed, map->points(), cam, iterations, config);
}

}  // namespace skyobs::slam
