// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/cumulus_config.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "skyobs/config/yaml_section.hpp"

namespace skyobs::sim {
namespace {

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw std::invalid_argument(fmt::format("{}: {}", key, what));
}

void check_range(const std::string& key, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    fail(key,
         fmt::format("{} is out of range, expected a finite number in [{}, {}]", value, lo, hi));
  }
}

void check_positive(const std::string& key, double value, double hi) {
  if (!std::isfinite(value) || value <= 0.0 || value > hi) {
    fail(key, fmt::format("{} is out of range, expected a finite number in (0, {}]", value, hi));
  }
}

// Thermal parameters and the ranges they may be drawn from share their limits.
struct Limits {
  double lo;
  double hi;
  bool strictly_positive;
};
constexpr Limits kPosition{-1e6, 1e6, false};       // [m]
constexpr Limits kRadius{1.0, 1e5, true};           // [m]
constexpr Limits kPeakW{0.0, 50.0, false};          // [m/s]
constexpr Limits kHeight{-1e4, 3e4, false};         // [m]
constexpr Limits kHalfHeight{1.0, 1e5, true};       // [m]
constexpr Limits kRiseSpeed{-20.0, 20.0, false};    // [m/s]
constexpr Limits kTime{-1e7, 1e7, false};           // [s]
constexpr Limits kDuration{0.0, 1e7, true};         // [s] growth and decay, > 0
constexpr Limits kMatureDuration{0.0, 1e7, false};  // [s] may be 0

void check(const std::string& key, double value, const Limits& l) {
  if (l.strictly_positive) {
    check_positive(key, value, l.hi);
  } else {
    check_range(key, value, l.lo, l.hi);
  }
}

void check(const std::string& key, const Range& r, const Limits& l) {
  check(key + "[0]", r.min, l);
  check(key + "[1]", r.max, l);
  if (r.min > r.max) fail(key, fmt::format("[{}, {}] has min > max", r.min, r.max));
}

void validate_thermal(const std::string& key, const ThermalParams& th) {
  check(key + ".x", th.x, kPosition);
  check(key + ".y", th.y, kPosition);
  check(key + ".radius", th.radius, kRadius);
  check(key + ".peak_w", th.peak_w, kPeakW);
  check(key + ".z_center", th.z_center, kHeight);
  check(key + ".half_height", th.half_height, kHalfHeight);
  check(key + ".rise_speed", th.rise_speed, kRiseSpeed);
  check(key + ".t_birth", th.t_birth, kTime);
  check(key + ".growth_time", th.growth_time, kDuration);
  check(key + ".mature_time", th.mature_time, kMatureDuration);
  check(key + ".decay_time", th.decay_time, kDuration);
}

Range read_range(config::Section& s, const char* key, const Range& value) {
  Eigen::Vector2d v(value.min, value.max);
  s.read_vector(key, v, "[min, max]");
  return Range{v[0], v[1]};
}

ThermalParams read_thermal(config::Section r) {
  ThermalParams th;
  r.read("x", th.x);
  r.read("y", th.y);
  r.read("radius", th.radius);
  r.read("peak_w", th.peak_w);
  r.read("z_center", th.z_center);
  r.read("half_height", th.half_height);
  r.read("rise_speed", th.rise_speed);
  r.read("t_birth", th.t_birth);
  r.read("growth_time", th.growth_time);
  r.read("mature_time", th.mature_time);
  r.read("decay_time", th.decay_time);
  return th;
}

void emit_range(YAML::Emitter& out, const char* name, const Range& r) {
  out << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginSeq << r.min << r.max
      << YAML::EndSeq;
}

}  // namespace

void validate(const CumulusConfig& c) {
  check_range("wind_field.mean_wind[0]", c.mean_wind.x(), -30.0, 30.0);
  check_range("wind_field.mean_wind[1]", c.mean_wind.y(), -30.0, 30.0);
  check_range("wind_field.ring_exponent", c.ring_exponent, 1.0, 4.0);
  if (c.use_explicit_thermals) {
    if (c.thermals.size() > 32) {
      fail("wind_field.thermals",
           fmt::format("{} thermals, expected at most 32", c.thermals.size()));
    }
    for (std::size_t i = 0; i < c.thermals.size(); ++i) {
      validate_thermal(fmt::format("wind_field.thermals[{}]", i), c.thermals[i]);
    }
  }
  const RandomThermalsConfig& g = c.random_thermals;
  const std::string rk = "wind_field.random_thermals";
  check_range(rk + ".count", g.count, 0, 32);
  check_range(rk + ".center[0]", g.center.x(), kPosition.lo, kPosition.hi);
  check_range(rk + ".center[1]", g.center.y(), kPosition.lo, kPosition.hi);
  check_range(rk + ".spread_radius", g.spread_radius, 0.0, 1e5);
  check_range(rk + ".min_spacing", g.min_spacing, 0.0, 1e5);
  check(rk + ".radius", g.radius, kRadius);
  check(rk + ".peak_w", g.peak_w, kPeakW);
  check(rk + ".z_center", g.z_center, kHeight);
  check(rk + ".half_height", g.half_height, kHalfHeight);
  check(rk + ".rise_speed", g.rise_speed, kRiseSpeed);
  check(rk + ".t_birth", g.t_birth, kTime);
  check(rk + ".growth_time", g.growth_time, kDuration);
  check(rk + ".mature_time", g.mature_time, kMatureDuration);
  check(rk + ".decay_time", g.decay_time, kDuration);

  const TurbulenceConfig& t = c.turbulence;
  const std::string tk = "wind_field.turbulence";
  check_range(tk + ".sigma", t.sigma, 0.0, 5.0);
  check_positive(tk + ".length_scale", t.length_scale, 1e5);
  check_positive(tk + ".min_wavelength", t.min_wavelength, 1e6);
  check_positive(tk + ".max_wavelength", t.max_wavelength, 1e6);
  if (t.max_wavelength <= t.min_wavelength) {
    fail(tk + ".max_wavelength", fmt::format("{} must be greater than min_wavelength {}",
                                             t.max_wavelength, t.min_wavelength));
  }
  check_range(tk + ".num_shells", t.num_shells, 1, 512);
  check_range(tk + ".modes_per_shell", t.modes_per_shell, 1, 64);
  if (!(t.correlation_time > 0.0)) {  // +inf is allowed: frozen turbulence
    fail(tk + ".correlation_time",
         fmt::format("{} is out of range, expected a number > 0 (.inf: frozen)",
                     t.correlation_time));
  }
}

CumulusConfig read_cumulus_config(config::Section& r) {
  CumulusConfig c;
  r.require("seed", c.seed, "an integer >= 0 seeds the cloud");
  r.read_vector("mean_wind", c.mean_wind, "[east, north]");
  r.read("ring_exponent", c.ring_exponent);

  config::List list = r.list("thermals");
  if (list.present()) {
    c.use_explicit_thermals = true;
    for (std::size_t i = 0; i < list.size(); ++i)
      c.thermals.push_back(read_thermal(list.section(i)));
  }

  config::Section rr = r.section("random_thermals");
  RandomThermalsConfig& g = c.random_thermals;
  rr.read("count", g.count);
  rr.read_vector("center", g.center, "[x, y]");
  rr.read("spread_radius", g.spread_radius);
  rr.read("min_spacing", g.min_spacing);
  rr.read("first_at_center", g.first_at_center);
  g.radius = read_range(rr, "radius", g.radius);
  g.peak_w = read_range(rr, "peak_w", g.peak_w);
  g.z_center = read_range(rr, "z_center", g.z_center);
  g.half_height = read_range(rr, "half_height", g.half_height);
  g.rise_speed = read_range(rr, "rise_speed", g.rise_speed);
  g.t_birth = read_range(rr, "t_birth", g.t_birth);
  g.growth_time = read_range(rr, "growth_time", g.growth_time);
  g.mature_time = read_range(rr, "mature_time", g.mature_time);
  g.decay_time = read_range(rr, "decay_time", g.decay_time);

  config::Section rt = r.section("turbulence");
  TurbulenceConfig& tc = c.turbulence;
  rt.read("sigma", tc.sigma);
  rt.read("length_scale", tc.length_scale);
  rt.read("min_wavelength", tc.min_wavelength);
  rt.read("max_wavelength", tc.max_wavelength);
  rt.read("num_shells", tc.num_shells);
  rt.read("modes_per_shell", tc.modes_per_shell);
  rt.read("correlation_time", tc.correlation_time);

  // A typo first: it may be why a value is out of range.
  r.finish();
  // validate() names the keys from "wind_field"; the file's name goes before.
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(r.file() + ": " + e.what());
  }
  return c;
}

CumulusConfig cumulus_config_from_yaml(const YAML::Node& section, const std::string& where) {
  return config::read_node(section, where, "wind_field", read_cumulus_config);
}

std::string to_yaml(const CumulusConfig& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap << YAML::Key << "wind_field" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "seed" << YAML::Value << c.seed;
  out << YAML::Key << "mean_wind" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.mean_wind.x()
      << c.mean_wind.y() << YAML::EndSeq;
  out << YAML::Key << "ring_exponent" << YAML::Value << c.ring_exponent;
  if (c.use_explicit_thermals) {
    out << YAML::Key << "thermals" << YAML::Value << YAML::BeginSeq;
    for (const ThermalParams& th : c.thermals) {
      out << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "x" << YAML::Value << th.x;
      out << YAML::Key << "y" << YAML::Value << th.y;
      out << YAML::Key << "radius" << YAML::Value << th.radius;
      out << YAML::Key << "peak_w" << YAML::Value << th.peak_w;
      out << YAML::Key << "z_center" << YAML::Value << th.z_center;
      out << YAML::Key << "half_height" << YAML::Value << th.half_height;
      out << YAML::Key << "rise_speed" << YAML::Value << th.rise_speed;
      out << YAML::Key << "t_birth" << YAML::Value << th.t_birth;
      out << YAML::Key << "growth_time" << YAML::Value << th.growth_time;
      out << YAML::Key << "mature_time" << YAML::Value << th.mature_time;
      out << YAML::Key << "decay_time" << YAML::Value << th.decay_time;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  const RandomThermalsConfig& g = c.random_thermals;
  out << YAML::Key << "random_thermals" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "count" << YAML::Value << g.count;
  out << YAML::Key << "center" << YAML::Value << YAML::Flow << YAML::BeginSeq << g.center.x()
      << g.center.y() << YAML::EndSeq;
  out << YAML::Key << "spread_radius" << YAML::Value << g.spread_radius;
  out << YAML::Key << "min_spacing" << YAML::Value << g.min_spacing;
  out << YAML::Key << "first_at_center" << YAML::Value << g.first_at_center;
  emit_range(out, "radius", g.radius);
  emit_range(out, "peak_w", g.peak_w);
  emit_range(out, "z_center", g.z_center);
  emit_range(out, "half_height", g.half_height);
  emit_range(out, "rise_speed", g.rise_speed);
  emit_range(out, "t_birth", g.t_birth);
  emit_range(out, "growth_time", g.growth_time);
  emit_range(out, "mature_time", g.mature_time);
  emit_range(out, "decay_time", g.decay_time);
  out << YAML::EndMap;
  const TurbulenceConfig& t = c.turbulence;
  out << YAML::Key << "turbulence" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "sigma" << YAML::Value << t.sigma;
  out << YAML::Key << "length_scale" << YAML::Value << t.length_scale;
  out << YAML::Key << "min_wavelength" << YAML::Value << t.min_wavelength;
  out << YAML::Key << "max_wavelength" << YAML::Value << t.max_wavelength;
  out << YAML::Key << "num_shells" << YAML::Value << t.num_shells;
  out << YAML::Key << "modes_per_shell" << YAML::Value << t.modes_per_shell;
  out << YAML::Key << "correlation_time" << YAML::Value << t.correlation_time;
  out << YAML::EndMap;
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace skyobs::sim
