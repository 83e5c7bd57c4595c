// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/batch_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "skyobs/util/json_number.hpp"

namespace skyobs::mission {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Two-sided 95 % quantile of the normal distribution. The batches this compares have tens
// of runs per scenario (the thesis' 80), where Student's t is within 2 % of it; with a few
// runs the intervals are too narrow, which the table's run counts show.
constexpr double kZ95 = 1.959963984540054;

double num(const json& v) {
  return v.is_number() ? v.get<double>() : kNaN;
}

// j[a][b]... or NaN when any key is missing.
double at(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return kNaN;
    p = &(*p)[k];
  }
  return num(*p);
}

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// What the thesis says of a figure, for the table: its value where the text gives one.
struct Figure {
  const char* name;
  const char* label;  // with its unit as printed
  double scale;       // printed value = scale * value
  const char* thesis;
};

// Thesis 1.4.2: the values its text gives (the figures themselves are plots).
const Figure kFigures[] = {
    {"final_battery", "battery left at the end [%]", 100, "-"},
    {"battery_used", "battery used [%]", 100, "-"},
    {"rmse_w_after_100s", "RMSE w along trajectories, from 100 s [m/s] (1.10)", 1,
     "0.5 (every scenario)"},
    {"snd_mean_after_100s", "SND mean, from 100 s (1.12)", 1, "falls below 0"},
    {"snd_std_after_100s", "SND std, from 100 s (1.12)", 1, "1.4 (every scenario)"},
    {"snd_predictive_std_after_100s", "SND std against V[f*]+sigma_n^2", 1, "-"},
    {"pos_err_xy", "open-loop error xy after a replan [m] (1.14)", 1, "2.5"},
    {"pos_err_z", "open-loop error z after a replan [m] (1.14)", 1, "2.5"},
    {"altitude_mean_after_100s", "mean altitude from 100 s [m] (1.16)", 1, "1000; no-energy above"},
    {"altitude_std_after_100s", "altitude spread from 100 s [m] (1.16)", 1, "-"},
    {"error_ahead_20s_at_100s", "w error 20 s ahead on the plan at 100 s [m/s] (1.13)", 1,
     "no-energy lowest"},
    {"error_ahead_20s_at_290s", "w error 20 s ahead on the plan at 290 s [m/s] (1.13)", 1, "-"},
    {"box_rmse_w", "box RMSE w at the end [m/s] (1.18)", 1, "no-energy lowest"},
    {"cov_below_1e-2", "correlations <= 1e-2, 50-100 s [%] (1.19)", 100, "-"},
};

json stats_json(const FigureStats& s) {
  using util::json_number;
  return {{"mean", json_number(s.mean)},
          {"se", json_number(s.se)},
          {"std", json_number(s.std)},
          {"median", json_number(s.median)},
          {"p9", json_number(s.p9)},
          {"p91", json_number(s.p91)},
          {"n", s.n}};
}

const char* mark(bool ok) {
  return ok ? "PASS" : "MISS";
}

}  // namespace

FigureStats figure_stats(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  FigureStats s{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, static_cast<int>(v.size())};
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  if (v.size() > 1) {
    double q = 0;
    for (double x : v) q += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(q / static_cast<double>(v.size() - 1));
    s.se = s.std / std::sqrt(static_cast<double>(v.size()));
  }
  std::sort(v.begin(), v.end());
  s.median = percentile(v, 0.5);
  s.p9 = percentile(v, 0.09);
  s.p91 = percentile(v, 0.91);
  return s;
}

std::map<std::string, double> run_figures(const json& report) {
  std::map<std::string, double> f;
  const json empty = json::object();
  const json& summary = report.contains("summary") ? report["summary"] : empty;
  f["final_battery"] = at(summary, {"final_battery_mean"});
  f["battery_used"] = 1.0 - f["final_battery"];
  f["rmse_w_after_100s"] = at(summary, {"rmse_w_after_100s"});
  f["snd_mean_after_100s"] = at(summary, {"snd_mean_pooled_after_100s"});
  f["snd_std_after_100s"] = at(summary, {"snd_std_after_100s"});
  f["snd_predictive_std_after_100s"] = at(summary, {"snd_predictive_std_after_100s"});
  f["pos_err_xy"] = at(summary, {"pos_err_xy_mean"});
  f["pos_err_z"] = at(summary, {"pos_err_z_mean"});
  f["box_rmse_w"] = at(summary, {"box_rmse_w"});

  // The fleet's altitudes every dt from 100 s: their mean and spread.
  double sum = 0, sq = 0;
  int n = 0;
  if (report.contains("series") && report["series"].contains("t")) {
    const json& t = report["series"]["t"];
    const json& z = report["series"]["altitude"];
    for (std::size_t k = 0; k < t.size() && k < z.size(); ++k) {
      if (num(t[k]) < 100.0) continue;
      for (const json& a : z[k]) {
        const double v = num(a);
        if (!std::isfinite(v)) continue;
        sum += v;
        sq += v * v;
        ++n;
      }
    }
  }
  f["altitude_mean_after_100s"] = n ? sum / n : kNaN;
  f["altitude_std_after_100s"] =
      n > 1 ? std::sqrt(std::max(0.0, (sq - sum * sum / n) / (n - 1))) : kNaN;

  // Fig. 1.13: the error 20 s ahead along the plans of the iterations at 100 s and 290 s.
  for (const auto& [name, t] :
       {std::pair{"error_ahead_20s_at_100s", 100.0}, std::pair{"error_ahead_20s_at_290s", 290.0}}) {
    f[name] = kNaN;
    if (!report.contains("iterations")) continue;
    for (const json& it : report["iterations"]) {
      if (num(it.value("t", json())) != t || !it.contains("error_ahead_w")) continue;
      const double dt = num(it.value("error_ahead_dt", json()));
      const json& e = it["error_ahead_w"];
      const auto k = static_cast<std::size_t>(std::llround(20.0 / dt));
      if (dt > 0 && k < e.size()) f[name] = num(e[k]);
    }
  }

  // Fig. 1.19 at 1e-2: the CDF at the report's threshold nearest 1e-2 (it has 10^-2 itself).
  f["cov_below_1e-2"] = kNaN;
  if (report.contains("end") && report["end"].contains("cov_cdf_50_100s")) {
    const json& cdf = report["end"]["cov_cdf_50_100s"];
    const json& th = cdf.value("thresholds", json::array());
    const json& fr = cdf.value("fraction", json::array());
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < th.size() && k < fr.size(); ++k) {
      const double d = std::abs(std::log10(num(th[k])) + 2.0);
      if (d < best) {
        best = d;
        f["cov_below_1e-2"] = best < 1e-9 ? num(fr[k]) : kNaN;
      }
    }
  }
  return f;
}

json compare_scenarios(const std::map<std::string, std::vector<json>>& reports) {
  json out = json::object();
  std::map<std::string, std::map<std::string, FigureStats>> stats;
  for (const auto& [scenario, runs] : reports) {
    std::map<std::string, std::vector<double>> values;
    for (const json& r : runs) {
      for (const auto& [name, v] : run_figures(r)) values[name].push_back(v);
    }
    json figures = json::object();
    int order = 0;
    for (const Figure& f : kFigures) {
      const FigureStats s = figure_stats(values[f.name]);
      stats[scenario][f.name] = s;
      json j = stats_json(s);
      j["thesis"] = f.thesis;
      j["label"] = f.label;
      j["scale"] = f.scale;
      j["order"] = order++;  // the table's row (JSON objects sort their keys)
      figures[f.name] = j;
    }
    out[scenario]["figures"] = figures;
  }
  auto has = [&](const char* s) { return stats.count(s) && stats[s]["final_battery"].n > 0; };
  using util::json_number;

  // Thesis 1.4.2.3: 'All' used 20 % less battery than 'No energy', 'No information' 25 %;
  // skyobs' targets 15 % and 20 %.
  if (has("no-energy")) {
    const FigureStats ne = stats["no-energy"]["battery_used"];
    for (const auto& [s, thesis, target] :
         {std::tuple{"all", 0.20, 0.15}, std::tuple{"no-info", 0.25, 0.20}}) {
      if (!has(s)) continue;
      const FigureStats u = stats[s]["battery_used"];
      const double ratio = u.mean / ne.mean;
      const double r = 1.0 - ratio;
      // Delta method for a ratio of independent means.
      const double se =
          std::abs(ratio) * std::sqrt(std::pow(u.se / u.mean, 2) + std::pow(ne.se / ne.mean, 2));
      out[s]["battery_saving_vs_no_energy"] = {
          {"value", json_number(r)},
          {"se", json_number(se)},
          {"ci95", {json_number(r - kZ95 * se), json_number(r + kZ95 * se)}},
          {"thesis", thesis},
          {"target", target},
          {"result", mark(r >= target)}};
    }
  }
  // Fig. 1.19: correlations at most 1e-2 take 10 % ('All') and 20 % ('No energy') more of
  // the covariance matrices than in 'No information'.
  if (stats.count("no-info")) {
    const FigureStats ni = stats["no-info"]["cov_below_1e-2"];
    for (const auto& [s, thesis] : {std::pair{"all", 0.10}, std::pair{"no-energy", 0.20}}) {
      if (!stats.count(s)) continue;
      const FigureStats c = stats[s]["cov_below_1e-2"];
      out[s]["cov_distance_vs_no_info"] = {{"value", json_number(c.mean - ni.mean)},
                                           {"se", json_number(std::hypot(c.se, ni.se))},
                                           {"thesis", thesis}};
    }
  }
  // Fig. 1.18: 'No energy' maps the box best, "indubitably statistically better than the
  // other two" with medians under 0.1 m/s apart. skyobs' target: its mean the lowest, each
  // difference significant (z >= 1.96, Welch's test in its normal approximation), and
  // 'All' within 0.1 m/s of it.
  if (stats.count("no-energy")) {
    const FigureStats ne = stats["no-energy"]["box_rmse_w"];
    for (const char* s : {"all", "no-info"}) {
      if (!stats.count(s)) continue;
      const FigureStats b = stats[s]["box_rmse_w"];
      const double d = b.mean - ne.mean;
      const double z = d / std::hypot(b.se, ne.se);
      const bool ok = z >= kZ95 && (std::string(s) != "all" || d <= 0.1);
      out[s]["box_rmse_w_vs_no_energy"] = {
          {"difference", json_number(d)}, {"z", json_number(z)}, {"result", mark(ok)}};
    }
  }
  return out;
}

std::string comparison_table(const json& comparison) {
  std::vector<std::string> names;
  for (const char* s : {"all", "no-info", "no-energy"}) {
    if (comparison.contains(s)) names.push_back(s);
  }
  for (const auto& [s, v] : comparison.items()) {
    if (std::find(names.begin(), names.end(), s) == names.end()) names.push_back(s);
  }
  std::ostringstream os;
  os << "skyobs batch: the thesis' comparison (1.4.2), mean +- standard error over runs\n";
  os << fmt::format("  {:<52} {:<22}", "figure", "thesis");
  for (const auto& s : names) os << fmt::format(" {:<22}", s);
  os << "\n";
  auto cell = [](const json& f, double scale) {
    const double m = num(f["mean"]), se = num(f["se"]);
    const int n = f["n"].get<int>();
    if (n == 0) return std::string("-");
    if (!std::isfinite(se)) return fmt::format("{:.3f} (n {})", scale * m, n);
    return fmt::format("{:.3f} +- {:.3f} (n {})", scale * m, scale * se, n);
  };
  for (const Figure& f : kFigures) {
    os << fmt::format("  {:<52} {:<22}", f.label, f.thesis);
    for (const auto& s : names)
      os << fmt::format(" {:<22}", cell(comparison[s]["figures"][f.name], f.scale));
    os << "\n";
  }
  for (const auto& s : names) {
    const json& c = comparison[s];
    if (c.contains("battery_saving_vs_no_energy")) {
      const json& b = c["battery_saving_vs_no_energy"];
      os << fmt::format(
          "{} '{}' uses {:.1f} % less battery than 'no-energy' (95 % interval {:.1f} to {:.1f} "
          "%; target >= {:.0f} %, thesis {:.0f} %)\n",
          b["result"].get<std::string>(), s, 100 * num(b["value"]), 100 * num(b["ci95"][0]),
          100 * num(b["ci95"][1]), 100 * num(b["target"]), 100 * num(b["thesis"]));
    }
  }
  for (const auto& s : names) {
    const json& c = comparison[s];
    if (c.contains("box_rmse_w_vs_no_energy")) {
      const json& b = c["box_rmse_w_vs_no_energy"];
      os << fmt::format(
          "{} 'no-energy' maps the box better than '{}': {:+.3f} m/s, z {:.2f} (target z >= "
          "1.96{})\n",
          b["result"].get<std::string>(), s, num(b["difference"]), num(b["z"]),
          s == "all" ? ", within 0.1 m/s" : "");
    }
  }
  for (const auto& s : names) {
    const json& c = comparison[s];
    if (c.contains("cov_distance_vs_no_info")) {
      const json& d = c["cov_distance_vs_no_info"];
      os << fmt::format(
          "     '{}' has {:+.1f} +- {:.1f} % more correlations <= 1e-2 than 'no-info' "
          "(thesis {:+.0f} %)\n",
          s, 100 * num(d["value"]), 100 * num(d["se"]), 100 * num(d["thesis"]));
    }
  }
  return os.str();
}

}  // namespace skyobs::mission
