// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "skyobs/sim/random/rng.hpp"

namespace skyobs::sim {

/// A first-order Gauss-Markov process (a slowly wandering sensor bias):
///
///   db/dt = -b / tau + w(t),  stationary standard deviation sigma,
///
/// sampled exactly at arbitrary steps dt (no Euler error):
///   b(t + dt) = phi b(t) + sigma sqrt(1 - phi^2) n,  phi = exp(-dt / tau),  n ~ N(0, 1).
/// The first sample is drawn from the stationary distribution N(0, sigma^2), so the bias
/// has the same statistics from the first reading on.
class GaussMarkov {
 public:
  /// @param sigma [unit of b] stationary standard deviation, >= 0 (0: always 0).
  /// @param tau [s] correlation time, > 0.
  GaussMarkov(double sigma, double tau) : sigma_(sigma), tau_(tau) {}

  /// The value at time t [s]; t must increase strictly from call to call.
  double sample(double t, Rng& rng) {
    if (std::isnan(last_t_)) {
      value_ = sigma_ * rng.normal();
    } else {
      const double phi = std::exp(-(t - last_t_) / tau_);
      value_ = phi * value_ + sigma_ * std::sqrt(1.0 - phi * phi) * rng.normal();
    }
    last_t_ = t;
    return value_;
  }

 private:
  double sigma_;
  double tau_;
  double value_ = 0.0;
  double last_t_ = std::numeric_limits<double>::quiet_NaN();
};

/// Checks that sample times increase strictly, for the sensor models.
class SampleClock {
 public:
  explicit SampleClock(std::string owner) : owner_(std::move(owner)) {}

  /// @throws std::invalid_argument naming the owner if t is not finite or not after the
  ///         previous call's t.
  void advance(double t) {
    if (!std::isfinite(t)) {
      throw std::invalid_argument(owner_ + ": sample time " + std::to_string(t) +
                                  " s is not finite");
    }
    if (!std::isnan(last_t_) && !(t > last_t_)) {
      throw std::invalid_argument(owner_ + ": sample time " + std::to_string(t) +
                                  " s is not after the previous one, " + std::to_string(last_t_) +
                                  " s");
    }
    last_t_ = t;
  }

 private:
  std::string owner_;
  double last_t_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace skyobs::sim
