// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/cloud_report.hpp"
#include "skyobs/msgs/decode.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>
#include <skyobs/gp_model_t.hpp>
#include <skyobs/wind_sample_t.hpp>

#include "dsaam/codec.hpp"
#include "dsaam/envelope.hpp"
#include "skyobs/firmware/aircraft_model.hpp"
#include "skyobs/planner/fleet_planner.hpp"
#include "skyobs/util/json_number.hpp"

namespace skyobs::mission {
namespace {

using nlohmann::json;
constexpr double kSecondsPerMicrosecond = 1e-6;

template <class T>
T decode(const LogEvent& e) {
  const dsaam::DecodedData d =
      dsaam::decode_data(dsaam::codec_for<T>(), e.data.data(), e.data.size());
  if (!d.ok) {
    throw std::invalid_argument("cloud report: event on '" + e.channel + "' at utime " +
                                std::to_string(e.utime) + ": " + d.error);
  }
  return *static_cast<const T*>(d.message.payload.get());
}

// The flows of the log the report reads, by UAV.
struct MissionLog {
  std::vector<std::map<std::int64_t, aircraft_state_t>> truth, states;
  std::vector<std::map<std::int64_t, control_plan_t>> plans;
  std::vector<std::map<std::int64_t, wind_sample_t>> samples;
  std::map<std::int64_t, gp_model_t> models;
};

bool matches(const std::string& channel, const std::string& prefix, const std::string& suffix,
             int* index) {
  if (channel.size() <= prefix.size() + suffix.size()) return false;
  if (channel.compare(0, prefix.size(), prefix) != 0) return false;
  if (channel.compare(channel.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  const std::string digits =
      channel.substr(prefix.size(), channel.size() - prefix.size() - suffix.size());
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return false;
  *index = std::stoi(digits);
  return true;
}

MissionLog split(const std::vector<LogEvent>& log, int n) {
  MissionLog m;
  m.truth.resize(n);
  m.states.resize(n);
  m.plans.resize(n);
  m.samples.resize(n);
  int i = 0;
  auto check = [n](int i, const std::string& channel) {
    if (i >= n)
      throw std::invalid_argument("cloud report: flow '" + channel + "' of UAV " +
                                  std::to_string(i) + " in a mission of " + std::to_string(n));
  };
  for (const LogEvent& e : log) {
    if (matches(e.channel, "flight", "/truth", &i)) {
      check(i, e.channel);
      m.truth[i][e.utime] = decode<aircraft_state_t>(e);
    } else if (matches(e.channel, "firmware", "/state", &i)) {
      check(i, e.channel);
      m.states[i][e.utime] = decode<aircraft_state_t>(e);
    } else if (matches(e.channel, "planner/plan", "", &i)) {
      check(i, e.channel);
      m.plans[i][e.utime] = decode<control_plan_t>(e);
    } else if (matches(e.channel, "firmware", "/wind_sample", &i)) {
      check(i, e.channel);
      m.samples[i][e.utime] = decode<wind_sample_t>(e);
    } else if (e.channel == "mapper/gp_model") {
      m.models[e.utime] = decode<gp_model_t>(e);
    }
  }
  for (int u = 0; u < n; ++u) {
    if (m.truth[u].empty()) {
      throw std::invalid_argument("cloud report: the log has no flight" + std::to_string(u) +
                                  "/truth");
    }
  }
  return m;
}

struct Stats {
  double sum = 0, sum2 = 0;
  int n = 0;
  void add(double v) {
    sum += v;
    sum2 += v * v;
    ++n;
  }
  double mean() const { return n ? sum / n : std::nan(""); }
  double rms() const { return n ? std::sqrt(sum2 / n) : std::nan(""); }
  double std() const {
    if (n < 2) return std::nan("");
    const double m = mean();
    return std::sqrt(std::max(0.0, (sum2 - n * m * m) / (n - 1)));
  }
};

const aircraft_state_t* at(const std::map<std::int64_t, aircraft_state_t>& m, std::int64_t t) {
  const auto it = m.find(t);
  return it == m.end() ? nullptr : &it->second;
}

gp::Input input_at(const Eigen::Vector3d& p, double t) {
  return gp::Input(p[0], p[1], p[2], t);
}

firmware::AircraftState state_of(const aircraft_state_t& s) {
  firmware::AircraftState x;
  x.p_WB = Eigen::Vector3d(s.p_WB[0], s.p_WB[1], s.p_WB[2]);
  x.psi = s.psi;
  x.gamma = s.gamma;
  x.energy_j = s.energy_j;
  return x;
}

// Rolls plan `p` out from `x` at its start in the models' mean wind, as the planner saw it,
// slice by slice until `until_s` (the last slice cut there); `visit(x, t)` sees the start
// and the state after each slice. Returns the state reached.
template <class Visit>
firmware::AircraftState roll_out(const firmware::AircraftModel& aircraft, firmware::AircraftState x,
                                 const control_plan_t& p,
                                 const std::vector<gp::GaussianProcess>& gps, double until_s,
                                 Visit&& visit) {
  const double slice = kSecondsPerMicrosecond * p.slice_duration_us;
  double t = kSecondsPerMicrosecond * p.start_utime;
  visit(x, t);
  for (int j = 0; j < p.num_slices && t < until_s - 1e-9; ++j) {
    const double d = std::min(slice, until_s - t);
    Eigen::Vector3d wind;
    for (int c = 0; c < 3; ++c) wind[c] = gps[c].predict(input_at(x.p_WB, t)).mean;
    firmware::AircraftCommand cmd;
    cmd.turn_radius = p.turn_radius[j];
    cmd.p_in = p.p_in[j];
    cmd.airspeed = p.airspeed;
    x = aircraft.propagate(x, cmd, d, wind, nullptr);
    t += d;
    visit(x, t);
  }
  return x;
}

}  // namespace

json compute_cloud_report(const CloudMissionConfig& config, const std::vector<double>& headings,
                          const sim::WindField& truth, const std::vector<LogEvent>& log) {
  const int n = config.num_uavs;
  const MissionLog m = split(log, n);
  const firmware::AircraftModel aircraft(firmware::AircraftParams::mako());
  const double battery = aircraft.params().battery_energy;
  const auto replan_us = static_cast<std::int64_t>(std::llround(config.replan_period_s * 1e6));
  const auto dt_us = static_cast<std::int64_t>(std::llround(config.dt_s * 1e6));
  const auto end_us = static_cast<std::int64_t>(std::llround(config.duration_s * 1e6));

  json report;
  report["mission"] = config.name;
  report["scenario"] = to_string(config.scenario);
  report["seed"] = config.seed;
  report["duration_s"] = config.duration_s;
  report["uavs"] = n;
  report["initial_headings_rad"] = headings;
  const Eigen::Vector3d box_lo = config.box_center - 0.5 * config.box_size;
  const Eigen::Vector3d box_hi = config.box_center + 0.5 * config.box_size;
  report["box"] = {{"lower", {box_lo[0], box_lo[1], box_lo[2]}},
                   {"upper", {box_hi[0], box_hi[1], box_hi[2]}}};

  // Per iteration.
  json iterations = json::array();
  // The standard normal deviate of the true w against the GP's latent variance V[f*] and
  // against its predictive variance V[f*] + sigma_n^2, which also counts the noise the GP
  // sees in its samples. The thesis' fig. 1.12 is the latent one: it writes V[y*] for what
  // its eq. 1.2 gives, k(x*, x*) - k*^T K^-1 k*, without the noise term; and the truth here
  // is the field, not a measurement. The predictive one shows how much of a wide SND is
  // noise the model attributes to the samples.
  Stats snd_after_100, snd_predictive_after_100;
  for (const auto& [t_model, model] : m.models) {
    if (t_model + replan_us > end_us) continue;  // nothing executed after it in the mission
    const std::vector<gp::GaussianProcess> gps = planner::gaussian_processes_from_model(model);
    const double noise_w = model.hyperparameters[2].sigma_n * model.hyperparameters[2].sigma_n;
    Stats err, std_w, snd, snd_predictive;
    for (int u = 0; u < n; ++u) {
      for (std::int64_t t = t_model; t < t_model + replan_us; t += dt_us) {
        const aircraft_state_t* s = at(m.truth[u], t);
        if (s == nullptr) continue;
        const Eigen::Vector3d p(s->p_WB[0], s->p_WB[1], s->p_WB[2]);
        const double ts = kSecondsPerMicrosecond * t;
        const gp::GaussianProcess::Prediction pr = gps[2].predict(input_at(p, ts));
        const double w = truth.wind(p, ts)[2];
        const double sd = std::sqrt(pr.variance);
        err.add(w - pr.mean);
        std_w.add(sd);
        if (sd > 0) {
          snd.add((w - pr.mean) / sd);
          if (t_model >= 100000000) snd_after_100.add((w - pr.mean) / sd);
        }
        const double sd_y = std::sqrt(pr.variance + noise_w);
        if (sd_y > 0) {
          snd_predictive.add((w - pr.mean) / sd_y);
          if (t_model >= 100000000) snd_predictive_after_100.add((w - pr.mean) / sd_y);
        }
      }
    }
    json it;
    it["t"] = kSecondsPerMicrosecond * t_model;
    it["samples"] = model.num_samples;
    it["rmse_w"] = util::json_number(err.rms());
    it["std_mean"] = util::json_number(std_w.mean());
    it["snd_mean"] = util::json_number(snd.mean());
    it["snd_std"] = util::json_number(snd.std());
    it["snd_predictive_mean"] = util::json_number(snd_predictive.mean());
    it["snd_predictive_std"] = util::json_number(snd_predictive.std());
    json hyper = json::array();
    for (int c = 0; c < 3; ++c) {
      const gp_hyperparameters_t& h = model.hyperparameters[c];
      hyper.push_back({{"l", {h.length_scale[0], h.length_scale[1], h.length_scale[2]}},
                       {"l_t", h.length_scale_t},
                       {"sigma_f", h.sigma_f},
                       {"sigma_n", h.sigma_n},
                       {"log_likelihood", util::json_number(h.log_marginal_likelihood)}});
    }
    it["hyperparameters"] = hyper;
    // Open-loop position error after one replan period (fig. 1.14).
    json err_xy = json::array(), err_z = json::array(), bat = json::array(), alt = json::array();
    for (int u = 0; u < n; ++u) {
      const aircraft_state_t* s = at(m.states[u], t_model);
      const auto plan = m.plans[u].find(t_model);
      const aircraft_state_t* end = at(m.truth[u], t_model + replan_us);
      double exy = std::nan(""), ez = std::nan("");
      if (s != nullptr && plan != m.plans[u].end() && plan->second.num_slices > 0 &&
          end != nullptr) {
        const firmware::AircraftState x =
            roll_out(aircraft, state_of(*s), plan->second, gps,
                     kSecondsPerMicrosecond * (t_model + replan_us), [](const auto&, double) {});
        exy = std::hypot(x.p_WB[0] - end->p_WB[0], x.p_WB[1] - end->p_WB[1]);
        ez = std::abs(x.p_WB[2] - end->p_WB[2]);
      }
      err_xy.push_back(util::json_number(exy));
      err_z.push_back(util::json_number(ez));
      const aircraft_state_t* now = at(m.truth[u], t_model);
      bat.push_back(now ? util::json_number(now->energy_j / battery) : json(nullptr));
      alt.push_back(now ? util::json_number(now->p_WB[2]) : json(nullptr));
    }
    // Prediction error along the planned trajectories up to 20 s ahead (fig. 1.13): each
    // UAV's plan rolled out from its state at T_k in the model's mean wind, as the planner
    // saw it; at every dt ahead, |true w - predicted w| there and then, the fleet's mean.
    constexpr double kAheadS = 20.0;  // [s] the thesis' horizon of fig. 1.13
    std::vector<Stats> ahead(static_cast<std::size_t>(std::floor(kAheadS / config.dt_s + 1e-9)) +
                             1);
    const double t_plan = kSecondsPerMicrosecond * t_model;
    for (int u = 0; u < n; ++u) {
      const aircraft_state_t* s = at(m.states[u], t_model);
      const auto plan = m.plans[u].find(t_model);
      if (s == nullptr || plan == m.plans[u].end() || plan->second.num_slices <= 0) continue;
      roll_out(
          aircraft, state_of(*s), plan->second, gps, t_plan + kAheadS,
          [&](const firmware::AircraftState& x, double t) {
            const double k = (t - t_plan) / config.dt_s;
            const double kr = std::round(k);
            if (kr < 0 || kr >= static_cast<double>(ahead.size()) || std::abs(k - kr) >= 1e-6)
              return;
            const double predicted = gps[2].predict(input_at(x.p_WB, t)).mean;
            ahead[static_cast<std::size_t>(kr)].add(std::abs(truth.wind(x.p_WB, t)[2] - predicted));
          });
    }
    json ahead_err = json::array();
    for (const Stats& a : ahead) ahead_err.push_back(util::json_number(a.mean()));
    it["error_ahead_dt"] = config.dt_s;
    it["error_ahead_w"] = ahead_err;
    it["pos_err_xy"] = err_xy;
    it["pos_err_z"] = err_z;
    it["battery"] = bat;
    it["altitude"] = alt;
    iterations.push_back(it);
  }
  report["iterations"] = iterations;

  // Time series every dt: altitude and battery of each UAV (figs. 1.16, 1.17).
  json series = {{"t", json::array()}, {"altitude", json::array()}, {"battery", json::array()}};
  for (std::int64_t t = 0; t <= end_us; t += dt_us) {
    json z = json::array(), b = json::array();
    bool any = false;
    for (int u = 0; u < n; ++u) {
      const aircraft_state_t* s = at(m.truth[u], t);
      any = any || s != nullptr;
      z.push_back(s ? util::json_number(s->p_WB[2]) : json(nullptr));
      b.push_back(s ? util::json_number(s->energy_j / battery) : json(nullptr));
    }
    if (!any) continue;
    series["t"].push_back(kSecondsPerMicrosecond * t);
    series["altitude"].push_back(z);
    series["battery"].push_back(b);
  }
  report["series"] = series;

  // Sample error: what the firmware measured against the true wind at the same point.
  Stats sample_err_w;
  std::int64_t num_samples = 0;
  for (int u = 0; u < n; ++u) {
    for (const auto& [t, s] : m.samples[u]) {
      if (!std::isfinite(s.wind_W[2])) continue;
      const Eigen::Vector3d p(s.p_WB[0], s.p_WB[1], s.p_WB[2]);
      sample_err_w.add(s.wind_W[2] - truth.wind(p, kSecondsPerMicrosecond * s.utime)[2]);
      ++num_samples;
    }
  }

  // End of mission: box RMSE on a 10 m grid (fig. 1.18).
  json end;
  end["wind_samples"] = num_samples;
  end["sample_error_w_mean"] = util::json_number(sample_err_w.mean());
  end["sample_error_w_std"] = util::json_number(sample_err_w.std());
  if (!m.models.empty()) {
    const auto& [t_last, last] = *m.models.rbegin();
    const std::vector<gp::GaussianProcess> gps = planner::gaussian_processes_from_model(last);
    const double ts = kSecondsPerMicrosecond * t_last;
    const Eigen::Vector3d lo = config.box_center - 0.5 * config.box_size;
    const Eigen::Vector3d hi = config.box_center + 0.5 * config.box_size;
    constexpr double kGrid = 10.0;  // [m] thesis fig. 1.18
    Stats box, box_std;
    for (double x = lo[0]; x <= hi[0] + 1e-9; x += kGrid) {
      for (double y = lo[1]; y <= hi[1] + 1e-9; y += kGrid) {
        for (double z = lo[2]; z <= hi[2] + 1e-9; z += kGrid) {
          const Eigen::Vector3d p(x, y, z);
          const gp::GaussianProcess::Prediction pr = gps[2].predict(input_at(p, ts));
          box.add(truth.wind(p, ts)[2] - pr.mean);
          box_std.add(std::sqrt(pr.variance));
        }
      }
    }
    end["box_t"] = ts;
    end["box_points"] = box.n;
    end["box_rmse_w"] = util::json_number(box.rms());
    end["box_std_mean"] = util::json_number(box_std.mean());
  }
  json final_battery = json::array(), final_altitude = json::array();
  for (int u = 0; u < n; ++u) {
    const aircraft_state_t& s = m.truth[u].rbegin()->second;
    final_battery.push_back(util::json_number(s.energy_j / battery));
    final_altitude.push_back(util::json_number(s.p_WB[2]));
  }
  end["battery"] = final_battery;
  end["altitude"] = final_altitude;

  // CDF of covariance-matrix values, models of 50-100 s (fig. 1.19).
  std::vector<double> thresholds;
  for (int k = -32; k <= 0; ++k) thresholds.push_back(std::pow(10.0, 0.25 * k));
  std::vector<std::int64_t> below(thresholds.size(), 0);
  std::int64_t values = 0;
  for (const auto& [t, model] : m.models) {
    if (t < 50000000 || t > 100000000) continue;
    const gp_hyperparameters_t& h = model.hyperparameters[2];
    const double l[4] = {h.length_scale[0], h.length_scale[1], h.length_scale[2], h.length_scale_t};
    for (int a = 0; a < model.num_samples; ++a) {
      for (int b = a + 1; b < model.num_samples; ++b) {
        const gp_sample_t& sa = model.samples[a];
        const gp_sample_t& sb = model.samples[b];
        double q = 0;
        for (int d = 0; d < 3; ++d) q += std::pow((sa.p_W[d] - sb.p_W[d]) / l[d], 2);
        q += std::pow(kSecondsPerMicrosecond * (sa.utime - sb.utime) / l[3], 2);
        const double r = std::exp(-0.5 * q);
        for (std::size_t k = 0; k < thresholds.size(); ++k) below[k] += r <= thresholds[k];
        ++values;
      }
    }
  }
  json cdf = {{"thresholds", thresholds}, {"fraction", json::array()}, {"values", values}};
  for (std::int64_t b : below) cdf["fraction"].push_back(values ? double(b) / values : 0.0);
  end["cov_cdf_50_100s"] = cdf;
  report["end"] = end;

  // Aggregates the summary checks.
  Stats rmse_after_100, snd_std_after_100, snd_predictive_std_after_100, xy, z;
  for (const json& it : iterations) {
    if (it["t"].get<double>() >= 100.0 && it["rmse_w"].is_number()) {
      rmse_after_100.add(it["rmse_w"].get<double>());
      if (it["snd_std"].is_number()) snd_std_after_100.add(it["snd_std"].get<double>());
      if (it["snd_predictive_std"].is_number()) {
        snd_predictive_std_after_100.add(it["snd_predictive_std"].get<double>());
      }
    }
    for (const json& v : it["pos_err_xy"])
      if (v.is_number()) xy.add(v.get<double>());
    for (const json& v : it["pos_err_z"])
      if (v.is_number()) z.add(v.get<double>());
  }
  Stats bat;
  for (const json& b : final_battery)
    if (b.is_number()) bat.add(b.get<double>());
  report["summary"] = {
      {"rmse_w_after_100s", util::json_number(rmse_after_100.mean())},
      {"snd_std_after_100s", util::json_number(snd_std_after_100.mean())},
      {"snd_std_pooled_after_100s", util::json_number(snd_after_100.std())},
      {"snd_mean_pooled_after_100s", util::json_number(snd_after_100.mean())},
      {"snd_predictive_std_after_100s", util::json_number(snd_predictive_std_after_100.mean())},
      {"snd_predictive_std_pooled_after_100s", util::json_number(snd_predictive_after_100.std())},
      {"pos_err_xy_mean", util::json_number(xy.mean())},
      {"pos_err_z_mean", util::json_number(z.mean())},
      {"final_battery_mean", util::json_number(bat.mean())},
      {"box_rmse_w", end.value("box_rmse_w", json(nullptr))}};
  return report;
}

std::string cloud_summary(const json& report, const json& timing) {
  const json& s = report.at("summary");
  auto num = [](const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
  auto mark = [](bool ok) { return ok ? "PASS" : "MISS"; };
  std::ostringstream os;
  os << fmt::format("skyobs cloud: mission '{}', scenario {}, seed {}, {} UAVs, {} s\n",
                    report.at("mission").get<std::string>(),
                    report.at("scenario").get<std::string>(),
                    report.at("seed").get<std::uint64_t>(), report.at("uavs").get<int>(),
                    report.at("duration_s").get<double>());
  const double rmse = num(s.at("rmse_w_after_100s"));
  const double snd = num(s.at("snd_std_after_100s"));
  os << fmt::format(
      "{} vertical-wind RMSE along executed trajectories after 100 s: {:.3f} m/s "
      "(target < 0.6)\n",
      mark(rmse < 0.6), rmse);
  os << fmt::format(
      "{} standard normal deviate std after 100 s: {:.3f} (target <= 1.4; pooled "
      "{:.3f}, mean {:+.3f})\n",
      mark(snd <= 1.4), snd, num(s.at("snd_std_pooled_after_100s")),
      num(s.at("snd_mean_pooled_after_100s")));
  os << fmt::format(
      "     the same against the predictive variance V[f*] + sigma_n^2: {:.3f} (pooled "
      "{:.3f})\n",
      num(s.at("snd_predictive_std_after_100s")),
      num(s.at("snd_predictive_std_pooled_after_100s")));
  os << fmt::format("     box RMSE of w at the end (10 m grid): {:.3f} m/s\n",
                    num(s.at("box_rmse_w")));
  os << fmt::format(
      "     open-loop position error after one replan period: xy {:.2f} m, "
      "z {:.2f} m (means)\n",
      num(s.at("pos_err_xy_mean")), num(s.at("pos_err_z_mean")));
  os << fmt::format(
      "     battery left at the end: {:.1f} % (fleet mean; compare scenarios "
      "with skyobs batch)\n",
      100.0 * num(s.at("final_battery_mean")));
  if (timing.is_object() && timing.contains("wall_s")) {
    const double wall = timing.at("wall_s").get<double>();
    os << fmt::format(
        "{} wall time {:.1f} s for {:.0f} s simulated ({:.1f}x real time; target "
        "<= 60 s for the default 5 min): GP fit {:.1f} s, planning {:.1f} s, "
        "simulation and rest {:.1f} s\n",
        mark(wall <= 60.0 || report.at("duration_s").get<double>() > 300.0), wall,
        report.at("duration_s").get<double>(), report.at("duration_s").get<double>() / wall,
        timing.at("gp_fit_s").get<double>(), timing.at("planning_s").get<double>(),
        timing.at("simulation_s").get<double>());
  }
  return os.str();
}

}  // namespace skyobs::mission
