// SPDX-License-Identifier: MIT
#include "skyobs/mission/cloud_config.hpp"

#include "skyobs/firmware/aircraft_params.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "skyobs/config/yaml_section.hpp"
#include "skyobs/math/constants.hpp"

namespace skyobs::mission {
namespace {

using config::Section;

using skyobs::math::kDeg;
using skyobs::math::kPi;

void check(bool ok, const std::string& where, const std::string& key, double value,
           const std::string& expected) {
  if (!ok || std::isnan(value)) {
    std::ostringstream os;
    os.precision(17);
    os << where << ": " << key << ": " << value << ", expected " << expected;
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

const char* to_string(Scenario scenario) {
  switch (scenario) {
    case Scenario::kAll:
      return "all";
    case Scenario::kNoInformation:
      return "no-info";
    case Scenario::kNoEnergy:
      return "no-energy";
  }
  return "?";
}

Scenario scenario_from_string(const std::string& name) {
  if (name == "all") return Scenario::kAll;
  if (name == "no-info") return Scenario::kNoInformation;
  if (name == "no-energy") return Scenario::kNoEnergy;
  throw std::invalid_argument("scenario '" + name + "', expected all, no-info or no-energy");
}

void CloudMissionConfig::validate(const std::string& where) const {
  auto finite = [](const Eigen::Vector3d& v) { return v.allFinite(); };
  check(duration_s > 0 && duration_s <= 24 * 3600, where, "duration", duration_s,
        "in (0, 86400] s");
  check(num_uavs >= 1 && num_uavs <= 16, where, "uavs", num_uavs, "in [1, 16]");
  if (!finite(box_center) || !finite(box_size) || (box_size.array() <= 0).any()) {
    throw std::invalid_argument(where + ": box: center and size must be finite, size > 0");
  }
  if (!finite(start_position)) {
    throw std::invalid_argument(where + ": start.position: must be finite");
  }
  if (!headings_rad.empty() && static_cast<int>(headings_rad.size()) != num_uavs) {
    throw std::invalid_argument(where + ": start.headings: " + std::to_string(headings_rad.size()) +
                                " headings for " + std::to_string(num_uavs) + " UAVs");
  }
  for (double h : headings_rad) check(std::isfinite(h), where, "start.headings", h, "finite");
  check(replan_period_s >= dt_s && replan_period_s <= horizon_slices * dt_s, where,
        "planner.replan_period", replan_period_s, "in [dt, horizon_slices * dt]");
  check(std::fmod(replan_period_s * 1e6, 1.0) == 0.0, where, "planner.replan_period",
        replan_period_s, "a whole number of microseconds");
  check(horizon_slices >= 1 && horizon_slices <= 200, where, "planner.horizon_slices",
        horizon_slices, "in [1, 200]");
  check(dt_s > 0 && dt_s <= 60 && std::fmod(dt_s * 1e6, 1.0) == 0.0, where, "planner.dt", dt_s,
        "in (0, 60] s, a whole number of microseconds");
  // The fleet flies the Mako (firmware::AircraftParams): a plan's airspeed within its range.
  const firmware::AircraftParams mako;
  check(airspeed >= mako.min_airspeed && airspeed <= mako.max_airspeed, where, "planner.airspeed",
        airspeed,
        (std::ostringstream() << "within the aircraft's airspeed range [" << mako.min_airspeed
                              << ", " << mako.max_airspeed << "] m/s")
            .str());
  check(random_samples >= 1, where, "planner.random_samples", random_samples, ">= 1");
  check(spsa_iterations >= 0, where, "planner.spsa_iterations", spsa_iterations, ">= 0");
  check(max_conditioning_samples >= 0, where, "planner.max_conditioning_samples",
        max_conditioning_samples, ">= 0");
  check(retention_h_tol > 0 && retention_h_tol < 1, where, "mapper.retention_h_tol",
        retention_h_tol, "in (0, 1)");
  check(retention_min_age_s >= 0 && std::isfinite(retention_min_age_s), where,
        "mapper.retention_min_age", retention_min_age_s, ">= 0 s");
  check(max_samples == 0 || max_samples >= 10, where, "mapper.max_samples", max_samples,
        "0 (no cap) or >= 10");
  check(optimizer_restarts >= 0 && optimizer_restarts <= 100, where, "mapper.restarts",
        optimizer_restarts, "in [0, 100]");
  check(log_length_scale_bounds.allFinite() &&
            log_length_scale_bounds[1] > log_length_scale_bounds[0],
        where, "mapper.log_length_scale_bounds", log_length_scale_bounds[0], "finite, min < max");
  check(log_sigma_bounds.allFinite() && log_sigma_bounds[1] > log_sigma_bounds[0], where,
        "mapper.log_sigma_bounds", log_sigma_bounds[0], "finite, min < max");
  check(sample_noise >= 0 && sample_noise < 10, where, "sampling.noise", sample_noise,
        "in [0, 10) m/s");
  if (!wind_field || wind_field.IsNull()) {
    throw std::invalid_argument(where + ": wind_field: missing section");
  }
}

namespace {

CloudMissionConfig from_yaml(const YAML::Node& root, const std::string& where,
                             const std::string& base_dir) {
  return config::read_node(root, where, "", [&](Section& top) {
    CloudMissionConfig c;
    top.read("mission", c.name);
    top.read("seed", c.seed);
    top.read("duration", c.duration_s);
    top.read("uavs", c.num_uavs);
    std::string scenario = to_string(c.scenario);
    top.read("scenario", scenario);
    try {
      c.scenario = scenario_from_string(scenario);
    } catch (const std::invalid_argument& e) {
      throw top.error("scenario", e.what());
    }
    {
      Section box = top.section("box");
      box.read_vector("center", c.box_center, "[x, y, z]");
      box.read_vector("size", c.box_size, "[x, y, z]");
    }
    {
      Section start = top.section("start");
      start.read_vector("position", c.start_position, "[x, y, z]");
      const YAML::Node h = start.take("headings");
      if (h.IsDefined() && !(h.IsScalar() && h.Scalar() == "random")) {
        if (!h.IsSequence()) {
          throw start.error("headings", "malformed value '" + config::text(h) +
                                            "', expected random or [deg, ...], one per UAV");
        }
        std::vector<double> deg;
        start.read("headings", deg);
        for (double d : deg) c.headings_rad.push_back(d * kDeg);
      }
    }
    {
      Section p = top.section("planner");
      p.read("replan_period", c.replan_period_s);
      p.read("horizon_slices", c.horizon_slices);
      p.read("dt", c.dt_s);
      p.read("airspeed", c.airspeed);
      p.read("random_samples", c.random_samples);
      p.read("spsa_iterations", c.spsa_iterations);
      p.read("max_conditioning_samples", c.max_conditioning_samples);
    }
    {
      Section m = top.section("mapper");
      m.read("retention_h_tol", c.retention_h_tol);
      m.read("retention_min_age", c.retention_min_age_s);
      m.read("max_samples", c.max_samples);
      m.read("restarts", c.optimizer_restarts);
      m.read_vector("log_length_scale_bounds", c.log_length_scale_bounds, "[min, max]");
      m.read_vector("log_sigma_bounds", c.log_sigma_bounds, "[min, max]");
    }
    {
      Section s = top.section("sampling");
      std::string mode = c.sampling == Sampling::kIdeal ? "ideal" : "kalman";
      s.read("mode", mode);
      if (mode == "kalman") {
        c.sampling = Sampling::kKalman;
      } else if (mode == "ideal") {
        c.sampling = Sampling::kIdeal;
      } else {
        throw s.error("mode", "'" + mode + "', expected kalman or ideal");
      }
      s.read("noise", c.sample_noise);
    }
    // The wind field is the world's (sim::make_wind_field reads it, with its own keys).
    c.wind_field = YAML::Clone(top.take("wind_field"));
    // It goes into mission.yaml as it is (to_yaml), which every node of the run reads: it
    // must read back as written (control characters, odd keys may not).
    if (c.wind_field.IsDefined()) {
      const std::string written = YAML::Dump(c.wind_field);
      bool same = false;
      try {
        same = YAML::Dump(YAML::Load(written)) == written;
      } catch (const YAML::Exception&) {
      }
      if (!same)
        throw top.error("wind_field",
                        "does not read back as it is written (a stray control "
                        "character or key?)");
    }
    c.source = where;
    c.base_dir = base_dir;
    c.validate(where);
    return c;
  });
}

}  // namespace

CloudMissionConfig cloud_mission_config_from_yaml(const std::string& text, const std::string& where,
                                                  const std::string& base_dir) {
  return from_yaml(config::load_text(text, where), where, base_dir);
}

CloudMissionConfig load_cloud_mission_config(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  return from_yaml(config::load_file(path), path, dir);
}

std::string to_yaml(const CloudMissionConfig& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  auto vec = [&e](const Eigen::Vector3d& v) {
    e << YAML::Flow << YAML::BeginSeq << v[0] << v[1] << v[2] << YAML::EndSeq;
  };
  auto range = [&e](const Eigen::Vector2d& v) {
    e << YAML::Flow << YAML::BeginSeq << v[0] << v[1] << YAML::EndSeq;
  };
  e << YAML::BeginMap;
  e << YAML::Key << "mission" << YAML::Value << c.name;
  e << YAML::Key << "seed" << YAML::Value << c.seed;
  e << YAML::Key << "duration" << YAML::Value << c.duration_s;
  e << YAML::Key << "uavs" << YAML::Value << c.num_uavs;
  e << YAML::Key << "scenario" << YAML::Value << to_string(c.scenario);
  e << YAML::Key << "box" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "center" << YAML::Value;
  vec(c.box_center);
  e << YAML::Key << "size" << YAML::Value;
  vec(c.box_size);
  e << YAML::EndMap;
  e << YAML::Key << "start" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "position" << YAML::Value;
  vec(c.start_position);
  e << YAML::Key << "headings" << YAML::Value;
  if (c.headings_rad.empty()) {
    e << "random";
  } else {
    e << YAML::Flow << YAML::BeginSeq;
    for (double h : c.headings_rad) e << h / kDeg;
    e << YAML::EndSeq;
  }
  e << YAML::EndMap;
  e << YAML::Key << "planner" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "replan_period" << YAML::Value << c.replan_period_s;
  e << YAML::Key << "horizon_slices" << YAML::Value << c.horizon_slices;
  e << YAML::Key << "dt" << YAML::Value << c.dt_s;
  e << YAML::Key << "airspeed" << YAML::Value << c.airspeed;
  e << YAML::Key << "random_samples" << YAML::Value << c.random_samples;
  e << YAML::Key << "spsa_iterations" << YAML::Value << c.spsa_iterations;
  e << YAML::Key << "max_conditioning_samples" << YAML::Value << c.max_conditioning_samples;
  e << YAML::EndMap;
  e << YAML::Key << "mapper" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "retention_h_tol" << YAML::Value << c.retention_h_tol;
  e << YAML::Key << "retention_min_age" << YAML::Value << c.retention_min_age_s;
  // Written only when set, so that the canonical text (and the identity) of a mission file
  // without it is what it was.
  if (c.max_samples != 0) e << YAML::Key << "max_samples" << YAML::Value << c.max_samples;
  e << YAML::Key << "restarts" << YAML::Value << c.optimizer_restarts;
  e << YAML::Key << "log_length_scale_bounds" << YAML::Value;
  range(c.log_length_scale_bounds);
  e << YAML::Key << "log_sigma_bounds" << YAML::Value;
  range(c.log_sigma_bounds);
  e << YAML::EndMap;
  e << YAML::Key << "sampling" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "mode" << YAML::Value << (c.sampling == Sampling::kIdeal ? "ideal" : "kalman");
  e << YAML::Key << "noise" << YAML::Value << c.sample_noise;
  e << YAML::EndMap;
  YAML::Node wind = YAML::Clone(c.wind_field);
  if (wind && wind.IsMap() && wind["netcdf"]) {
    std::filesystem::path nc = wind["netcdf"].as<std::string>();
    if (nc.is_relative()) wind["netcdf"] = std::filesystem::absolute(c.base_dir / nc).string();
  }
  e << YAML::Key << "wind_field" << YAML::Value << wind;
  e << YAML::EndMap;
  return std::string(
             "# SPDX-License-Identifier: MIT\n# The resolved cloud mission (skyobs cloud).\n") +
         e.c_str() + "\n";
}

}  // namespace skyobs::mission
