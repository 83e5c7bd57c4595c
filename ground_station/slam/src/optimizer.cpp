// SPDX-License-Identifier: MIT
#include "skyobs/slam/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <ceres/tiny_solver.h>
#include <dlfcn.h>

namespace skyobs::slam {

void limit_blas_to_one_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const char* name :
         {"openblas_set_num_threads", "mkl_set_num_threads", "bli_thread_set_num_threads"}) {
      if (void* f = dlsym(RTLD_DEFAULT, name)) reinterpret_cast<void (*)(int)>(f)(1);
    }
  });
}

namespace {

ceres::Solver::Options solver_options(int iterations, ceres::LinearSolverType type) {
  ceres::Solver::Options o;
  o.max_num_iterations = iterations;
  o.linear_solver_type = type;
  o.num_threads = 1;  // deterministic: one thread, whatever the machine
  o.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;  // see OptimizerConfig::large_solver
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

double squared_residual(const ReprojectionError& e, const double* pose, const double* p) {
  double r[2];
  evaluate_reprojection(e, pose, p, r, nullptr, nullptr);
  return r[0] * r[0] + r[1] * r[1];
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// The left Jacobian of SO(3) at the angle-axis vector w (see evaluate_reprojection). Below
// |w| = 1e-2 its coefficients come from their Taylor series: the closed forms lose digits
// to cancellation there ((a - sin a) / a^3 keeps ~1e-11 of relative error at 1e-2).
Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& w) {
  const double a2 = w.squaredNorm();
  double c1, c2;
  if (a2 < 1e-4) {
    c1 = 0.5 - a2 / 24.0 + a2 * a2 / 720.0;
    c2 = 1.0 / 6.0 - a2 / 120.0 + a2 * a2 / 5040.0;
  } else {
    const double a = std::sqrt(a2);
    c1 = (1.0 - std::cos(a)) / a2;
    c2 = (a - std::sin(a)) / (a2 * a);
  }
  const Eigen::Matrix3d W = skew(w);
  return Eigen::Matrix3d::Identity() + c1 * W + c2 * W * W;
}

// The reprojection given R(w) and, for the pose Jacobian, J_l(w).
void reproject(const ReprojectionError& e, const Eigen::Matrix3d& R, const Eigen::Matrix3d* J_l,
               const double* t, const double* p_M, double* r, double* J_pose, double* J_point) {
  const Eigen::Vector3d q = R * Eigen::Map<const Eigen::Vector3d>(p_M);  // R(w) p_M
  const Eigen::Vector3d p_C = q + Eigen::Vector3d(t[0], t[1], t[2]);
  const double inv_z = 1.0 / p_C.z();
  const double x = p_C.x() * inv_z, y = p_C.y() * inv_z;
  r[0] = (e.fx_ * x + e.cx_ - e.z_.x()) * e.inv_sigma_;
  r[1] = (e.fy_ * y + e.cy_ - e.z_.y()) * e.inv_sigma_;
  if (J_pose == nullptr && J_point == nullptr) return;
  const double sx = e.fx_ * e.inv_sigma_ * inv_z, sy = e.fy_ * e.inv_sigma_ * inv_z;
  Eigen::Matrix<double, 2, 3> D;  // dr/dp_C
  D << sx, 0.0, -sx * x, 0.0, sy, -sy * y;
  if (J_point != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> J(J_point);
    J = D * R;
  }
  if (J_pose != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> J(J_pose);
    J.leftCols<3>() = -D * skew(q) * *J_l;
    J.rightCols<3>() = D;
  }
}

Eigen::Matrix3d rotation_matrix(const double* w) {
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(w, ceres::ColumnMajorAdapter3x3(R.data()));
  return R;
}

// The reprojection at pose `pose`, R(w) and J_l(w) from the cache when it holds them for w.
void reproject_cached(const ReprojectionError& e, const PoseLinearisations* cache, int index,
                      const double* pose, const double* p_M, double* r, double* J_pose,
                      double* J_point) {
  const Eigen::Matrix3d* R = cache != nullptr ? cache->rotation(index, pose) : nullptr;
  const Eigen::Matrix3d* J_l =
      J_pose != nullptr && cache != nullptr ? cache->left_jacobian(index, pose) : nullptr;
  Eigen::Matrix3d R_own, J_own;
  if (R == nullptr) {
    R_own = rotation_matrix(pose);
    R = &R_own;
  }
  if (J_pose != nullptr && J_l == nullptr) {
    J_own = so3_left_jacobian(Eigen::Vector3d(pose[0], pose[1], pose[2]));
    J_l = &J_own;
  }
  reproject(e, *R, J_l, pose + 3, p_M, r, J_pose, J_point);
}

}  // namespace

void evaluate_reprojection(const ReprojectionError& e, const double* pose, const double* p_M,
                           double* r, double* J_pose, double* J_point) {
  reproject_cached(e, nullptr, -1, pose, p_M, r, J_pose, J_point);
}

int PoseLinearisations::add(const double* pose) {
  Entry e;
  e.pose = pose;
  entries_.push_back(e);
  return static_cast<int>(entries_.size()) - 1;
}

void PoseLinearisations::PrepareForEvaluation(bool evaluate_jacobians,
                                              bool /*new_evaluation_point*/) {
  for (Entry& e : entries_) {
    const bool same = matches(e, e.pose);
    if (!same) {
      std::copy(e.pose, e.pose + 3, e.w);
      e.R = rotation_matrix(e.pose);
      e.valid = true;
      e.has_jacobian = false;
    }
    if (evaluate_jacobians && !e.has_jacobian) {
      e.J_l = so3_left_jacobian(Eigen::Vector3d(e.w[0], e.w[1], e.w[2]));
      e.has_jacobian = true;
    }
  }
}

const Eigen::Matrix3d* PoseLinearisations::rotation(int k, const double* w) const {
  if (k < 0 || k >= static_cast<int>(entries_.size())) return nullptr;
  const Entry& e = entries_[static_cast<std::size_t>(k)];
  return matches(e, w) ? &e.R : nullptr;
}

const Eigen::Matrix3d* PoseLinearisations::left_jacobian(int k, const double* w) const {
  if (k < 0 || k >= static_cast<int>(entries_.size())) return nullptr;
  const Entry& e = entries_[static_cast<std::size_t>(k)];
  return matches(e, w) && e.has_jacobian ? &e.J_l : nullptr;
}

bool ReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  reproject_cached(e_, cache_, index_, parameters[0], parameters[1], residuals,
                   jacobians != nullptr ? jacobians[0] : nullptr,
                   jacobians != nullptr ? jacobians[1] : nullptr);
  return true;
}

bool PoseReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  reproject_cached(e_, cache_, index_, parameters[0], p_M_.data(), residuals,
                   jacobians != nullptr ? jacobians[0] : nullptr, nullptr);
  return true;
}

namespace {

// The pose-only problem for ceres::TinySolver: the reprojections of the active matches,
// stacked (2 residuals each), parameters [w t]. TinySolver is Ceres' dense Levenberg-Marquardt
// for small problems: no residual blocks, loss-function objects or program copies per solve.
// ceres::Solve spends more time on that machinery (residual-block evaluation, dense QR,
// problem building, allocations) than on the reprojections; pose_bench gives the figures
// (docs/results/slam_tuning.md).
//
// TinySolver has no loss functions; the robust loss goes into the residuals the way Ceres'
// own solver applies it (its Corrector): the model of each match is scaled by sqrt(rho'(s)),
// s = |r|^2 (exact for the Huber loss: its rho'' <= 0, where Ceres uses that scaling alone), so
// the gradient is sum rho' J^T r and the Gauss-Newton matrix sum rho' J^T J. TinySolver takes
// the cost from the residuals too (1/2 sum rho' s, not 1/2 sum rho(s)): one more residual,
// of zero Jacobian, c = sqrt(sum rho(s) - rho'(s) s), brings the cost to the true one (rho(s)
// >= rho'(s) s for the Huber loss, equal in its quadratic zone), so that the steps are
// accepted or refused on it. (Folding the loss into r' = sqrt(rho(s)/s) r instead, whose
// squared norm is rho(s), is slow from a poor prediction: Gauss-Newton on a square-root
// residual doubles its steps, and 10 iterations end far above the cost Ceres reaches, losing
// the track; optimizer_test's PoseOptimisationTinySolverAgreesWithCeresSolve fails it from
// 15 m off.)
class PoseOnlyProblem {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 6 };

  PoseOnlyProblem(const std::vector<ReprojectionError>& errors,
                  const std::vector<const Eigen::Vector3d*>& points)
      : errors_(errors), points_(points) {}
  /// The matches in the next solves and the loss (null: none).
  void set_active(std::vector<int> active, const ceres::LossFunction* loss) {
    active_ = std::move(active);
    loss_ = loss;
  }
  int NumResiduals() const { return 2 * static_cast<int>(active_.size()) + 1; }

  // jacobian: NumResiduals() x 6, column-major (TinySolver's layout), or null.
  bool operator()(const double* pose, double* residuals, double* jacobian) const {
    const Eigen::Matrix3d R = rotation_matrix(pose);
    Eigen::Matrix3d J_l;
    if (jacobian != nullptr) J_l = so3_left_jacobian(Eigen::Vector3d(pose[0], pose[1], pose[2]));
    const int m = NumResiduals();
    Eigen::Matrix<double, 2, 6, Eigen::RowMajor> J;
    double missing = 0.0;  // sum of rho(s) - rho'(s) s
    for (std::size_t a = 0; a < active_.size(); ++a) {
      const std::size_t k = static_cast<std::size_t>(active_[a]);
      double r[2];
      reproject(errors_[k], R, jacobian != nullptr ? &J_l : nullptr, pose + 3, points_[k]->data(),
                r, jacobian != nullptr ? J.data() : nullptr, nullptr);
      double scale = 1.0;
      if (loss_ != nullptr) {
        const double s = r[0] * r[0] + r[1] * r[1];
        double rho[3];
        loss_->Evaluate(s, rho);
        if (rho[1] != 1.0) {  // outside the quadratic zone
          scale = std::sqrt(rho[1]);
          missing += rho[0] - rho[1] * s;
        }
      }
      const int row = static_cast<int>(2 * a);
      residuals[row] = scale * r[0];
      residuals[row + 1] = scale * r[1];
      if (jacobian != nullptr) {
        for (int c = 0; c < 6; ++c) {
          jacobian[c * m + row] = scale * J(0, c);
          jacobian[c * m + row + 1] = scale * J(1, c);
        }
      }
    }
    residuals[m - 1] = std::sqrt(std::max(0.0, missing));
    if (jacobian != nullptr) {
      for (int c = 0; c < 6; ++c) jacobian[c * m + m - 1] = 0.0;
    }
    return true;
  }

 private:
  const std::vector<ReprojectionError>& errors_;
  const std::vector<const Eigen::Vector3d*>& points_;
  std::vector<int> active_;
  const ceres::LossFunction* loss_ = nullptr;
};

// What one round of the pose optimisation reports.
struct RoundResult {
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool ok = false;
};

// A round solved by TinySolver (OptimizerConfig::PoseSolver::kTinySolver).
class TinyRounds {
 public:
  TinyRounds(const std::vector<ReprojectionError>& errors,
             const std::vector<const Eigen::Vector3d*>& points, const OptimizerConfig& config)
      : problem_(errors, points), huber_(config.huber_delta) {
    // TinySolver counts its first evaluation as an iteration: pose_iterations steps need one more.
    solver_.options.max_num_iterations = config.pose_iterations + 1;
  }
  RoundResult solve(const std::vector<char>& on, bool robust, Eigen::Matrix<double, 6, 1>* pose) {
    std::vector<int> active;
    for (std::size_t k = 0; k < on.size(); ++k) {
      if (on[k] != 0) active.push_back(static_cast<int>(k));
    }
    problem_.set_active(std::move(active), robust ? &huber_ : nullptr);
    const auto& summary = solver_.Solve(problem_, pose);
    return {summary.initial_cost, summary.final_cost, summary.iterations,
            std::isfinite(summary.final_cost) && pose->allFinite()};
  }

 private:
  PoseOnlyProblem problem_;
  ceres::HuberLoss huber_;
  ceres::TinySolver<PoseOnlyProblem> solver_;
};

// A pose-only reprojection that the optimisation can switch off (outliers): then its residual
// and Jacobian are zero and it adds nothing to the cost or to the normal equations.
class SwitchedPoseCost final : public ceres::SizedCostFunction<2, 6> {
 public:
  SwitchedPoseCost(const ReprojectionError& e, const Eigen::Vector3d& p_M,
                   const PoseLinearisations* cache, const char* on)
      : cost_(e, p_M, cache, 0), on_(on) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (*on_ != 0) return cost_.Evaluate(parameters, residuals, jacobians);
    residuals[0] = residuals[1] = 0.0;
    if (jacobians != nullptr && jacobians[0] != nullptr)
      std::fill(jacobians[0], jacobians[0] + 12, 0.0);
    return true;
  }

 private:
  PoseReprojectionCost cost_;
  const char* on_;
};

// A round solved by ceres::Solve (OptimizerConfig::PoseSolver::kCeresSolve): one problem for
// every round; a match flagged an outlier stays in it, switched off (zero residual, zero
// Jacobian), and the last round swaps the Huber loss for none. (Building a problem per round,
// ORB-SLAM's g2o way, would spend its time in AddResidualBlock.)
class CeresRounds {
 public:
  CeresRounds(const std::vector<ReprojectionError>& errors,
              const std::vector<const Eigen::Vector3d*>& points, const OptimizerConfig& config,
              double* pose)
      : on_(errors.size(), 1),
        loss_(new ceres::HuberLoss(config.huber_delta), ceres::TAKE_OWNERSHIP),
        problem_(problem_options(&cache_)),
        iterations_(config.pose_iterations) {
    cache_.add(pose);
    for (std::size_t k = 0; k < errors.size(); ++k) {
      problem_.AddResidualBlock(new SwitchedPoseCost(errors[k], *points[k], &cache_, &on_[k]),
                                &loss_, pose);
    }
  }
  RoundResult solve(const std::vector<char>& on, bool robust, Eigen::Matrix<double, 6, 1>* pose) {
    on_ = on;
    if (!robust) loss_.Reset(nullptr, ceres::TAKE_OWNERSHIP);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options(iterations_, ceres::DENSE_QR), &problem_, &summary);
    return {summary.initial_cost, summary.final_cost, static_cast<int>(summary.iterations.size()),
            (summary.termination_type == ceres::CONVERGENCE ||
             summary.termination_type == ceres::NO_CONVERGENCE) &&
                pose->allFinite()};
  }

 private:
  static ceres::Problem::Options problem_options(PoseLinearisations* cache) {
    ceres::Problem::Options options;
    options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    options.evaluation_callback = cache;
    return options;
  }
  std::vector<char> on_;
  PoseLinearisations cache_;
  ceres::LossFunctionWrapper loss_;
  ceres::Problem problem_;
  int iterations_;
};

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

OptimizationSummary optimize_pose(Frame* f, const PinholeCamera& cam,
                                  const OptimizerConfig& config) {
  OptimizationSummary s;
  std::vector<std::size_t> matched;
  for (std::size_t i = 0; i < f->size(); ++i) {
    if (f->map_points[i] != nullptr && !f->map_points[i]->bad())
      matched.push_back(i);
    else
      f->map_points[i] = nullptr;
  }
  if (matched.size() < 3) {
    s.outliers = static_cast<int>(matched.size());
    return s;
  }
  std::vector<ReprojectionError> errors;
  std::vector<const Eigen::Vector3d*> points;
  errors.reserve(matched.size());
  points.reserve(matched.size());
  for (const std::size_t i : matched) {
    errors.emplace_back(f->pixel(i), std::sqrt(f->sigma2(i)), cam);
    points.push_back(&f->map_points[i]->p_M());
    f->outliers[i] = false;
  }
  const std::array<double, 6> start = to_params(f->X_CM);
  Eigen::Matrix<double, 6, 1> pose = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(start.data());
  std::optional<TinyRounds> tiny;
  std::optional<CeresRounds> ceres_rounds;
  if (config.pose_solver == OptimizerConfig::PoseSolver::kTinySolver)
    tiny.emplace(errors, points, config);
  else
    ceres_rounds.emplace(errors, points, config, pose.data());
  const double huber2 = config.huber_delta * config.huber_delta;
  std::vector<char> on(matched.size(), 1);
  for (int round = 0; round < config.pose_rounds; ++round) {
    // The matches flagged outliers by the last round sit this one out (and may come back);
    // the last round runs without the robust loss.
    int used = 0;
    for (std::size_t k = 0; k < matched.size(); ++k) {
      on[k] = f->outliers[matched[k]] ? 0 : 1;
      used += on[k];
    }
    if (used < 3) break;
    const bool robust = round + 1 < config.pose_rounds;
    const RoundResult solved =
        tiny ? tiny->solve(on, robust, &pose) : ceres_rounds->solve(on, robust, &pose);
    ++s.rounds;
    if (round == 0) s.initial_cost = solved.initial_cost;
    s.final_cost = solved.final_cost;
    s.iterations = solved.iterations;
    s.converged = solved.ok;
    if (!pose.allFinite()) break;
    s.inliers = s.outliers = 0;
    bool same_set = true;   // the next round would switch on exactly these residuals
    bool quadratic = true;  // every one of them inside Huber's quadratic zone
    const Eigen::Matrix3d R = rotation_matrix(pose.data());
    for (std::size_t k = 0; k < matched.size(); ++k) {
      const Eigen::Vector3d& p = *points[k];
      double r[2];
      reproject(errors[k], R, nullptr, pose.data() + 3, p.data(), r, nullptr, nullptr);
      const double e2 = r[0] * r[0] + r[1] * r[1];
      const bool out = e2 > config.chi2_outlier || (R * p).z() + pose[5] <= 0.0;
      f->outliers[matched[k]] = out;
      (out ? s.outliers : s.inliers)++;
      same_set = same_set && out == (on[k] == 0);
      quadratic = quadratic && (out || e2 <= huber2);
    }
    if (s.inliers < 10) break;
    // The rounds that remain would start at a minimum of their own cost: same residuals, and
    // with or without the Huber loss the same function around this point (every residual in
    // the loss' quadratic zone, where rho(s) = s). They cannot move the pose; ORB-SLAM runs
    // them anyway.
    if (config.pose_stop_when_settled && same_set && quadratic) break;
  }
  if (pose.allFinite()) f->X_CM = from_params(pose.data());
  return s;
}

namespace {

// Stops Ceres when *cancel is set (GlobalBundleAdjustmentJob::cancel).
class CancelCallback final : public ceres::IterationCallback {
 public:
  explicit CancelCallback(const std::atomic<bool>* cancel) : cancel_(cancel) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return cancel_->load() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* cancel_;
};

OptimizationSummary bundle_adjust(Map* map, const std::set<long>& free_kfs,
                                  const std::set<long>& fixed_kfs,
                                  const std::vector<MapPoint*>& points, const PinholeCamera& cam,
                                  int iterations, const OptimizerConfig& config) {
  BundleProblem problem = make_bundle_problem(*map, free_kfs, fixed_kfs, points, cam);
  std::vector<bool> outlier;
  OptimizationSummary s = solve_bundle_problem(&problem, iterations, config, &outlier);
  if (!s.converged) return s;
  for (std::size_t k = 0; k < problem.keyframes.size(); ++k) {
    if (!problem.fixed[k])
      map->keyframe(problem.keyframes[k])->set_X_CM(from_params(problem.poses[k].data()));
  }
  for (std::size_t k = 0; k < points.size(); ++k) points[k]->set_p_M(problem.p_M[k]);
  // Erase the outlier observations (ORB-SLAM does so after its second pass).
  for (std::size_t k = 0; k < problem.observations.size(); ++k) {
    const BundleProblem::Observation& o = problem.observations[k];
    MapPoint* mp = points[o.point];
    if (mp->bad()) continue;
    if (outlier[k]) {
      map->erase_observation(map->keyframe(problem.keyframes[o.keyframe]), mp);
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
                                            const OptimizerConfig& config, int max_covisible) {
  const long root = map->keyframes().begin()->first;
  std::set<long> local{kf->id()};
  for (const long id : kf->best_covisible(max_covisible > 0 ? max_covisible : -1)) local.insert(id);
  std::vector<MapPoint*> points;
  const long pass = map->new_pass();
  for (const long id : local) {
    for (MapPoint* mp : map->keyframe(id)->frame().map_points) {
      if (mp != nullptr && !mp->bad() && mp->first_visit(pass)) points.push_back(mp);
    }
  }
  std::sort(points.begin(), points.end(),
            [](const MapPoint* a, const MapPoint* b) { return a->id() < b->id(); });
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

namespace {

// A global BA frees every keyframe but the first (the gauge), which it holds.
void global_keyframes(const Map& map, std::set<long>* free_kfs, std::set<long>* fixed) {
  for (const auto& [id, kf] : map.keyframes()) free_kfs->insert(id);
  if (free_kfs->empty()) return;
  fixed->insert(*free_kfs->begin());
  free_kfs->erase(free_kfs->begin());
}

}  // namespace

OptimizationSummary global_bundle_adjustment(Map* map, const PinholeCamera& cam, int iterations,
                                             const OptimizerConfig& config) {
  std::set<long> free_kfs, fixed;
  global_keyframes(*map, &free_kfs, &fixed);
  return bundle_adjust(map, free_kfs, fixed, map->points(), cam, iterations, config);
}

BundleProblem make_global_bundle_problem(const Map& map, const PinholeCamera& cam) {
  std::set<long> free_kfs, fixed;
  global_keyframes(map, &free_kfs, &fixed);
  return make_bundle_problem(map, free_kfs, fixed, map.points(), cam);
}

BundleProblem make_bundle_problem(const Map& map, const std::set<long>& free_kfs,
                                  const std::set<long>& fixed_kfs,
                                  const std::vector<MapPoint*>& points, const PinholeCamera& cam) {
  BundleProblem b;
  std::set<long> ids(free_kfs);
  ids.insert(fixed_kfs.begin(), fixed_kfs.end());
  std::map<long, std::size_t> index;
  for (const long id : ids) {
    index[id] = b.keyframes.size();
    b.keyframes.push_back(id);
    b.poses.push_back(to_params(map.keyframe(id)->X_CM()));
    const bool fixed = free_kfs.count(id) == 0;
    b.fixed.push_back(fixed);
    b.free_keyframes += fixed ? 0 : 1;
  }
  b.points.reserve(points.size());
  b.p_M.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    b.points.push_back(points[k]->id());
    b.p_M.push_back(points[k]->p_M());
    for (const auto& [kf_id, i] : points[k]->observations()) {
      const auto it = index.find(kf_id);
      if (it == index.end()) continue;
      const Frame& f = map.keyframe(kf_id)->frame();
      const ReprojectionError e(f.pixel(static_cast<std::size_t>(i)),
                                std::sqrt(f.sigma2(static_cast<std::size_t>(i))), cam);
      b.observations.push_back(BundleProblem::Observation{k, it->second, i, e});
    }
  }
  return b;
}

OptimizationSummary solve_bundle_problem(BundleProblem* b, int iterations,
                                         const OptimizerConfig& config, std::vector<bool>* outlier,
                                         const std::atomic<bool>* cancel) {
  OptimizationSummary s;
  outlier->assign(b->observations.size(), false);
  if (b->observations.empty()) return s;
  ceres::HuberLoss huber(config.huber_delta);  // one loss lent to every residual
  // The parameters sit in one array each (poses in id order, points in their order): the
  // explicit ordering below lists its groups by address, which then follows those orders
  // rather than the heap's.
  PoseLinearisations cache;
  for (const auto& pose : b->poses) cache.add(pose.data());
  // The cost functions live here, in a few large blocks, rather than one heap object per
  // observation that the problem deletes (freeing them is a visible share of a large BA's CPU).
  std::deque<ReprojectionCost> costs;
  ceres::Problem::Options options;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.evaluation_callback = &cache;
  ceres::Problem problem(options);
  for (const BundleProblem::Observation& o : b->observations) {
    costs.emplace_back(o.error, &cache, static_cast<int>(o.keyframe));
    problem.AddResidualBlock(&costs.back(), &huber, b->poses[o.keyframe].data(),
                             b->p_M[o.point].data());
  }
  for (std::size_t k = 0; k < b->keyframes.size(); ++k) {
    if (b->fixed[k] && problem.HasParameterBlock(b->poses[k].data()))
      problem.SetParameterBlockConstant(b->poses[k].data());
  }
  const bool dense = b->free_keyframes <= config.dense_schur_max_keyframes;
  s.sparse = !dense;
  ceres::Solver::Options solver = solver_options(iterations, ceres::DENSE_SCHUR);
  if (!dense) {
    // The Schur elimination's groups given (points first, then the poses) rather than found
    // by Ceres' independent-set search over the whole problem, a large share of a big BA's
    // preprocessing (global_ba_bench). Local BAs keep Ceres' own ordering (and their bits).
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (Eigen::Vector3d& q : b->p_M) {
      if (problem.HasParameterBlock(q.data())) ordering->AddElementToGroup(q.data(), 0);
    }
    for (auto& pose : b->poses) {
      if (problem.HasParameterBlock(pose.data())) ordering->AddElementToGroup(pose.data(), 1);
    }
    solver.linear_solver_ordering = ordering;
    switch (config.large_solver) {
      case OptimizerConfig::LargeSolver::kEigenSparseSchur:
        solver.linear_solver_type = ceres::SPARSE_SCHUR;
        break;
      case OptimizerConfig::LargeSolver::kSuiteSparseSchur:
        solver.linear_solver_type = ceres::SPARSE_SCHUR;
        solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
        limit_blas_to_one_thread();
        break;
      case OptimizerConfig::LargeSolver::kIterativeSchur:
        solver.linear_solver_type = ceres::ITERATIVE_SCHUR;
        solver.preconditioner_type = ceres::SCHUR_JACOBI;
        break;
    }
  }
  CancelCallback stop(cancel);
  if (cancel != nullptr) solver.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  s.iterations = static_cast<int>(summary.iterations.size()) - 1;
  s.observations = static_cast<int>(b->observations.size());
  s.jacobian_s = summary.jacobian_evaluation_time_in_seconds;
  s.linear_solver_s = summary.linear_solver_time_in_seconds;
  s.total_s = summary.total_time_in_seconds;
  s.initial_cost = summary.initial_cost;
  s.final_cost = summary.final_cost;
  s.converged = summary.IsSolutionUsable();  // not after a cancel (USER_FAILURE)
  s.termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " +
                  summary.message;
  if (!s.converged) return s;
  for (std::size_t k = 0; k < b->observations.size(); ++k) {
    const BundleProblem::Observation& o = b->observations[k];
    const double* pose = b->poses[o.keyframe].data();
    const double e2 = squared_residual(o.error, pose, b->p_M[o.point].data());
    const Eigen::Vector3d p_C = from_params(pose) * b->p_M[o.point];
    (*outlier)[k] = e2 > config.chi2_outlier || p_C.z() <= 0.0;
  }
  return s;
}

}  // namespace skyobs::slam
