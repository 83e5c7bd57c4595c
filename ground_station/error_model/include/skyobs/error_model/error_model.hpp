// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "skyobs/error_model/edge_features.hpp"
#include "skyobs/error_model/error_distribution.hpp"
#include "skyobs/error_model/graph_sample.hpp"
#include "skyobs/error_model/mlp.hpp"

namespace skyobs::error_model {

/// Shape of the model of thesis fig. 3.4. The defaults are the thesis' (3.5.2).
struct ErrorModelConfig {
  int num_features = EdgeFeatures::kSize;
  std::vector<int> f_hidden{700, 100, 100, 10};
  int num_channels = 3;  ///< w: conductances per edge, one weighted graph each
  std::vector<int> g_hidden{10, 10};
  double sigma_floor = 1e-5;  ///< [m] thesis 3.5.2
  ErrorDistribution distribution = ErrorDistribution::kMaxwell;
  /// nu of ErrorDistribution::kStudentT (ignored by the others): the value training starts
  /// from; Trainer refits it on held-aside graphs (TrainerConfig::fit_law).
  double dof = 5.0;
};

/// The learned relative error model (thesis 3.3.3, fig. 3.4):
///
///   x~_e  = (x_e - mu) / s                        feature standardisation (fitted, fixed)
///   u_e   = f(x~_e)                               MLP f, w outputs
///   a_ce  = softplus(u_ce) + softplus(rho_c)      conductances above a learned minimum
///                                                 softplus(rho_c) > 0 (no edge vanishes)
///   R_ckl = resistance distance on G_{a_c}        (ResistanceDistance)
///   s_kl  = g(log R_0kl, ..., log R_{w-1}kl)      MLP g
///   sigma_kl = exp(s_kl) + sigma_floor
///
/// Departures from the thesis, both to keep the optimisation well scaled: g reads log R
/// (R spans orders of magnitude across graph sizes), and its output goes through exp
/// (sigma > 0 and scale-free). With them, sigma = c R^(1/2), the random-walk law, is a
/// linear function inside g. s is clamped to [-kMaxLogSigma, kMaxLogSigma] (zero gradient
/// beyond) so that a wild initialisation cannot overflow.
///
/// Loss: sum over pairs k < l of negative_log_likelihood(e_kl, sigma_kl) (thesis eq. 3.12
/// with the distribution of ErrorModelConfig::distribution). Every gradient is written out
/// by hand (reverse mode) and checked against central differences in the tests.
///
/// Parameters, one flat vector: [theta_f, theta_g, rho_0 .. rho_{w-1}].
class ErrorModel {
 public:
  static constexpr double kMaxLogSigma = 50.0;

  /// @throws std::invalid_argument on a non-positive size or floor.
  explicit ErrorModel(ErrorModelConfig config);

  const ErrorModelConfig& config() const { return config_; }
  /// Sets nu of the Student t law (Trainer's law fit). @throws std::invalid_argument unless
  /// finite and > 0.
  void set_dof(double dof);
  const Mlp& f() const { return f_; }
  const Mlp& g() const { return g_; }
  int num_parameters() const { return static_cast<int>(theta_.size()); }
  const Eigen::VectorXd& parameters() const { return theta_; }
  /// @throws std::invalid_argument on a wrong size or a non-finite value.
  void set_parameters(const Eigen::VectorXd& theta);

  const Eigen::VectorXd& feature_mean() const { return feature_mean_; }
  const Eigen::VectorXd& feature_scale() const { return feature_scale_; }
  /// @throws std::invalid_argument on wrong sizes or a non-positive scale.
  void set_feature_scaling(const Eigen::VectorXd& mean, const Eigen::VectorXd& scale);
  /// Mean and standard deviation of every feature over all edges of the samples (a
  /// constant feature keeps scale 1).
  void fit_feature_scaling(const std::vector<GraphSample>& samples);

  /// He initialisation of f and g from the seed; rho such that the minimum conductance is
  /// kInitialMinConductance.
  void initialize(std::uint64_t seed);
  static constexpr double kInitialMinConductance = 0.1;

  /// Index of g's output bias in the parameters (the trainer sets the initial scale there).
  int g_output_bias_index() const { return f_.num_parameters() + g_.num_parameters() - 1; }
  /// Offset of rho_0 in the parameters.
  int rho_offset() const { return f_.num_parameters() + g_.num_parameters(); }

  struct Prediction {
    Eigen::MatrixXd sigma;                      ///< [m] n x n, symmetric, zero diagonal
    std::vector<Eigen::VectorXd> conductances;  ///< per channel, one per edge
    std::vector<Eigen::MatrixXd> resistances;   ///< per channel, n x n
  };
  /// sigma_kl for every pair of keyframes of the sample (truth is not read).
  /// @throws std::invalid_argument on an invalid sample (validate()) or an
  ///   ill-conditioned weighted graph.
  Prediction predict(const GraphSample& sample) const;

  /// Sum over the pairs of the sample of the negative log likelihood; when grad is not null
  /// adds its gradient with respect to the parameters to *grad (size num_parameters()).
  /// @throws as predict().
  double loss(const GraphSample& sample, Eigen::VectorXd* grad) const;

  /// Mean per pair over a batch; the gradient (if asked) is that of the mean, written to
  /// *grad (resized). @throws as predict(), or on an empty batch.
  double mean_loss(const std::vector<const GraphSample*>& batch, Eigen::VectorXd* grad) const;

  static int num_pairs(const GraphSample& sample) {
    const int n = sample.num_keyframes();
    return n * (n - 1) / 2;
  }

 private:
  struct Forward;
  // f and the resistance distances of every channel (with f's cache when for_backward).
  void run_graphs(const GraphSample& sample, Forward* fw, bool for_backward) const;
  // run_graphs(), then g on all pairs at once, keeping what loss() differentiates.
  void run_forward(const GraphSample& sample, Forward* fw) const;

  ErrorModelConfig config_;
  Mlp f_;
  Mlp g_;
  Eigen::VectorXd theta_;
  Eigen::VectorXd feature_mean_;
  Eigen::VectorXd feature_scale_;
};

/// softplus(x) = log(1 + e^x), computed without overflow; its derivative is sigmoid(x).
double softplus(double x);
double sigmoid(double x);

}  // namespace skyobs::error_model
