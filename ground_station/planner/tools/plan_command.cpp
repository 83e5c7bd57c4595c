// SPDX-License-Identifier: MIT
// `skyobs plan bench`: plans a representative instance of the cloud mission repeatedly and
// prints the time per plan. The instance: three UAVs that have flown 200 s at 1 Hz
// through a synthetic cumulus updraft (3 x 200 = 600 samples in each of the three wind
// GPs), planning the next 20 s with the "All" weights toward the thesis' box (400 m x
// 400 m x 20 m at z = 1000 m, the fleet starting near 800 m).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/gp/gaussian_process.hpp"
#include "skyobs/planner/gp_models.hpp"
#include "skyobs/planner/planner.hpp"

namespace {

using skyobs::firmware::AircraftModel;
using skyobs::firmware::AircraftParams;
using skyobs::firmware::AircraftState;
namespace gp = skyobs::gp;
namespace planner = skyobs::planner;

// The synthetic field the samples are drawn from: a steady 3 m/s updraft of 80 m radius
// at the origin in a 2 m/s westerly, slowly drifting.
Eigen::Vector3d true_wind(const Eigen::Vector3d& p, double t) {
  const Eigen::Vector2d centre(2.0 * t * 0.5, 0.0);
  const double r2 = (p.head<2>() - centre).squaredNorm();
  return Eigen::Vector3d(2.0, 0.3 * std::sin(p.y() / 150.0),
                         3.0 * std::exp(-r2 / (2 * 80.0 * 80.0)));
}

struct Instance {
  std::vector<gp::GaussianProcess> gps;
  std::vector<planner::UavStart> starts;
  double t0 = 0.0;
};

Instance make_instance(int num_uavs, int samples_per_gp, std::uint64_t seed) {
  Instance instance;
  gp::Hyperparameters h;
  h.length_scales << 60.0, 60.0, 30.0, 100.0;
  h.sigma_f = 1.0;
  h.sigma_n = 0.25;
  instance.gps.assign(3, gp::GaussianProcess(h));
  planner::Rng rng(seed);
  const int steps = samples_per_gp / num_uavs;
  const AircraftModel model(AircraftParams::mako());
  for (int j = 0; j < num_uavs; ++j) {
    AircraftState x;
    x.p_WB = Eigen::Vector3d(-100.0 + 100.0 * j, -150.0, 800.0 + 5.0 * j);
    x.psi = 2.0 * M_PI * j / num_uavs;
    skyobs::firmware::AircraftCommand u;
    u.turn_radius = 60.0 + 40.0 * j;
    u.p_in = 35.0;
    for (int k = 0; k < steps; ++k) {
      x = model.propagate(x, u, 1.0, true_wind(x.p_WB, k));
      const Eigen::Vector3d w = true_wind(x.p_WB, k + 1.0);
      const gp::Input in(x.p_WB.x(), x.p_WB.y(), x.p_WB.z(), k + 1.0);
      for (int c = 0; c < 3; ++c) {
        // Noise: a sum of 4 uniforms, roughly Gaussian, sigma = sigma_n.
        double noise = 0.0;
        for (int q = 0; q < 4; ++q) noise += rng.uniform(-0.5, 0.5);
        instance.gps[c].add_sample(in, w[c] + noise * h.sigma_n * std::sqrt(3.0));
      }
    }
    planner::UavStart start;
    start.state = x;
    start.command = planner::from_command(u);
    instance.starts.push_back(start);
  }
  instance.t0 = steps;
  return instance;
}

int bench(int repeats, int num_uavs, int samples, int conditioning, double initial_step,
          std::uint64_t seed) {
  const AircraftModel model(AircraftParams::mako());
  const Instance instance = make_instance(num_uavs, samples, seed);
  planner::PlannerOptions options;
  options.goal.lower = Eigen::Vector3d(-200.0, -200.0, 990.0);
  options.goal.upper = Eigen::Vector3d(200.0, 200.0, 1010.0);
  options.weights = planner::UtilityWeights::all();
  options.initial_step = initial_step;

  using Clock = std::chrono::steady_clock;  // measures the bench only, not an algorithm input
  const auto setup_begin = Clock::now();
  const planner::GpWindModel wind(instance.gps[0], instance.gps[1], instance.gps[2]);
  planner::GpInformationModel::Options io;
  io.airspeed = options.airspeed;
  io.sample_period = options.dt;
  io.samples_per_uav = options.num_slices;
  io.max_climb_rate = planner::FleetUtility(
                          model, wind, nullptr,
                          planner::FleetUtility::Options{options.airspeed, options.dt, options.goal,
                                                         planner::UtilityWeights::no_information()})
                          .max_climb_rate();
  io.max_conditioning_samples = conditioning;
  planner::GpInformationModel information({&instance.gps[0], &instance.gps[1], &instance.gps[2]},
                                          io);
  const double setup_s = std::chrono::duration<double>(Clock::now() - setup_begin).count();

  fmt::print(
      "instance: {} UAVs, {} samples per GP (3 GPs), m = {}, {} random + {} SPSA, "
      "conditioning on <= {} samples\n",
      num_uavs, instance.gps[0].size(), options.num_slices, options.num_random,
      options.spsa_iterations, conditioning);
  fmt::print("model set-up (once per GP update): {:.3f} s\n", setup_s);
  std::vector<double> seconds;
  std::vector<double> utilities;
  for (int r = 0; r < repeats; ++r) {
    options.seed = seed + static_cast<std::uint64_t>(r);
    planner::Planner p(model, wind, &information, options);
    const auto begin = Clock::now();
    const planner::PlanResult plan = p.plan(instance.starts, instance.t0);
    seconds.push_back(std::chrono::duration<double>(Clock::now() - begin).count());
    utilities.push_back(plan.utility.total);
    fmt::print(
        "plan {}: {:.3f} s, {} evaluations, U_tot {:.4f} (random search {:.4f}; "
        "U_E {:.3f} U_I {:.3f} U_G {:.3f})\n",
        r, seconds.back(), plan.evaluations, plan.utility.total, plan.random_search_utility.total,
        plan.utility.energy, plan.utility.information, plan.utility.goal);
  }
  std::vector<double> sorted = seconds;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::sort(utilities.begin(), utilities.end());
  fmt::print("U_tot reached: median {:.4f}, min {:.4f}, max {:.4f}\n",
             utilities[utilities.size() / 2], utilities.front(), utilities.back());
  fmt::print("seconds per plan: median {:.3f}, min {:.3f}, max {:.3f}\n", median, sorted.front(),
             sorted.back());
  fmt::print("seconds/plan: {:.3f}\n", median);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skyobs plan: the fleet trajectory planner (thesis 1.3)"};
  app.require_subcommand(1);
  CLI::App* bench_command =
      app.add_subcommand("bench", "plan a representative instance repeatedly");
  int repeats = 5;
  int num_uavs = 3;
  int samples = 600;
  int conditioning = planner::GpInformationModel::Options{}.max_conditioning_samples;
  std::uint64_t seed = 1;
  double initial_step = planner::PlannerOptions{}.initial_step;
  bench_command
      ->add_option("--initial-step", initial_step, "SPSA's first step over its perturbation")
      ->check(CLI::PositiveNumber);
  bench_command->add_option("--repeats", repeats, "plans to time")->check(CLI::PositiveNumber);
  bench_command->add_option("--uavs", num_uavs, "fleet size")->check(CLI::PositiveNumber);
  bench_command->add_option("--samples", samples, "samples per GP")->check(CLI::PositiveNumber);
  bench_command
      ->add_option("--conditioning", conditioning,
                   "max samples per GP the information is conditioned on")
      ->check(CLI::NonNegativeNumber);
  bench_command->add_option("--seed", seed, "seed of the instance and of the plans");
  CLI11_PARSE(app, argc, argv);
  try {
    return bench(repeats, num_uavs, samples, conditioning, initial_step, seed);
  } catch (const std::exception& e) {
    fmt::print(stderr, "skyobs plan: {}\n", e.what());
    return 1;
  }
}
