// SPDX-License-Identifier: MIT
#include "dsaam/apps/cli.hpp"

#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <cinttypes>
#include <cstdio>
#include <deque>
#include <iostream>
#include <sstream>

#include "dsaam/apps/planets.hpp"
#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/system.hpp"

namespace dsaam::apps {
namespace {

struct CpuTimes {
  double user_s, sys_s;
};
CpuTimes cpu_times() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  auto sec = [](const timeval& tv) { return static_cast<double>(tv.tv_sec) + tv.tv_usec * 1e-6; };
  return {sec(ru.ru_utime), sec(ru.ru_stime)};
}

std::vector<int> parse_cpus(const std::string& list) {
  std::vector<int> cpus;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) cpus.push_back(std::stoi(item));
  return cpus;
}

int cmd_run(const std::string& path, const std::string& executor, int spin, int yield,
            const std::string& cpus) {
  const TopologySpec spec = load_topology(path);
  System sys;
  std::deque<SyntheticState> states;
  for (const auto& n : spec.nodes) {
    states.emplace_back();
    declare_synthetic_node(sys.add_node(n.name), spec, states.back());
  }
  RunOptions opt;
  opt.stop = spec.stop;
  opt.executor = parse_executor(executor);
  opt.wait.spin = spin;
  opt.wait.yield = yield;
  opt.cpus = parse_cpus(cpus);
  const RunStats st = sys.run(opt);
  for (std::size_t i = 0; i < sys.nodes().size(); ++i)
    std::cout << node_line(*sys.nodes()[i], states[i]) << "\n";
  std::printf("total messages=%" PRIu64 " queue_entries=%" PRIu64 " wall_s=%.3f messages/s=%.0f\n",
              st.messages, st.queue_entries, st.wall_s,
              st.wall_s > 0 ? static_cast<double>(st.messages) / st.wall_s : 0.0);
  return 0;
}

int cmd_planets(Time stop, std::size_t queue, const std::string& executor, int spin, int yield,
                const std::string& cpus) {
  System sys;
  std::vector<PlanetState> states(kBodies.size());
  for (std::size_t i = 0; i < kBodies.size(); ++i)
    declare_planet_node(sys.add_node(body_name(kBodies[i])), kBodies[i], queue, states[i]);
  RunOptions opt;
  opt.stop = stop;
  opt.executor = parse_executor(executor);
  opt.wait.spin = spin;
  opt.wait.yield = yield;
  opt.cpus = parse_cpus(cpus);
  std::printf("planets: 4 bodies, 8 flows, stop=%" PRId64 " ticks, queue=%zu, executor=%s\n", stop,
              queue, to_string(opt.executor));
  const CpuTimes c0 = cpu_times();
  const RunStats st = sys.run(opt);
  const CpuTimes c1 = cpu_times();
  for (const auto& s : states) std::cout << planet_line(s) << "\n";
  std::printf("final state digest: %016" PRIx64 "\n", planets_digest(states));
  std::printf("wall_s: %.3f user_s: %.3f sys_s: %.3f\n", st.wall_s, c1.user_s - c0.user_s,
              c1.sys_s - c0.sys_s);
  std::printf("messages: %" PRIu64 " queue_entries: %" PRIu64 "\n", st.messages, st.queue_entries);
  std::printf("messages/s: %.0f\n", st.wall_s > 0 ? static_cast<double>(st.messages) / st.wall_s : 0.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DSAAM: decentralised time management for distributed simulations", "dsaam"};
  app.require_subcommand(1);

  std::string executor = "threads";
  int spin = WaitPolicy{}.spin;
  int yield = WaitPolicy{}.yield;
  std::string cpus;
  auto add_exec = [&](CLI::App* sub) {
    sub->add_option("--executor", executor, "threads (one per node) or single")
        ->check(CLI::IsMember({"threads", "single"}));
    sub->add_option("--spin", spin, "[iterations] pause-spins of a blocked thread");
    sub->add_option("--yield", yield, "[iterations] sched_yield calls after spinning, before sleeping");
    sub->add_option("--cpus", cpus, "pin node threads to these CPUs, e.g. 0,1");
  };

  std::string topo_path;
  auto* run = app.add_subcommand("run", "run a topology YAML with synthetic work");
  run->add_option("topology", topo_path, "topology file")->required();
  add_exec(run);

  Time stop = 100000;
  std::size_t queue = 3;
  auto* planets = app.add_subcommand("planets", "the planets benchmark of thesis appendix 2.A");
  planets->add_option("--stop", stop, "[ticks] stop time")->check(CLI::PositiveNumber);
  planets->add_option("--queue", queue, "sink buffer size")->check(CLI::PositiveNumber);
  add_exec(planets);

  std::uint64_t seed = 0;
  Time gen_stop = 200;
  auto* gen = app.add_subcommand("generate", "print a random well-formed topology");
  gen->add_option("--seed", seed, "generator seed")->required();
  gen->add_option("--stop", gen_stop, "stop time")->check(CLI::PositiveNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*run) return cmd_run(topo_path, executor, spin, yield, cpus);
    if (*planets) return cmd_planets(stop, queue, executor, spin, yield, cpus);
    if (*gen) {
      GenerateOptions go;
      go.stop = gen_stop;
      std::cout << to_yaml(generate_topology(seed, go));
      return 0;
    }
  } catch (const std::exception& e) {
    std::cerr << "dsaam: " << e.what() << "\n";
    return 1;
  }
  return 2;
}

}  // namespace dsaam::apps
