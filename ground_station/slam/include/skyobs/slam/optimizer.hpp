// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <atomic>
#include <set>
#include <string>
#include <vector>

#include <ceres/evaluation_callback.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skyobs/slam/frame.hpp"
#include "skyobs/slam/map.hpp"
#include "skyobs/slam/pinhole_camera.hpp"

namespace skyobs::slam {

/// Reprojection residual of a map point p_M in a camera of pose X_CM = (R(w), t), w the
/// angle-axis vector:
///   r = (pi(R(w) p_M + t) - z) / sigma,  pi(p) = (fx p_x / p_z + cx, fy p_y / p_z + cy)
/// z the keypoint [px], sigma its standard deviation [px] (the scale of its level). The
/// optimisations use its analytic Jacobians (ReprojectionCost, PoseReprojectionCost below); the
/// templated functor stays for the residual checks and for the tests, which compare the
/// analytic Jacobians with central differences and with Ceres' automatic ones.
struct ReprojectionError {
  ReprojectionError(const Eigen::Vector2d& z, double sigma, const PinholeCamera& cam)
      : z_(z), inv_sigma_(1.0 / sigma), fx_(cam.fx), fy_(cam.fy), cx_(cam.cx), cy_(cam.cy) {}

  template <typename T>
  bool operator()(const T* pose, const T* p_M, T* r) const {
    T p[3];
    ceres::AngleAxisRotatePoint(pose, p_M, p);
    p[0] += pose[3];
    p[1] += pose[4];
    p[2] += pose[5];
    r[0] = (T(fx_) * p[0] / p[2] + T(cx_) - T(z_.x())) * T(inv_sigma_);
    r[1] = (T(fy_) * p[1] / p[2] + T(cy_) - T(z_.y())) * T(inv_sigma_);
    return true;
  }

  Eigen::Vector2d z_;
  double inv_sigma_, fx_, fy_, cx_, cy_;
};

/// Value and analytic Jacobians of ReprojectionError, in Ceres' row-major layout:
///   J_pose (2x6) = dr/dp_C [-[p_C - t]x J_l(w) | I],  J_point (2x3) = dr/dp_C R(w),
///   dr/dp_C = (1/sigma) [fx/z 0 -fx x/z^2; 0 fy/z -fy y/z^2],
/// J_l(w) = I + (1 - cos a)/a^2 [w]x + (a - sin a)/a^3 [w]x^2 (a = |w|) the left Jacobian of
/// SO(3): R(w + dw) = exp([J_l(w) dw]x) R(w) to first order. Either Jacobian may be null.
/// Written out because automatic differentiation spends much of the pose optimisation's time
/// in dual numbers (docs/results/slam_tuning.md).
void evaluate_reprojection(const ReprojectionError& e, const double* pose, const double* p_M,
                           double* r, double* J_pose, double* J_point);

/// The rotation R(w) and left Jacobian J_l(w) of pose blocks [w t], computed once per
/// evaluation point for all the reprojections of a pose (a keyframe has hundreds) instead of
/// once in each: Ceres calls PrepareForEvaluation before it evaluates the cost functions at a
/// new point (pass it as Problem::Options::evaluation_callback). A cost function uses an entry
/// only if it was computed from the very w it is given, else computes its own: the cache
/// cannot change a result, only skip the work.
class PoseLinearisations final : public ceres::EvaluationCallback {
 public:
  /// Registers a pose block (kept by pointer: it must outlive the solves); returns its index.
  int add(const double* pose);
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;
  /// R(w) of pose k if computed from w, else null; likewise J_l(w) (null also when Ceres asked
  /// for residuals only).
  const Eigen::Matrix3d* rotation(int k, const double* w) const;
  const Eigen::Matrix3d* left_jacobian(int k, const double* w) const;

 private:
  struct Entry {
    const double* pose = nullptr;
    double w[3] = {0.0, 0.0, 0.0};
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity(), J_l = Eigen::Matrix3d::Identity();
    bool valid = false, has_jacobian = false;
  };
  bool matches(const Entry& e, const double* w) const {
    return e.valid && e.w[0] == w[0] && e.w[1] == w[1] && e.w[2] == w[2];
  }
  std::vector<Entry> entries_;
};

/// ReprojectionError with analytic Jacobians, pose [w t] and point p_M free; with `cache`, the
/// rotation of the pose comes from entry `index` of it.
class ReprojectionCost final : public ceres::SizedCostFunction<2, 6, 3> {
 public:
  explicit ReprojectionCost(const ReprojectionError& e, const PoseLinearisations* cache = nullptr,
                            int index = -1)
      : e_(e), cache_(cache), index_(index) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  ReprojectionError e_;
  const PoseLinearisations* cache_;
  int index_;
};

/// ReprojectionError of a fixed point p_M, pose [w t] free (a pose-only problem for
/// ceres::Solve; optimize_pose uses TinySolver, and the tests this against it).
class PoseReprojectionCost final : public ceres::SizedCostFunction<2, 6> {
 public:
  PoseReprojectionCost(const ReprojectionError& e, const Eigen::Vector3d& p_M,
                       const PoseLinearisations* cache = nullptr, int index = -1)
      : e_(e), p_M_(p_M), cache_(cache), index_(index) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  ReprojectionError e_;
  Eigen::Vector3d p_M_;
  const PoseLinearisations* cache_;
  int index_;
};

/// [w t] parameters (angle-axis, translation) of X_CM, and back.
std::array<double, 6> to_params(const Eigen::Isometry3d& X_CM);
Eigen::Isometry3d from_params(const double* params);

/// CHOLMOD's supernodal factorisation (the large bundle adjustments, the essential graph)
/// calls the system BLAS. install-deps gives Debian's ATLAS, which is serial; a machine whose
/// libblas.so.3 is a threaded OpenBLAS, MKL or BLIS would factorise on every core, against
/// this library's one thread (and such a BLAS' results can depend on its thread count). This
/// asks it for one thread, through its own entry point if the process has one; the first
/// call does it, later ones nothing.
void limit_blas_to_one_thread();

/// Parameters of the optimisations.
struct OptimizerConfig {
  double huber_delta = 2.447;  // [-] sqrt(5.991): chi2 95 %, 2 dof, in units of sigma
  double chi2_outlier =
      5.991;            // [-] squared normalised residual beyond which an observation is an outlier
  int pose_rounds = 4;  // [-] ORB-SLAM's pose optimisation: 4 rounds of 10 iterations
  int pose_iterations = 10;
  // Stop the pose optimisation after a round that changes no outlier (every inlier inside the
  // Huber loss' quadratic zone): the rounds left would start at their own minimum. ORB-SLAM
  // runs them all (false), a sizeable share of the tracking's CPU for no change of the pose
  // (docs/results/slam_tuning.md).
  bool pose_stop_when_settled = true;
  /// How a round of the pose optimisation is solved. Both run Levenberg-Marquardt on the same
  /// cost (the Huber loss applied as Ceres' solver does) and end within 1e-3 px of each other
  /// (optimizer_test); TinySolver, without ceres::Solve's per-residual machinery, is the
  /// faster and the default (pose_bench; docs/results/slam_tuning.md).
  enum class PoseSolver {
    kTinySolver,  // ceres::TinySolver, the matches' residuals stacked in one function
    kCeresSolve,  // ceres::Solve, one residual block per match (DENSE_QR)
  };
  PoseSolver pose_solver = PoseSolver::kTinySolver;
  int ba_iterations = 10;  // [-] local and initial bundle adjustments
  // [-] bundle adjustments freeing more keyframes solve the reduced camera system with a
  // sparse Cholesky (Ceres' SPARSE_SCHUR) instead of a dense one, whose n^3 stalls the global
  // BAs of a whole mission (docs/results/slam_tuning.md). Local BAs (dozens of keyframes)
  // stay dense.
  int dense_schur_max_keyframes = 200;
  /// How a bundle adjustment past dense_schur_max_keyframes solves its reduced camera system.
  /// CHOLMOD by default: on a whole mission's map it takes about half the CPU of Eigen's
  /// simplicial Cholesky, to the same cost and poses; conjugate gradients are the slowest
  /// (global_ba_bench; docs/results/slam_tuning.md).
  enum class LargeSolver {
    kEigenSparseSchur,  // SPARSE_SCHUR, Eigen's simplicial Cholesky
    kSuiteSparseSchur,  // SPARSE_SCHUR, CHOLMOD (supernodal; limit_blas_to_one_thread)
    kIterativeSchur,    // ITERATIVE_SCHUR, conjugate gradients with the SCHUR_JACOBI preconditioner
  };
  LargeSolver large_solver = LargeSolver::kSuiteSparseSchur;
};

/// What an optimisation did, like Ceres' Solver::Summary.
struct OptimizationSummary {
  bool converged = false;
  double initial_cost = 0.0;  // [-] 0.5 sum rho(|r|^2)
  double final_cost = 0.0;
  int inliers = 0;
  int outliers = 0;
  bool sparse = false;  // a bundle adjustment solved with SPARSE_SCHUR (dense_schur_max_keyframes)
  int rounds = 0;  // pose optimisation: rounds solved (it stops once a round changes no outlier)
  int iterations = 0;    // [-] Ceres iterations (of the last round for the pose optimisation)
  int observations = 0;  // [-] bundle adjustments: residual blocks
  // [s] Ceres' own wall-clock split of a bundle adjustment (diagnostics for benchmarks: no
  // result depends on them).
  double jacobian_s = 0.0;
  double linear_solver_s = 0.0;
  double total_s = 0.0;
  // Bundle adjustments: Ceres' termination type and message ("CONVERGENCE: ...",
  // "NO_CONVERGENCE: ...", "FAILURE: ..."), so that an unusable solve says why.
  std::string termination;
};

/// Pose-only optimisation (ORB-SLAM's PoseOptimization): refines f.X_CM from the matched map
/// points (fixed) with the Huber loss, in rounds; after each round the matches whose squared
/// normalised residual exceeds chi2_outlier are flagged in f.outliers and left out of the
/// next round (and may come back). The last round runs without the robust loss. A round that
/// leaves the outliers as they were, every inlier within the Huber loss' quadratic zone, ends
/// the optimisation: the next would start at its own minimum. Each round is solved by
/// ceres::TinySolver (Ceres' dense Levenberg-Marquardt, the loss folded into its residuals
/// as Ceres' solver applies it): the pose ceres::Solve gives to 1e-3 px, faster
/// (OptimizerConfig::PoseSolver).
OptimizationSummary optimize_pose(Frame* f, const PinholeCamera& cam,
                                  const OptimizerConfig& config = OptimizerConfig{});

/// Local bundle adjustment (ORB-SLAM's LocalBundleAdjustment) around keyframe kf: frees kf,
/// its covisible keyframes and the points they see; holds fixed the other keyframes that see
/// those points, and always the first keyframe (the gauge). Huber loss; afterwards the
/// observations that are outliers or behind their camera are erased from the map.
/// max_covisible > 0 frees only kf's max_covisible best covisible keyframes (by weight).
/// @return the summary; inliers/outliers count observations.
OptimizationSummary local_bundle_adjustment(Map* map, KeyFrame* kf, const PinholeCamera& cam,
                                            const OptimizerConfig& config = OptimizerConfig{},
                                            int max_covisible = 0);

/// Bundle adjustment of every keyframe and point, first keyframe fixed (after initialisation).
OptimizationSummary global_bundle_adjustment(Map* map, const PinholeCamera& cam, int iterations,
                                             const OptimizerConfig& config = OptimizerConfig{});

/// A bundle adjustment's data copied out of the map, to be solved away from it (the global
/// BA after a loop, on a thread of its own: GlobalBundleAdjustmentJob). The bundle
/// adjustments above are make_bundle_problem, solve_bundle_problem, then the solution
/// written back.
struct BundleProblem {
  struct Observation {
    std::size_t point;     // index into points
    std::size_t keyframe;  // index into keyframes
    int keypoint;          // [-] index in the keyframe's frame
    ReprojectionError error;
  };
  std::vector<long> keyframes;               // ids, ascending
  std::vector<std::array<double, 6>> poses;  // [w t] of each keyframe's X_CM
  std::vector<bool> fixed;                   // per keyframe
  int free_keyframes = 0;
  std::vector<long> points;               // map point ids
  std::vector<Eigen::Vector3d> p_M;       // per point
  std::vector<Observation> observations;  // by point, then by keyframe id
};

/// Copies the keyframes free_kfs (optimised) and fixed_kfs (held), the points and their
/// observations by those keyframes.
BundleProblem make_bundle_problem(const Map& map, const std::set<long>& free_kfs,
                                  const std::set<long>& fixed_kfs,
                                  const std::vector<MapPoint*>& points, const PinholeCamera& cam);

/// The problem of global_bundle_adjustment: every keyframe and point, the first keyframe held.
BundleProblem make_global_bundle_problem(const Map& map, const PinholeCamera& cam);

/// Solves it in place (poses, p_M) with the Huber loss; then (*outlier)[k] tells whether
/// observation k is beyond chi2_outlier or behind its camera. Setting *cancel (if given)
/// stops Ceres at its next iteration; the solution is then not usable (converged false).
OptimizationSummary solve_bundle_problem(BundleProblem* problem, int iterations,
                                         const OptimizerConfig& config, std::vector<bool>* outlier,
                                         const std::atomic<bool>* cancel = nullptr);

}  // namespace skyobs::slam
