// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>

#include <skyobs/gp_model_t.hpp>

#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/gp/hyperparameter_optimizer.hpp"
#include "skyobs/gp/sample_retention.hpp"

namespace skyobs::mapper {

/// Options of WindMapper.
struct WindMapperOptions {
  /// Initial hyperparameters of the three GPs: l = 50 m (50 s), sigma_f = 1 m/s,
  /// sigma_n = 0.25 m/s (the sample noise of thesis 1.4.1).
  gp::Hyperparameters initial = [] {
    gp::Hyperparameters h;
    h.length_scales = gp::Input::Constant(50.0);
    h.sigma_f = 1.0;
    h.sigma_n = 0.25;
    return h;
  }();
  /// Online learning: a warm start from the previous optimum plus one basin-hopping
  /// restart, with the online tolerances (gp::OptimizerOptions::online()).
  gp::OptimizerOptions optimizer = gp::OptimizerOptions::online();
  gp::SampleRetention::Options retention;  ///< h_tol = 0.1, 60 s (thesis 1.4.1.3)
  /// [-] at most this many samples, the newest, after retention; 0: no cap (the thesis').
  int max_samples = 0;
  std::uint64_t seed = 0;  ///< seed of the optimiser's restarts
  /// Learn the three GPs' hyperparameters on three threads at once. They share nothing
  /// (each its own samples' copy, likelihood and NLopt instance, seeds fixed per component),
  /// so the results are the same bits either way (tested); only the wall time differs, and
  /// the step is on the planner's critical path.
  bool parallel_components = true;
};

/// The ground station's wind map (thesis 1.2): three independent zero-mean GPs, one per
/// wind component (u east, v north, w up), over (x, y, z, t) and one shared training set.
/// Transport-free; mapper_node.hpp wires it to DSAAM flows.
///
/// Retention (thesis 1.2.2, SampleRetention) runs at every sample; since the three GPs
/// share their samples, a sample goes when it is expired for all of them, i.e. for the
/// largest of their time length scales. The samples' wind_var is not used: the GPs learn
/// one noise level sigma_n each (eq. 1.3 is homoscedastic).
class WindMapper {
 public:
  static constexpr int kNumComponents = 3;

  /// @throws std::invalid_argument on bad options.
  explicit WindMapper(const WindMapperOptions& options = {});

  /// Adds the wind measured at p_W [m] [ENU] at utime [us] by UAV uav_id, then drops the
  /// samples that retention says have expired. O(n^2) (plus O(k n^2) to drop k samples).
  /// @throws std::invalid_argument if a value is not finite or utime is older than the
  ///         newest sample (samples must come in time order, as DSAAM delivers them).
  void add_sample(std::int64_t utime, int uav_id, const Eigen::Vector3d& p_W,
                  const Eigen::Vector3d& wind_W);

  /// Learns the hyperparameters of the three GPs from the current samples (the step the
  /// thesis runs between planning iterations). Each GP keeps its previous hyperparameters
  /// when its optimisation fails; the summaries say what happened.
  std::array<gp::OptimizerSummary, kNumComponents> learn_hyperparameters();

  /// The snapshot for the planner: samples (oldest first) and hyperparameters; the
  /// log marginal likelihoods are those of the current samples.
  void fill_model(std::int64_t utime, gp_model_t& msg);

  const gp::GaussianProcess& gp(int component) const { return gps_.at(component); }
  int num_samples() const { return static_cast<int>(samples_.size()); }
  /// Number of learn_hyperparameters() calls so far.
  std::int64_t learning_steps() const { return learning_steps_; }

 private:
  WindMapperOptions options_;
  gp::SampleRetention retention_;
  std::array<gp::GaussianProcess, kNumComponents> gps_;
  std::deque<gp_sample_t> samples_;
  std::int64_t learning_steps_ = 0;
  std::int64_t model_id_ = 0;
};

}  // namespace skyobs::mapper
