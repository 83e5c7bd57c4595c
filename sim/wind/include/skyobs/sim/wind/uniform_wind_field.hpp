// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

#include "skyobs/sim/wind/wind_field.hpp"

namespace skyobs::sim {

/// The same wind everywhere and always (still air when zero): the reference case of the
/// flight-truth tests, and the simplest world for a mission that ignores the wind.
class UniformWindField final : public WindField {
 public:
  /// @param wind_W [m/s] [ENU] the wind (u, v, w).
  explicit UniformWindField(const Eigen::Vector3d& wind_W = Eigen::Vector3d::Zero())
      : wind_W_(wind_W) {}

  Eigen::Vector3d wind(const Eigen::Vector3d& /*p_W*/, double /*t*/) const override {
    return wind_W_;
  }

 private:
  Eigen::Vector3d wind_W_;
};

}  // namespace skyobs::sim
