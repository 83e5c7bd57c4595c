// SPDX-License-Identifier: MIT
// `skyobs cloud`: the cloud mission of thesis 1.4 end to end (firmware, sim, GP mapper,
// planner under DSAAM), its LCM log, report, summary and figures. See README.md.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dsaam/identity.hpp"
#include "dsaam/pacing.hpp"
#include "dsaam/transport_cli.hpp"
#include "dsaam/transports.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/sim/missions/cloud_mission.hpp"
#include "skyobs/sim/missions/cloud_report.hpp"
#include "skyobs/sim/missions/cloud_run.hpp"
#include "skyobs/util/atomic_file.hpp"
#include "skyobs/util/process.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace skyobs::mission;

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Prints "cloud: plan 12/30  t = 120/300 s  21.3 s" on stderr: in place on a terminal,
// one line per tenth of the mission otherwise (CI logs).
class Progress {
 public:
  Progress(std::size_t plans, double duration_s)
      : plans_(plans), duration_s_(duration_s), tty_(isatty(STDERR_FILENO)), t0_(Clock::now()) {}
  void operator()(std::int64_t utime) {
    std::lock_guard<std::mutex> lock(mu_);
    ++done_;
    const double t = 1e-6 * utime;
    const int tenth = plans_ ? static_cast<int>(10 * done_ / plans_) : 10;
    if (!tty_ && tenth == last_tenth_ && done_ != plans_) return;
    last_tenth_ = tenth;
    std::fprintf(stderr, "%scloud: plan %zu/%zu  t = %.0f/%.0f s  %.1f s wall%s", tty_ ? "\r" : "",
                 done_, plans_, t, duration_s_, since(t0_), tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void end() {
    if (tty_ && done_ > 0) std::fprintf(stderr, "\n");
  }

 private:
  std::mutex mu_;
  std::size_t plans_, done_ = 0;
  double duration_s_;
  bool tty_;
  int last_tenth_ = -1;
  Clock::time_point t0_;
};

std::string default_config() {
  return std::string(SKYOBS_SOURCE_DIR) + "/launch/missions/cloud.yaml";
}

// A transport of one node per process that the command offers: those of the build that
// need no service of their own, since the command starts everything a run needs.
struct NodeTransport {
  std::string name;
  std::unique_ptr<dsaam::TransportConfig> config;
  // Where the run meets: as given, else one of its own, so that missions running at once
  // never hear each other.
  CLI::Option* channel = nullptr;
};

struct Options {
  std::string config = default_config();
  std::string scenario, transport, executor = "threads", out = "out/cloud";
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  std::optional<int> uavs;
  std::vector<NodeTransport> node_transports;
  bool figures = true;
  std::string parts;  // the nodes ran by hand and wrote their parts there
  std::string realtime = "off";
  dsaam::PacingOptions pacing;

  // The chosen transport of one node per process, meeting where the run does; nullptr for
  // the in-process one.
  dsaam::TransportConfig* node_config() {
    for (NodeTransport& t : node_transports) {
      if (t.name != transport) continue;
      if (t.channel->count() == 0)
        t.config->use_private_channel(static_cast<std::uint64_t>(getpid()));
      return t.config.get();
    }
    return nullptr;
  }
};

// The run of the mission's nodes started one per process (`skyobs node NAME --out DIR`,
// by hand or by run_processes): each node's part of the log and its figures, from DIR. A part
// missing, or of another mission (its topology or its configuration), is an error naming it.
// A paced node's timing (its NAME.json "realtime") goes to `realtime`, one entry per node.
CloudRunOutput merge_node_parts(CloudMission& mission, const fs::path& dir, json* realtime) {
  const dsaam::Topology topology = cloud_topology(mission);
  const std::uint64_t id = dsaam::topology_id(topology);
  const std::uint64_t config_id = dsaam::hash_name(to_yaml(mission.config()));
  CloudRunOutput run;
  std::vector<std::vector<LogEvent>> logs;
  for (const std::string& name : mission.node_names()) {
    const fs::path part = dir / (name + ".lcm"), figures = dir / (name + ".json");
    if (!fs::exists(part) || !fs::exists(figures))
      throw std::runtime_error(
          fmt::format("{}: no part of node '{}' ({}.lcm and {}.json, which "
                      "`skyobs node {} --out {}` writes)",
                      dir.string(), name, name, name, name, dir.string()));
    std::ifstream in(figures);
    const json t = json::parse(in);
    if (t.at("topology_id").get<std::uint64_t>() != id)
      throw std::runtime_error(
          fmt::format("{}: node '{}' ran another mission (topology {:016x}, "
                      "this one {:016x})",
                      figures.string(), name, t.at("topology_id").get<std::uint64_t>(), id));
    if (t.value("config_id", std::uint64_t{0}) != config_id)
      throw std::runtime_error(
          fmt::format("{}: node '{}' ran another configuration of this mission ({:016x}, this "
                      "one {:016x}): another seed, scenario or duration?",
                      figures.string(), name, t.value("config_id", std::uint64_t{0}), config_id));
    logs.push_back(read_lcm_log(part.string()));
    run.ground_station.gp_fit_s += t.at("gp_fit_s").get<double>();
    run.ground_station.planning_s += t.at("planning_s").get<double>();
    run.messages += t.at("messages").get<std::uint64_t>();
    run.wall_s = std::max(run.wall_s, t.at("wall_s").get<double>());
    if (t.contains("realtime")) realtime->push_back(t.at("realtime"));
  }
  run.log = merge_parts(topology, std::move(logs));
  return run;
}

// A run cut short (interrupted, or a node lost): the log of what was flown and partial.json
// saying so, instead of a report (report.json is the mark of a whole run, which `skyobs
// batch` resumes on; an earlier run's in the same folder is removed).
void write_partial_outputs(const fs::path& out_dir, const std::vector<LogEvent>& log,
                           const std::string& why, double stopped_at_s, double duration_s,
                           bool exact) {
  fs::remove(out_dir / "report.json");
  write_lcm_log((out_dir / "log.lcm").string(), log);
  const json partial = {
      {"partial", true},          {"why", why},     {"stopped_at_s", stopped_at_s},
      {"duration_s", duration_s}, {"exact", exact}, {"log_events", log.size()}};
  skyobs::util::write_file_atomically(out_dir / "partial.json", partial.dump(1) + "\n");
}

CloudRunOutput run_processes(const Options& o, CloudMission& mission, const fs::path& out_dir,
                             dsaam::TransportConfig& transport, json* realtime) {
  const fs::path parts = out_dir / "parts";
  fs::create_directories(parts);
  std::vector<std::string> how = {"--transport", o.transport, "--realtime", o.realtime};
  for (const std::string& a : dsaam::arguments(transport.private_channel())) how.push_back(a);
  // Each node is `skyobs node NAME`, as a user would start it on any host.
  const std::string exe = skyobs::util::self_dir() + "/skyobs-node";
  std::map<std::string, pid_t> kids;
  const auto t0 = Clock::now();
  const std::atomic<int>& interrupt = skyobs::util::interrupt_flag();  // before the children
  for (const std::string& name : mission.node_names()) {
    std::vector<std::string> args = {
        exe, name, "--mission", (out_dir / "mission.yaml").string(), "--out", parts.string()};
    args.insert(args.end(), how.begin(), how.end());
    kids[name] = skyobs::util::spawn(args);
  }
  // The first node to fail stops the others at once: its peers would otherwise wait for
  // their liveness timeout to notice (seconds), then all report failing.
  // SIGINT or SIGTERM stops every node: none is left behind.
  // Each node stopped because of another says which (skyobs::util::stop_with_reason).
  const std::string failed = skyobs::util::wait_all(
      kids, std::chrono::milliseconds(3000), &interrupt,
      [&parts](const std::string& why) { skyobs::util::write_stop_reason(parts.string(), why); });
  if (!failed.empty()) {
    // The log of what every node flew before the first stopped: each streamed its flows.
    std::vector<std::string> streams;
    for (const std::string& name : mission.node_names())
      streams.push_back((parts / (name + ".stream.lcm")).string());
    dsaam::Time cut = 0;
    const std::vector<LogEvent> log = merge_partial_parts(cloud_topology(mission), streams, &cut);
    std::string kept = "; no output written";
    if (cut > 0) {
      write_partial_outputs(out_dir, log, interrupt.load() != 0 ? failed : "node " + failed,
                            cut * 1e-6, mission.config().duration_s, /*exact=*/false);
      kept = fmt::format(
          "; the log of every flow before t = {:.1f} s: {} ({} events), "
          "partial.json; no report",
          cut * 1e-6, (out_dir / "log.lcm").string(), log.size());
    }
    if (interrupt.load() != 0) throw skyobs::util::Interrupted(interrupt.load(), failed + kept);
    throw std::runtime_error("node " + failed + kept);
  }
  CloudRunOutput run = merge_node_parts(mission, parts, realtime);
  run.wall_s = since(t0);
  fs::remove_all(parts);
  return run;
}

int command_main(int argc, char** argv) {
  // SIGINT and SIGTERM stop the run cleanly from now on (a shell's background job would
  // otherwise ignore SIGINT).
  skyobs::util::interrupt_flag();
  Options o;
  const dsaam::TransportRegistry& registry = dsaam::transports();
  const auto in_process = [](const dsaam::TransportEntry& e) { return !e.per_process(); };
  const auto offered = [](const dsaam::TransportEntry& e) {
    return e.per_process() && !e.needs_service;
  };
  o.transport = registry.names(in_process).front();
  std::vector<std::string> names = registry.names(in_process);
  std::string per_process;
  for (const std::string& name : registry.names(offered)) {
    o.node_transports.push_back({name, registry.at(name).configure(), nullptr});
    names.push_back(name);
    per_process += (per_process.empty() ? "" : " | ") + name;
  }
  CLI::App app{"skyobs cloud: the cloud mapping mission (thesis 1.4), SITL end to end"};
  app.add_option("--config", o.config, "mission file")->capture_default_str();
  app.add_option("--scenario", o.scenario, "all | no-info | no-energy (default: the file's)");
  app.add_option("--seed", o.seed, "mission seed (default: the file's)");
  app.add_option("--duration", o.duration, "[s] simulated time (default: the file's)");
  app.add_option("--uavs", o.uavs, "fleet size (default: the file's)");
  app.add_option("--transport", o.transport,
                 o.transport + " (one process) | " + per_process + " (one process per node)")
      ->check(dsaam::transport_names(names, "skyobs cloud runs over"))
      ->capture_default_str();
  app.add_option("--executor", o.executor, "inproc: threads | single")
      ->check(CLI::IsMember({"threads", "single"}))
      ->capture_default_str();
  for (NodeTransport& t : o.node_transports) {
    t.channel = dsaam::add_transport_option(app, t.config->private_channel());
  }
  app.add_option("--out", o.out, "output folder")->capture_default_str();
  app.add_option("--parts", o.parts,
                 "merge the parts that `skyobs node NAME --out DIR` wrote in DIR, one per node, "
                 "instead of running the mission");
  app.add_option("--realtime", o.realtime,
                 "pace at FACTOR x wall time (1: real time, 0.5: half speed; the same bits when "
                 "nothing is late); off: as fast as possible")
      ->capture_default_str();
  app.add_flag("!--no-figures", o.figures, "skip the matplotlib figures");
  CLI11_PARSE(app, argc, argv);
  if (o.realtime != "off") o.pacing.factor = dsaam::parse_pacing_factor(o.realtime);

  CloudMissionConfig config = load_cloud_mission_config(o.config);
  if (!o.scenario.empty()) config.scenario = scenario_from_string(o.scenario);
  if (o.seed) config.seed = *o.seed;
  if (o.duration) config.duration_s = *o.duration;
  if (o.uavs) config.num_uavs = *o.uavs;
  config.validate("command line");
  CloudMission mission(config);
  dsaam::TransportConfig* node_config = o.node_config();

  const auto t0 = Clock::now();
  const fs::path out_dir(o.out);
  fs::create_directories(out_dir / "figures");
  skyobs::util::write_file_atomically(out_dir / "mission.yaml", to_yaml(config));
  std::cerr << fmt::format("cloud: scenario {}, seed {}, {} UAVs, {} s, transport {} -> {}\n",
                           to_string(config.scenario), config.seed, config.num_uavs,
                           config.duration_s, o.transport, out_dir.string());

  CloudRunOutput run;
  json realtime = json::array();  // the nodes' timing against the wall clock, when paced
  if (!o.parts.empty()) {
    run = merge_node_parts(mission, o.parts, &realtime);
  } else if (node_config) {
    run = run_processes(o, mission, out_dir, *node_config, &realtime);
  } else {
    Progress progress(mission.plan_times().size(), config.duration_s);
    const std::atomic<int>& interrupt = skyobs::util::interrupt_flag();
    run = run_cloud_in_process(
        mission, dsaam::parse_executor(o.executor), [&progress](std::int64_t t) { progress(t); },
        o.pacing, &interrupt);
    progress.end();
    if (run.stopped_at != dsaam::kTimeMax) {
      write_partial_outputs(
          out_dir, run.log, std::string("interrupted (") + strsignal(interrupt.load()) + ")",
          static_cast<double>(run.stopped_at / 1000000), config.duration_s, run.stop_exact);
      throw skyobs::util::Interrupted(
          interrupt.load(),
          fmt::format("interrupted ({}) at t = {:.0f} s of {:.0f} s: {} written (the log of "
                      "the part flown{}), no report",
                      strsignal(interrupt.load()), static_cast<double>(run.stopped_at / 1000000),
                      config.duration_s, (out_dir / "partial.json").string(),
                      run.stop_exact ? ", exactly a mission of that duration" : ""));
    }
    if (run.timing.factor > 0) {
      realtime.push_back(json::parse(run.timing.to_json()));
      std::cerr << run.timing.summary();
    }
  }
  write_lcm_log((out_dir / "log.lcm").string(), run.log);
  fs::remove(out_dir / "partial.json");  // an earlier, interrupted run's

  const auto t_report = Clock::now();
  const json report = compute_cloud_report(config, mission.headings(), *mission.wind(), run.log);
  skyobs::util::write_file_atomically(out_dir / "report.json", report.dump(1) + "\n");
  const double report_s = since(t_report);

  json timing = {
      {"transport", o.transport},
      {"executor", node_config || !o.parts.empty() ? "one process per node" : o.executor},
      {"run_s", run.wall_s},
      {"gp_fit_s", run.ground_station.gp_fit_s},
      {"planning_s", run.ground_station.planning_s},
      {"simulation_s",
       std::max(0.0, run.wall_s - run.ground_station.gp_fit_s - run.ground_station.planning_s)},
      {"report_s", report_s},
      {"messages", run.messages},
      {"hardware_threads", std::thread::hardware_concurrency()}};
  // Paced: the timing of the run (in process) or of each node's process, against the wall
  // clock: on time, late and dropped messages per flow, lateness, start skew.
  if (!realtime.empty()) timing["realtime"] = realtime.size() == 1 ? realtime[0] : realtime;
  timing["wall_s"] = since(t0);
  timing["real_time_factor"] = config.duration_s / timing["wall_s"].get<double>();

  if (o.figures) {
    const auto t_fig = Clock::now();
    const std::string cmd = fmt::format("/usr/bin/python3 '{}/plot_cloud.py' '{}'",
                                        skyobs::util::self_dir(), out_dir.string());
    if (std::system(cmd.c_str()) != 0) {
      std::cerr << "cloud: the figures failed (" << cmd << "); the report is complete\n";
    }
    timing["figures_s"] = since(t_fig);
  }
  skyobs::util::write_file_atomically(out_dir / "timing.json", timing.dump(1) + "\n");
  const std::string summary = cloud_summary(report, timing);
  skyobs::util::write_file_atomically(out_dir / "summary.txt", summary);
  std::cout << summary << "log: " << (out_dir / "log.lcm").string() << " (" << run.log.size()
            << " events)\n"
            << "report: " << (out_dir / "report.json").string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("cloud", command_main, argc, argv, 1);
}
