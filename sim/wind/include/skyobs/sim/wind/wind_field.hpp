// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>

namespace skyobs::sim {

/// A 4D wind field: the true wind at any point and time of the simulated world.
///
/// Implemented by the analytic cumulus (CumulusWindField) and by gridded fields read from
/// NetCDF (GriddedWindField), so a large-eddy simulation plugs in where the synthetic cloud
/// was. Implementations are immutable after construction: wind() is const and safe to call
/// from several threads at once.
class WindField {
 public:
  virtual ~WindField() = default;

  /// The wind at a point.
  /// @param p_W position in the world frame W (ENU, z up) [m].
  /// @param t simulation time [s].
  /// @return wind velocity (u, v, w) in W [m/s]: u east, v north, w up.
  /// @throws std::out_of_range if (p_W, t) is outside the field's domain (gridded fields).
  virtual Eigen::Vector3d wind(const Eigen::Vector3d& p_W, double t) const = 0;
};

}  // namespace skyobs::sim
