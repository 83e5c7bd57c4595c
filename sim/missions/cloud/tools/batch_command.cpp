// SPDX-License-Identifier: MIT
// `skyobs batch`: the seeds of each scenario of the cloud mission in parallel processes
// (each one `skyobs cloud`), resumable, then the comparisons across scenarios (thesis
// 1.4.2: 80 runs per scenario). See README.md.
//
// SIGINT or SIGTERM stops it: no run is started any more, the running ones are stopped
// (SIGTERM), each says in its cloud.log that it was interrupted, no batch.json is written
// (what is there would look complete), and the exit status is 128 + the signal (130, 143).
// Only runs with a report.json are done, so the same command resumes the batch.
//
// Bad input stops it before any run starts: a count below 1, an unknown scenario, a mission
// file (or an override) its loader refuses, a folder it cannot write, and a folder holding
// runs of another mission (a run's mission.yaml, which `skyobs cloud` writes first, is not
// this batch's for that scenario and seed: resuming would mix two experiments). A run that
// fails is recorded in batch.json with its error and the batch goes on.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/sim/missions/batch_comparison.hpp"
#include "skyobs/util/atomic_file.hpp"
#include "skyobs/util/json_number.hpp"
#include "skyobs/util/process.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

struct Job {
  std::string scenario;
  std::uint64_t seed;
  fs::path dir;
};

// A run that failed: what the system said of it and the last line its log has.
struct Failure {
  std::uint64_t seed;
  std::string error, log;
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string last_line(const fs::path& path) {
  std::istringstream in(read_text(path));
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// The first line where two mission files differ, as "line N: 'a' here, 'b' in this batch's".
std::string first_difference(const std::string& here, const std::string& ours) {
  std::istringstream a(here), b(ours);
  std::string la, lb;
  for (int n = 1;; ++n) {
    const bool more_a = static_cast<bool>(std::getline(a, la));
    const bool more_b = static_cast<bool>(std::getline(b, lb));
    if (!more_a && !more_b) return "the same text";
    if (!more_a) la = "(end of file)";
    if (!more_b) lb = "(end of file)";
    if (la != lb || !more_a || !more_b)
      return fmt::format("line {}: '{}' here, '{}' in this batch's", n, la, lb);
  }
}

// A run folder holds this batch's run if it holds nothing yet or the mission.yaml of the
// same mission, scenario and seed.
void check_run_folder(const Job& j, const std::string& mission_yaml, const fs::path& out) {
  const fs::path file = j.dir / "mission.yaml";
  if (!fs::exists(file)) return;
  const std::string here = read_text(file);
  if (here == mission_yaml) return;
  throw std::invalid_argument(fmt::format(
      "{}: the folder holds a run of another mission ({}); give another --out, or remove {} "
      "to start this batch afresh",
      file.string(), first_difference(here, mission_yaml), out.string()));
}

// The output folder exists and takes files, or the reason it does not.
void check_writable(const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    throw std::invalid_argument(
        fmt::format("--out {}: cannot create the folder: {}", out.string(), ec.message()));
  }
  const fs::path probe = out / ".batch-write-check";
  try {
    skyobs::util::write_file_atomically(probe, "");
  } catch (const std::exception& e) {
    throw std::invalid_argument(fmt::format("--out {}: {}", out.string(), e.what()));
  }
  fs::remove(probe, ec);
}

// The machine, as the figures of docs/results name it: the CPU's model and the instruction
// sets the build may use, and its cores.
json machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model, flags;
  while (std::getline(in, line) && (model.empty() || flags.empty())) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (key == "model name" && model.empty()) model = value;
    if (key == "flags" && flags.empty()) flags = " " + value + " ";
  }
  json have = json::array();
  for (const char* f : {"avx2", "fma", "avx512f"}) {
    if (flags.find(std::string(" ") + f + " ") != std::string::npos) have.push_back(f);
  }
  return {{"cpu", model}, {"flags", have}, {"cores", sysconf(_SC_NPROCESSORS_ONLN)}};
}

// CLI11's range check prints the range of a double; this names the option's meaning.
CLI::Validator at_least_one(const char* what) {
  return CLI::Validator(
      [what](std::string& v) {
        long long n = 0;
        std::size_t used = 0;
        try {
          n = std::stoll(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != v.size() || used == 0) return fmt::format("'{}': not a whole number", v);
        if (n < 1) return fmt::format("{}: expected at least 1 {}", v, what);
        return std::string();
      },
      "INT >= 1");
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

void bar(std::size_t done, std::size_t total, std::size_t failed, double elapsed, bool tty) {
  constexpr int kWidth = 30;
  const int fill = total ? static_cast<int>(kWidth * done / total) : kWidth;
  const double eta = done ? elapsed / done * (total - done) : 0.0;
  std::fprintf(stderr, "%sbatch [%s%s] %zu/%zu runs%s  %.0f s, eta %.0f s%s", tty ? "\r" : "",
               std::string(fill, '#').c_str(), std::string(kWidth - fill, '.').c_str(), done, total,
               failed ? fmt::format(", {} FAILED", failed).c_str() : "", elapsed, eta,
               tty ? "" : "\n");
  std::fflush(stderr);
}

// Mean and std over runs, NaN left out (figure_stats); one run has a std of 0 here.
json mean_std(const std::vector<double>& v) {
  const skyobs::mission::FigureStats s = skyobs::mission::figure_stats(v);
  return {{"mean", skyobs::util::json_number(s.mean)},
          {"std", skyobs::util::json_number(s.n == 1 ? 0.0 : s.std)},
          {"n", s.n}};
}

double num(const json& v) {
  return v.is_number() ? v.get<double>() : NAN;
}

// Mean and std over runs, per iteration and at the end, per scenario; each scenario's
// failed runs with their errors ("runs" counts the runs that have a report).
json aggregate(const std::vector<std::string>& scenarios,
               std::map<std::string, std::vector<json>> reports,
               const std::map<std::string, std::vector<Failure>>& failures) {
  json out = json::object();
  for (const std::string& scenario : scenarios) {
    const std::vector<json>& runs = reports[scenario];
    json s;
    s["runs"] = runs.size();
    json failed = json::array();
    if (const auto f = failures.find(scenario); f != failures.end()) {
      for (const Failure& x : f->second) {
        failed.push_back({{"seed", x.seed}, {"error", x.error}, {"log", x.log}});
      }
    }
    s["failed"] = failed;
    std::map<double, std::map<std::string, std::vector<double>>> per_t;
    // Fig. 1.13: per iteration, the runs' errors at each time ahead along the plans.
    std::map<double, std::vector<std::vector<double>>> ahead_t;
    double ahead_dt = NAN;
    std::vector<double> battery, box, rmse100, snd100, snd_predictive100;
    for (const json& r : runs) {
      for (const json& it : r.at("iterations")) {
        auto& m = per_t[it.at("t").get<double>()];
        // (A report of an earlier build may lack the predictive SND: NaN, left out.)
        for (const char* key :
             {"rmse_w", "std_mean", "snd_mean", "snd_std", "snd_predictive_std"}) {
          m[key].push_back(num(it.value(key, json())));
        }
        double alt = 0, bat = 0;
        for (const json& z : it.at("altitude")) alt += num(z) / it.at("altitude").size();
        for (const json& b : it.at("battery")) bat += num(b) / it.at("battery").size();
        m["altitude"].push_back(alt);
        m["battery"].push_back(bat);
        if (it.contains("error_ahead_w")) {
          auto& a = ahead_t[it.at("t").get<double>()];
          const json& e = it["error_ahead_w"];
          ahead_dt = num(it.value("error_ahead_dt", json()));
          if (a.size() < e.size()) a.resize(e.size());
          for (std::size_t k = 0; k < e.size(); ++k) a[k].push_back(num(e[k]));
        }
      }
      battery.push_back(num(r.at("summary").at("final_battery_mean")));
      box.push_back(num(r.at("summary").at("box_rmse_w")));
      rmse100.push_back(num(r.at("summary").at("rmse_w_after_100s")));
      snd100.push_back(num(r.at("summary").at("snd_std_after_100s")));
      snd_predictive100.push_back(
          num(r.at("summary").value("snd_predictive_std_after_100s", json())));
    }
    json its = json::array();
    for (const auto& [t, m] : per_t) {
      json it = {{"t", t}};
      for (const auto& [key, v] : m) it[key] = mean_std(v);
      if (const auto a = ahead_t.find(t); a != ahead_t.end()) {
        json e = json::array();
        for (const auto& v : a->second) e.push_back(mean_std(v));
        it["error_ahead_w"] = e;
        it["error_ahead_dt"] = skyobs::util::json_number(ahead_dt);
      }
      its.push_back(it);
    }
    s["iterations"] = its;
    s["final_battery"] = battery;
    s["box_rmse_w"] = box;
    s["final_battery_stats"] = mean_std(battery);
    s["box_rmse_w_stats"] = mean_std(box);
    s["rmse_w_after_100s"] = mean_std(rmse100);
    s["snd_std_after_100s"] = mean_std(snd100);
    s["snd_predictive_std_after_100s"] = mean_std(snd_predictive100);
    out[scenario] = s;
  }
  return out;
}

std::string summary(const json& agg) {
  std::ostringstream os;
  os << "skyobs batch: comparisons across scenarios (mean +- std over runs)\n";
  for (const auto& [name, s] : agg.items()) {
    os << fmt::format(
        "  {:<10} runs {:>3}{}  battery left {:.2f} +- {:.2f} %  box RMSE w {:.3f} +- {:.3f} m/s  "
        "RMSE w after 100 s {:.3f}  snd std {:.3f} (predictive {:.3f})\n",
        name, s.at("runs").get<int>(),
        s.at("failed").empty() ? "" : fmt::format(" ({} failed)", s.at("failed").size()),
        100 * num(s["final_battery_stats"]["mean"]), 100 * num(s["final_battery_stats"]["std"]),
        num(s["box_rmse_w_stats"]["mean"]), num(s["box_rmse_w_stats"]["std"]),
        num(s["rmse_w_after_100s"]["mean"]), num(s["snd_std_after_100s"]["mean"]),
        num(s["snd_predictive_std_after_100s"]["mean"]));
  }
  return os.str();
}

int command_main(int argc, char** argv) {
  int runs = 3, jobs = 2;
  std::uint64_t first_seed = 1;
  std::string scenarios = "all,no-info,no-energy", out = "out/batch", config;
  std::optional<double> duration;
  std::optional<int> uavs;
  bool figures = true;
  CLI::App app{"skyobs batch: seeds x scenarios of the cloud mission, in parallel, resumable"};
  app.add_option("--runs", runs, "seeds per scenario")
      ->check(at_least_one("run per scenario"))
      ->capture_default_str();
  app.add_option("--first-seed", first_seed, "seeds are first-seed .. first-seed + runs - 1")
      ->capture_default_str();
  app.add_option("--scenarios", scenarios, "comma-separated")->capture_default_str();
  app.add_option("--jobs", jobs, "missions at once")
      ->check(at_least_one("mission at once"))
      ->capture_default_str();
  app.add_option("--out", out, "output folder")->capture_default_str();
  app.add_option("--config", config, "mission file (default: skyobs cloud's)");
  app.add_option("--duration", duration, "[s] override the file's duration");
  app.add_option("--uavs", uavs, "override the file's fleet size");
  app.add_flag("!--no-figures", figures, "skip the comparison figures");
  CLI11_PARSE(app, argc, argv);

  // Every check before the first run: the mission as each run will read it, the folder.
  using skyobs::mission::CloudMissionConfig;
  const std::string file =
      config.empty() ? std::string(SKYOBS_SOURCE_DIR) + "/launch/missions/cloud.yaml" : config;
  CloudMissionConfig base = skyobs::mission::load_cloud_mission_config(file);
  if (duration) base.duration_s = *duration;
  if (uavs) base.num_uavs = *uavs;
  base.validate("command line");
  const std::vector<std::string> names = split(scenarios);
  if (names.empty()) throw std::invalid_argument("--scenarios '" + scenarios + "': no scenario");
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (names[k] == names[i]) {
        throw std::invalid_argument("--scenarios '" + scenarios + "': '" + names[i] + "' twice");
      }
    }
  }
  std::vector<Job> todo, all;
  for (const std::string& s : names) {
    CloudMissionConfig run = base;
    run.scenario = skyobs::mission::scenario_from_string(s);  // a bad name stops it here
    for (int k = 0; k < runs; ++k) {
      const std::uint64_t seed = first_seed + k;
      Job j{s, seed, fs::path(out) / s / fmt::format("seed-{}", seed)};
      run.seed = seed;
      check_run_folder(j, skyobs::mission::to_yaml(run), out);
      all.push_back(j);
      if (!fs::exists(j.dir / "report.json")) todo.push_back(j);  // resumable
    }
  }
  check_writable(out);
  const std::string cloud = skyobs::util::self_dir() + "/skyobs-cloud";
  const bool tty = isatty(STDERR_FILENO);
  std::fprintf(stderr, "batch: %zu runs, %zu already done, %d at once -> %s\n", all.size(),
               all.size() - todo.size(), jobs, out.c_str());
  const std::atomic<int>& interrupt = skyobs::util::interrupt_flag();  // SIGINT, SIGTERM
  const auto t0 = Clock::now();
  std::map<pid_t, Job> running;
  std::vector<Job> interrupted;
  bool stopping = false;
  std::deque<Job> queue(todo.begin(), todo.end());
  std::size_t done = all.size() - todo.size(), failed = 0;
  std::map<std::string, std::vector<Failure>> failures;
  bar(done, all.size(), failed, 0.0, tty);
  while (!queue.empty() || !running.empty()) {
    if (interrupt.load() != 0 && !stopping) {
      stopping = true;
      queue.clear();
      for (const auto& [pid, j] : running) ::kill(pid, SIGTERM);
    }
    while (!stopping && !queue.empty() && static_cast<int>(running.size()) < jobs) {
      Job j = queue.front();
      queue.pop_front();
      fs::create_directories(j.dir);
      std::vector<std::string> args = {cloud,          "--scenario",           j.scenario,
                                       "--seed",       std::to_string(j.seed), "--out",
                                       j.dir.string(), "--no-figures"};
      if (!config.empty()) args.insert(args.end(), {"--config", config});
      if (duration) args.insert(args.end(), {"--duration", fmt::format("{}", *duration)});
      if (uavs) args.insert(args.end(), {"--uavs", std::to_string(*uavs)});
      running[skyobs::util::spawn(args, (j.dir / "cloud.log").string())] = j;
    }
    // Polled, so that a signal that comes between the check above and the wait is seen
    // within 50 ms rather than when a run ends.
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      usleep(50000);
      continue;
    }
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    if (stopping && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      interrupted.push_back(it->second);
      std::ofstream(it->second.dir / "cloud.log", std::ios::app)
          << "batch: interrupted (" << strsignal(interrupt.load())
          << "): this run is incomplete; the same batch command runs it again\n";
      running.erase(it);
      continue;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      ++failed;
      const Job& j = it->second;
      const fs::path log = j.dir / "cloud.log";
      const std::string said = last_line(log);
      failures[j.scenario].push_back(
          {j.seed, skyobs::util::describe_status(status) + (said.empty() ? "" : ": " + said),
           log.string()});
    }
    ++done;
    running.erase(it);
    bar(done, all.size(), failed, std::chrono::duration<double>(Clock::now() - t0).count(), tty);
  }
  if (tty) std::fprintf(stderr, "\n");
  if (stopping) {
    std::cerr << fmt::format(
        "batch: interrupted ({}): {} of {} runs done, {} stopped (see their cloud.log); no "
        "batch.json written; the same command resumes the batch\n",
        strsignal(interrupt.load()), done, all.size(), interrupted.size());
    return 128 + interrupt.load();
  }

  std::map<std::string, std::vector<json>> reports;
  for (const Job& j : all) {
    std::ifstream in(j.dir / "report.json");
    if (in) reports[j.scenario].push_back(json::parse(in));
  }
  json agg = aggregate(names, reports, failures);
  // Each scenario's figures with their standard errors and the thesis' values, and the
  // comparisons across scenarios (skyobs/sim/missions/batch_comparison.hpp).
  const json comparison = skyobs::mission::compare_scenarios(reports);
  for (const auto& [scenario, c] : comparison.items()) {
    if (agg.contains(scenario)) agg[scenario].update(c);
  }
  skyobs::util::write_file_atomically(fs::path(out) / "batch.json", agg.dump(1) + "\n");
  // How and where it ran, apart from the results (batch.json is the same bytes whoever ran
  // the runs, resumed or not): one entry per invocation, the earlier ones kept, so that
  // tools/cloud-results names the machines with the figures.
  std::string command = "skyobs batch";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  const fs::path info_file = fs::path(out) / "batch_info.json";
  json info = json::parse(read_text(info_file), nullptr, /*allow_exceptions=*/false);
  if (!info.is_object() || !info.contains("invocations") || !info["invocations"].is_array()) {
    info = {{"invocations", json::array()}};
  }
  info["invocations"].push_back(
      {{"command", command},
       {"machine", machine()},
       {"runs", todo.size()},
       {"wall_s", std::chrono::duration<double>(Clock::now() - t0).count()}});
  skyobs::util::write_file_atomically(info_file, info.dump(1) + "\n");
  const std::string text = summary(agg) + skyobs::mission::comparison_table(comparison);
  skyobs::util::write_file_atomically(fs::path(out) / "summary.txt", text);
  std::cout << text;
  if (figures) {
    const std::string cmd =
        fmt::format("/usr/bin/python3 '{}/plot_batch.py' '{}'", skyobs::util::self_dir(), out);
    if (std::system(cmd.c_str()) != 0) std::cerr << "batch: the figures failed (" << cmd << ")\n";
  }
  std::cout << "batch: " << (fs::path(out) / "batch.json").string() << "\n";
  if (failed) {
    std::cerr << "batch: " << failed << " run(s) failed (in batch.json); see:\n";
    for (const auto& [scenario, list] : failures) {
      for (const Failure& f : list) std::cerr << "  " << f.log << ": " << f.error << "\n";
    }
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("batch", command_main, argc, argv, 2);
}
