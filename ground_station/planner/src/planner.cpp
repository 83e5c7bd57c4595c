// SPDX-License-Identifier: MIT
#include "skyobs/planner/planner.hpp"

#include <stdexcept>
#include <string>

namespace skyobs::planner {
namespace {

FleetUtility::Options utility_options(const PlannerOptions& o) {
  FleetUtility::Options u;
  u.airspeed = o.airspeed;
  u.dt = o.dt;
  u.goal = o.goal;
  u.weights = o.weights;
  return u;
}

}  // namespace

void PlannerOptions::validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("planner::PlannerOptions: " + what);
  };
  if (num_slices < 1) fail("num_slices = " + std::to_string(num_slices) + ", expected >= 1");
  if (!(dt > 0.0)) fail("dt = " + std::to_string(dt) + " s, expected > 0");
  if (num_random < 0) fail("num_random = " + std::to_string(num_random) + ", expected >= 0");
  if (spsa_iterations < 0) {
    fail("spsa_iterations = " + std::to_string(spsa_iterations) + ", expected >= 0");
  }
  if (!(c_fraction > 0.0 && c_fraction < 1.0)) {
    fail("c_fraction = " + std::to_string(c_fraction) + ", expected in (0, 1)");
  }
  goal.validate();
}

Planner::Planner(const firmware::AircraftModel& model, const WindModel& wind,
                 InformationModel* information, const PlannerOptions& options)
    : model_(model),
      information_(information),
      options_((options.validate(), options)),
      limits_(ControlLimits::from_aircraft(model, options.airspeed, options.step_fraction)),
      utility_(model, wind, information, utility_options(options)) {}

PlanResult Planner::plan(const std::vector<UavStart>& starts, double t0) {
  if (starts.empty()) throw std::invalid_argument("planner::Planner::plan: no UAV in starts");
  std::vector<SliceControl> initial;
  SamplePoints start_points(static_cast<Eigen::Index>(starts.size()), 4);
  for (std::size_t j = 0; j < starts.size(); ++j) {
    const auto& s = starts[j].state;
    if (!(s.p_WB.allFinite() && std::isfinite(s.psi) && std::isfinite(s.gamma))) {
      throw std::invalid_argument("planner::Planner::plan: start state of UAV " +
                                  std::to_string(j) + " is not finite");
    }
    initial.push_back(starts[j].command);
    start_points.row(static_cast<Eigen::Index>(j)) << s.p_WB.transpose(), t0;
  }
  const FeasibleSet set(limits_, options_.num_slices, initial);
  if (information_ != nullptr && options_.weights.information != 0.0) {
    information_->prepare(start_points, options_.airspeed * options_.num_slices * options_.dt);
  }
  Rng rng(options_.seed);
  PlanResult result;

  auto evaluate = [&](const Eigen::VectorXd& u) {
    ++result.evaluations;
    return utility_.evaluate(set, starts, t0, u).total;
  };

  // Phase 1 (thesis 1.3.2.1): the best of holding the current commands and of the
  // constrained random sequences.
  Eigen::VectorXd best = set.hold();
  double best_value = evaluate(best);
  for (int r = 0; r < options_.num_random; ++r) {
    Eigen::VectorXd u = set.random_sequence(&rng);
    const double value = evaluate(u);
    if (value > best_value) {
      best_value = value;
      best = std::move(u);
    }
  }
  result.random_search_utility = utility_.evaluate(set, starts, t0, best);

  // Phase 2 (thesis 1.3.2.2): SPSA in variables scaled to [0, 1] by their box.
  const Eigen::VectorXd lower = set.lower();
  const Eigen::VectorXd range = set.upper() - set.lower();
  auto to_controls = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
    return lower + range.cwiseProduct(z);
  };
  auto to_scaled = [&](const Eigen::VectorXd& u) -> Eigen::VectorXd {
    return (u - lower).cwiseQuotient(range);
  };
  Eigen::VectorXd u_buffer(set.dimension());
  auto objective = [&](const Eigen::VectorXd& z) {
    u_buffer = to_controls(z);
    return evaluate(u_buffer);
  };
  auto project = [&](Eigen::VectorXd* z) {
    u_buffer = to_controls(*z);
    set.project(&u_buffer);
    *z = to_scaled(u_buffer);
  };
  SpsaOptions spsa;
  spsa.iterations = options_.spsa_iterations;
  spsa.alpha = options_.alpha;
  spsa.gamma = options_.gamma;
  spsa.c = Eigen::VectorXd::Constant(set.dimension(), options_.c_fraction);
  spsa.gain_estimates = options_.gain_estimates;
  spsa.initial_step = options_.initial_step;
  Eigen::VectorXd u;
  if (options_.spsa_iterations > 0) {
    const SpsaSummary summary =
        maximize_spsa(objective, project, to_scaled(best), best_value, spsa, &rng);
    result.spsa_gain = summary.a;
    u = to_controls(summary.x);
  } else {
    u = best;
  }
  // Scaling there and back can move a variable by an ulp; the plan returned is exactly
  // feasible.
  set.project(&u);
  result.controls = u;
  result.utility = utility_.evaluate(set, starts, t0, u, &result.trajectory);
  result.commands.resize(starts.size());
  for (int j = 0; j < set.num_uavs(); ++j) {
    for (int i = 0; i < set.num_slices(); ++i) {
      result.commands[j].push_back(to_command(set.control(u, j, i), options_.airspeed));
    }
  }
  return result;
}

}  // namespace skyobs::planner
