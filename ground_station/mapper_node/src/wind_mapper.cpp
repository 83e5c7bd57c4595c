// SPDX-License-Identifier: MIT
#include "skyobs/mapper_node/wind_mapper.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace skyobs::mapper {
namespace {

constexpr double kSecondsPerMicrosecond = 1e-6;  // [s/us]

}  // namespace

WindMapper::WindMapper(const WindMapperOptions& options)
    : options_(options),
      retention_(options.retention),
      gps_{gp::GaussianProcess(options.initial), gp::GaussianProcess(options.initial),
           gp::GaussianProcess(options.initial)} {
  gp::HyperparameterOptimizer{options.optimizer};  // validates the options
  if (options.max_samples < 0)
    throw std::invalid_argument(
        "mapper::WindMapper: max_samples = " + std::to_string(options.max_samples) +
        ", expected >= 0 (0: no cap)");
}

void WindMapper::add_sample(std::int64_t utime, int uav_id, const Eigen::Vector3d& p_W,
                            const Eigen::Vector3d& wind_W) {
  if (!p_W.allFinite() || !wind_W.allFinite()) {
    throw std::invalid_argument("mapper::WindMapper::add_sample: non-finite sample from UAV " +
                                std::to_string(uav_id) + " at utime " + std::to_string(utime) +
                                ", expected finite p_W and wind_W");
  }
  if (!samples_.empty() && utime < samples_.back().utime) {
    throw std::invalid_argument(
        "mapper::WindMapper::add_sample: sample from UAV " + std::to_string(uav_id) + " at utime " +
        std::to_string(utime) + " older than the newest at " +
        std::to_string(samples_.back().utime) + ", expected samples in time order");
  }
  gp_sample_t s{};
  s.utime = utime;
  s.uav_id = uav_id;
  const double t = kSecondsPerMicrosecond * static_cast<double>(utime);
  const gp::Input x(p_W.x(), p_W.y(), p_W.z(), t);
  for (int c = 0; c < kNumComponents; ++c) {
    s.p_W[c] = p_W[c];
    s.wind_W[c] = wind_W[c];
    gps_[c].add_sample(x, wind_W[c]);
  }
  samples_.push_back(s);

  double l_t = 0.0;
  for (const auto& g : gps_) l_t = std::max(l_t, g.hyperparameters().length_scales[3]);
  int expired = retention_.count_expired(gps_[0].inputs().col(3), t, l_t);
  if (options_.max_samples > 0)
    expired = std::max(expired, static_cast<int>(samples_.size()) - options_.max_samples);
  if (expired > 0) {
    for (auto& g : gps_) g.remove_oldest(expired);
    samples_.erase(samples_.begin(), samples_.begin() + expired);
  }
}

std::array<gp::OptimizerSummary, WindMapper::kNumComponents> WindMapper::learn_hyperparameters() {
  std::array<gp::OptimizerSummary, kNumComponents> summaries;
  std::array<std::exception_ptr, kNumComponents> errors;
  auto learn = [this, &summaries, &errors](int c) {
    try {
      gp::OptimizerOptions o = options_.optimizer;
      // A fresh, reproducible restart sequence per step and component.
      o.seed = options_.seed + static_cast<std::uint64_t>(learning_steps_ * kNumComponents + c);
      summaries[c] = gps_[c].optimize_hyperparameters(o);
    } catch (...) {
      errors[c] = std::current_exception();
    }
  };
  if (options_.parallel_components) {
    std::vector<std::thread> others;
    for (int c = 1; c < kNumComponents; ++c) others.emplace_back(learn, c);
    learn(0);
    for (std::thread& t : others) t.join();
  } else {
    for (int c = 0; c < kNumComponents; ++c) learn(c);
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);  // the first component's error, whatever the timing
  }
  ++learning_steps_;
  return summaries;
}

void WindMapper::fill_model(std::int64_t utime, gp_model_t& msg) {
  msg.utime = utime;
  msg.model_id = model_id_++;
  for (int c = 0; c < kNumComponents; ++c) {
    const gp::Hyperparameters& h = gps_[c].hyperparameters();
    gp_hyperparameters_t& out = msg.hyperparameters[c];
    for (int d = 0; d < 3; ++d) out.length_scale[d] = h.length_scales[d];
    out.length_scale_t = h.length_scales[3];
    out.sigma_f = h.sigma_f;
    out.sigma_n = h.sigma_n;
    out.log_marginal_likelihood = gps_[c].log_marginal_likelihood();
  }
  msg.num_samples = static_cast<std::int32_t>(samples_.size());
  msg.samples.assign(samples_.begin(), samples_.end());
}

}  // namespace skyobs::mapper
