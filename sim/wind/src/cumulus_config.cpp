// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/cumulus_config.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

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

// ---- YAML reading: every access names its key; leftover keys are errors. ----

class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string key) : node_(node), key_(std::move(key)) {
    if (!node_.IsMap()) fail(key_, "expected a mapping of keys to values");
  }
  ~MapReader() = default;

  std::string key(const std::string& name) const { return key_ + "." + name; }

  // The child node, or an undefined node if absent.
  YAML::Node get(const std::string& name) {
    seen_.insert(name);
    return node_[name];
  }

  void read(const std::string& name, double& out) {
    const YAML::Node n = get(name);
    if (n) out = as_double(n, key(name));
  }
  void read(const std::string& name, int& out) {
    const YAML::Node n = get(name);
    if (n) out = as_int(n, key(name));
  }
  void read(const std::string& name, bool& out) {
    const YAML::Node n = get(name);
    if (!n) return;
    try {
      if (!n.IsScalar()) throw 0;
      out = n.as<bool>();
    } catch (...) {
      fail(key(name), "expected true or false");
    }
  }
  void read(const std::string& name, Eigen::Vector2d& out) {
    const YAML::Node n = get(name);
    if (!n) return;
    if (!n.IsSequence() || n.size() != 2) fail(key(name), "expected a list of 2 numbers");
    out = Eigen::Vector2d(as_double(n[0], key(name) + "[0]"), as_double(n[1], key(name) + "[1]"));
  }
  void read(const std::string& name, Range& out) {
    const YAML::Node n = get(name);
    if (!n) return;
    if (!n.IsSequence() || n.size() != 2) fail(key(name), "expected [min, max]");
    out.min = as_double(n[0], key(name) + "[0]");
    out.max = as_double(n[1], key(name) + "[1]");
  }

  // Call once every key has been read.
  void reject_unknown() const {
    for (const auto& kv : node_) {
      const std::string name = kv.first.as<std::string>();
      if (!seen_.count(name)) fail(key(name), "unknown key");
    }
  }

  static double as_double(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) fail(key, "expected a number");
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("'{}' is not a number", n.Scalar()));
    }
  }

  static int as_int(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) fail(key, "expected an integer");
    try {
      return n.as<int>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("'{}' is not an integer", n.Scalar()));
    }
  }

 private:
  YAML::Node node_;
  std::string key_;
  std::set<std::string> seen_;
};

ThermalParams read_thermal(const YAML::Node& node, const std::string& key) {
  ThermalParams th;
  MapReader r(node, key);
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
  r.reject_unknown();
  return th;
}

CumulusConfig read_config(const YAML::Node& section) {
  CumulusConfig c;
  MapReader r(section, "wind_field");

  const YAML::Node seed = r.get("seed");
  if (!seed) fail("wind_field.seed", "missing key (an integer >= 0 seeds the cloud)");
  try {
    if (!seed.IsScalar() || seed.Scalar().empty() || seed.Scalar()[0] == '-') throw 0;
    c.seed = seed.as<std::uint64_t>();
  } catch (...) {
    fail("wind_field.seed", fmt::format("'{}' is not an integer >= 0",
                                        seed.IsScalar() ? seed.Scalar() : "<not a scalar>"));
  }
  r.read("mean_wind", c.mean_wind);
  r.read("ring_exponent", c.ring_exponent);

  if (const YAML::Node list = r.get("thermals")) {
    if (!list.IsSequence()) fail("wind_field.thermals", "expected a list of thermals");
    std::vector<ThermalParams> thermals;
    for (std::size_t i = 0; i < list.size(); ++i) {
      thermals.push_back(read_thermal(list[i], fmt::format("wind_field.thermals[{}]", i)));
    }
    c.use_explicit_thermals = true;
    c.thermals = std::move(thermals);
  }

  if (const YAML::Node n = r.get("random_thermals")) {
    RandomThermalsConfig& g = c.random_thermals;
    MapReader rr(n, "wind_field.random_thermals");
    rr.read("count", g.count);
    rr.read("center", g.center);
    rr.read("spread_radius", g.spread_radius);
    rr.read("min_spacing", g.min_spacing);
    rr.read("first_at_center", g.first_at_center);
    rr.read("radius", g.radius);
    rr.read("peak_w", g.peak_w);
    rr.read("z_center", g.z_center);
    rr.read("half_height", g.half_height);
    rr.read("rise_speed", g.rise_speed);
    rr.read("t_birth", g.t_birth);
    rr.read("growth_time", g.growth_time);
    rr.read("mature_time", g.mature_time);
    rr.read("decay_time", g.decay_time);
    rr.reject_unknown();
  }

  if (const YAML::Node n = r.get("turbulence")) {
    TurbulenceConfig& tc = c.turbulence;
    MapReader rt(n, "wind_field.turbulence");
    rt.read("sigma", tc.sigma);
    rt.read("length_scale", tc.length_scale);
    rt.read("min_wavelength", tc.min_wavelength);
    rt.read("max_wavelength", tc.max_wavelength);
    rt.read("num_shells", tc.num_shells);
    rt.read("modes_per_shell", tc.modes_per_shell);
    rt.read("correlation_time", tc.correlation_time);
    rt.reject_unknown();
  }
  r.reject_unknown();
  return c;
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

CumulusConfig cumulus_config_from_yaml(const YAML::Node& section, const std::string& where) {
  try {
    CumulusConfig c = read_config(section);
    validate(c);
    return c;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(fmt::format("{}: {}", where, e.what()));
  }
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
