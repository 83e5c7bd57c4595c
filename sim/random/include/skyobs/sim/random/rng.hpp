// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>
#include "skyobs/math/constants.hpp"
#include "skyobs/math/seed.hpp"

namespace skyobs::sim {

using math::derive_seed;  // skyobs/math/seed.hpp: the world's draws and the station's alike

/// Seeded random draws whose values are the same on every platform and standard library.
///
/// std::mt19937_64 is specified bit for bit by the C++ standard, but the std::*_distribution
/// classes are not (libstdc++ and libc++ give different numbers), so the distributions here
/// are written out: uniform from the top 53 bits, normal by Box-Muller.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Standard normal N(0, 1) (Box-Muller; the second value of each pair is kept for the
  /// next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    using skyobs::math::kTwoPi;
    const double u1 = 1.0 - uniform();  // in (0, 1]: log(u1) is finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return r * std::cos(kTwoPi * u2);
  }

  /// Normal N(mean, stddev^2).
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace skyobs::sim
