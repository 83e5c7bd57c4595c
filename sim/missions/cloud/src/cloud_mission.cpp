// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/cloud_mission.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "skyobs/firmware/firmware.hpp"
#include "skyobs/firmware/firmware_node.hpp"
#include "skyobs/math/constants.hpp"
#include "skyobs/math/seed.hpp"
#include "skyobs/sim/node/flight_sim.hpp"
#include "skyobs/sim/node/flight_sim_node.hpp"
#include "skyobs/sim/random/rng.hpp"
#include "skyobs/sim/wind/wind_field_loader.hpp"

namespace skyobs::mission {
namespace {

using skyobs::math::kPi;

dsaam::Time micros(double seconds) {
  return static_cast<dsaam::Time>(std::llround(seconds * 1e6));
}

}  // namespace

CloudMission::CloudMission(const CloudMissionConfig& config) : config_(config) {
  config_.validate("cloud mission");
  wind_ = sim::make_wind_field(config_.wind_field, config_.base_dir,
                               config_.source.empty() ? "cloud mission" : config_.source);
  const int n = config_.num_uavs;

  headings_ = config_.headings_rad;
  if (headings_.empty()) {
    // The thesis' "random initial headings" (1.4.1.4), uniform in (-pi, pi].
    std::mt19937_64 rng(math::derive_seed(config_.seed, "mission/headings"));
    for (int i = 0; i < n; ++i) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1), portable
      headings_.push_back(kPi - 2.0 * kPi * u);
    }
  }

  for (int i = 0; i < n; ++i) {
    const std::string id = std::to_string(i);
    sim::FlightSimConfig fc;
    fc.uav_id = i;
    fc.mission_seed = config_.seed;
    fc.p_WB0 = config_.start_position;
    fc.psi0 = headings_[i];
    flights_.push_back(std::make_unique<sim::FlightSim>(fc, wind_));

    firmware::FirmwareConfig fw;
    fw.uav_id = i;
    fw.wind.mode = config_.sampling == Sampling::kIdeal
                       ? firmware::WindEstimatorConfig::Mode::kIdeal
                       : firmware::WindEstimatorConfig::Mode::kKalman;
    fw.wind.ideal_noise_std = config_.sample_noise;
    fw.wind.seed = math::derive_seed(config_.seed, "firmware" + id + "/wind_estimator");
    firmwares_.push_back(std::make_unique<firmware::Firmware>(fw));
  }

  station_ = std::make_unique<station::CloudStation>(config_);
  links_.assign(static_cast<std::size_t>(n), nullptr);
}

void CloudMission::set_firmware_link(int i, const firmware::FirmwareLink* link) {
  links_.at(static_cast<std::size_t>(i)) = link;
}

CloudMission::~CloudMission() = default;

std::vector<std::string> CloudMission::node_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < config_.num_uavs; ++i) names.push_back("flight" + std::to_string(i));
  for (int i = 0; i < config_.num_uavs; ++i) names.push_back("firmware" + std::to_string(i));
  if (live_) return names;
  names.push_back("mapper");
  names.push_back("planner");
  return names;
}

dsaam::Time CloudMission::stop_utime() const {
  return micros(config_.duration_s) + 1;
}

std::vector<dsaam::Time> CloudMission::plan_times() const {
  std::vector<dsaam::Time> times;
  const dsaam::Time period = micros(config_.replan_period_s);
  for (dsaam::Time t = period; t < stop_utime(); t += period) times.push_back(t);
  return times;
}

void CloudMission::declare(dsaam::Node& node) {
  const std::string& name = node.name();
  const dsaam::Time sample_period = micros(config_.dt_s);
  for (int i = 0; i < config_.num_uavs; ++i) {
    if (name == "flight" + std::to_string(i)) {
      sim::wire_flight_sim(node, *flights_[i], sim::FlightSimFlows::for_uav(i));
      return;
    }
    if (name == "firmware" + std::to_string(i)) {
      firmware::FirmwareTiming ft;
      ft.sample_period_us = sample_period;
      firmware::FirmwareFlows flows = firmware::FirmwareFlows::for_uav(i);
      if (live_) {
        flows.plan.clear();
        flows.wind_sample.clear();
        flows.state.clear();
      }
      firmware::wire_firmware(node, *firmwares_[i], flows, ft,
                              live_ ? links_[static_cast<std::size_t>(i)] : nullptr);
      return;
    }
  }
  if (live_) throw std::invalid_argument("cloud mission flying live: no node '" + name + "'");
  if (name == "mapper") return station_->declare_mapper(node);
  if (name == "planner") return station_->declare_planner(node);
  throw std::invalid_argument("cloud mission: no node '" + name + "'");
}

}  // namespace skyobs::mission
