// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "skyobs/firmware/aircraft_model.hpp"

namespace skyobs::planner {

/// Controls of one slice as the optimiser sees them (thesis 1.3, appendix 1.A).
///
/// The turn is parametrised by its signed curvature kappa = 1 / R rather than by R:
/// straight flight is kappa = 0 and the two turn directions are its two sides, so the
/// variable is continuous through straight flight and bounded, |kappa| <= 1 / R_min(V).
/// SPSA perturbs and steps it like any other variable; R itself would jump from +inf to
/// -inf between a gentle left and a gentle right turn. kappa > 0 turns left (psi
/// increasing), as R > 0 does in firmware::AircraftCommand.
struct SliceControl {
  double curvature = 0.0;  ///< [1/m] kappa = 1 / R, 0 = straight
  double p_in = 0.0;       ///< [W] battery input power P_in
};

/// The aircraft command of `control` at airspeed `airspeed` [m/s]: R = 1 / kappa, or
/// straight flight when kappa = 0.
firmware::AircraftCommand to_command(const SliceControl& control, double airspeed);
/// The slice control of `command`: kappa = 1 / R (0 for R = +-inf).
SliceControl from_command(const firmware::AircraftCommand& command);

/// Bounds of the controls and their rate limits, eq. 1.11: |u_i - u_(i-1)| <= Delta u_max.
struct ControlLimits {
  double max_curvature = 0.0;       ///< [1/m] 1 / R_min(V), > 0
  double min_p_in = 0.0;            ///< [W] P_min
  double max_p_in = 0.0;            ///< [W] P_max, > P_min
  double max_curvature_step = 0.0;  ///< [1/m] Delta kappa_max per slice, > 0
  double max_p_in_step = 0.0;       ///< [W] Delta P_max per slice, > 0

  /// The limits of `model` at airspeed `airspeed`. The thesis gives no Delta u_max;
  /// assumption: a slice may change each control by `step_fraction` of its full range,
  /// [-kappa_max, kappa_max] and [P_min, P_max] (default 1/4: from straight to the
  /// tightest turn in two slices, from gliding to full power in four, which keeps the
  /// trajectories "not overly dynamic", thesis 1.4.1.2).
  /// @throws std::invalid_argument unless airspeed is within the model's limits and
  /// 0 < step_fraction <= 1.
  static ControlLimits from_aircraft(const firmware::AircraftModel& model, double airspeed,
                                     double step_fraction = 0.25);
  /// @throws std::invalid_argument naming the field unless all are finite and as documented.
  void validate() const;
};

/// Deterministic random numbers for the planner: std::mt19937_64 (whose sequence the C++
/// standard fixes) turned into doubles and signs by bit arithmetic, not by the standard
/// library's distributions (whose algorithms are implementation-defined), so that a seed
/// gives the same plan bit for bit on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// -1 or +1 with probability 1/2 each (symmetric Bernoulli).
  double sign() { return (engine_() >> 63) != 0 ? 1.0 : -1.0; }

 private:
  std::mt19937_64 engine_;
};

/// The feasible set of a fleet plan: N UAVs, m slices each, controls within ControlLimits
/// and within one rate step of the previous slice, the first slice of UAV j within one
/// step of its current command u_0^(j) (eq. 1.11).
///
/// A plan is a vector of 2 N m variables, UAV-major, then slice, then (kappa, P_in):
/// u[2 (j m + i)] = kappa_i^(j), u[2 (j m + i) + 1] = P_in,i^(j).
class FeasibleSet {
 public:
  /// @param initial u_0^(j), one per UAV; brought into the box bounds if outside.
  /// @throws std::invalid_argument on bad limits, num_slices < 1 or no UAV.
  FeasibleSet(const ControlLimits& limits, int num_slices, std::vector<SliceControl> initial);

  int num_uavs() const { return static_cast<int>(initial_.size()); }
  int num_slices() const { return num_slices_; }
  int dimension() const { return 2 * num_uavs() * num_slices_; }
  const ControlLimits& limits() const { return limits_; }
  const std::vector<SliceControl>& initial() const { return initial_; }
  /// Box bounds of every variable (the rate limits aside).
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

  static int index(int uav, int slice, int num_slices) { return 2 * (uav * num_slices + slice); }
  SliceControl control(const Eigen::VectorXd& u, int uav, int slice) const;

  /// The projection Pi of eq. 1.12: maps any vector into the feasible set, and leaves a
  /// feasible vector unchanged. Slice by slice, each variable is clamped into the box
  /// intersected with [previous - step, previous + step]; the intersection is never empty
  /// since the previous value lies in the box. (This is not the Euclidean projection, a
  /// QP per plan; it is the cheap projection commonly used with constrained SPSA and
  /// satisfies what eq. 1.12 needs: feasibility and identity on the set.) A NaN variable
  /// takes its previous slice's value.
  /// @throws std::invalid_argument if u has the wrong size.
  void project(Eigen::VectorXd* u) const;
  /// True if u meets every bound and rate limit within `tolerance`.
  bool contains(const Eigen::VectorXd& u, double tolerance = 1e-12) const;

  /// Every UAV holds its current command u_0^(j).
  Eigen::VectorXd hold() const;
  /// A constrained random sequence (thesis 1.3.2.1): per UAV and variable a random walk
  /// from u_0 with steps uniform in [-step, step], projected.
  Eigen::VectorXd random_sequence(Rng* rng) const;

 private:
  ControlLimits limits_;
  int num_slices_;
  std::vector<SliceControl> initial_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
};

}  // namespace skyobs::planner
