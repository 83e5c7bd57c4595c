// SPDX-License-Identifier: MIT
#include "dsaam/apps/cli.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "dsaam/apps/planets.hpp"
#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/identity.hpp"
#include "dsaam/log.hpp"
#include "dsaam/system.hpp"
#include "dsaam/transport_cli.hpp"
#include "dsaam/transports.hpp"

namespace dsaam::apps {
namespace {

// ---------------------------------------------------------------- workloads

// A system to run: the synthetic nodes of a topology file, or the planets. It declares all
// its nodes (so every process sees the whole topology) and prints each node's result.
class Workload {
 public:
  virtual ~Workload() = default;
  virtual std::vector<std::string> node_names() const = 0;
  virtual void declare(Node& node, std::size_t i) = 0;
  virtual Time stop() const = 0;
  /// What the processes of one run must agree on besides the topology (the data each node
  /// computes from): its hash is the run's RunIdentity::config.
  virtual std::string identity() const = 0;
  /// Lines a node prints as its result (in process and in its own process alike).
  virtual std::vector<std::string> result(std::size_t i, const Node& node) const = 0;
  /// Everything after the per-node results, given the result lines of all nodes.
  virtual void summary(const std::vector<std::vector<std::string>>&) const {}
};

class SyntheticWorkload final : public Workload {
 public:
  explicit SyntheticWorkload(TopologySpec spec)
      : spec_(std::move(spec)), states_(spec_.nodes.size()) {}
  std::vector<std::string> node_names() const override {
    std::vector<std::string> n;
    for (const auto& s : spec_.nodes) n.push_back(s.name);
    return n;
  }
  std::string identity() const override { return to_yaml(spec_); }
  void declare(Node& node, std::size_t i) override {
    declare_synthetic_node(node, spec_, states_[i]);
  }
  Time stop() const override { return spec_.stop; }
  std::vector<std::string> result(std::size_t i, const Node& node) const override {
    return {node_line(node, states_[i])};
  }

 private:
  TopologySpec spec_;
  std::deque<SyntheticState> states_;
};

class PlanetsWorkload final : public Workload {
 public:
  PlanetsWorkload(Time stop, std::size_t queue)
      : stop_(stop), queue_(queue), states_(kBodies.size()) {}
  std::vector<std::string> node_names() const override {
    std::vector<std::string> n;
    for (Body b : kBodies) n.push_back(body_name(b));
    return n;
  }
  void declare(Node& node, std::size_t i) override {
    declare_planet_node(node, kBodies[i], queue_, states_[i]);
  }
  std::string identity() const override {
    return "planets stop " + std::to_string(stop_) + " queue " + std::to_string(queue_);
  }
  Time stop() const override { return stop_; }
  std::vector<std::string> result(std::size_t i, const Node&) const override {
    const PlanetState& s = states_[i];
    char buf[256];  // hex floats: exact across processes
    std::snprintf(buf, sizeof buf, "planet_state %zu %" PRId64 " %a %a %a %a", i, s.t, s.pos.x,
                  s.pos.y, s.vel.x, s.vel.y);
    return {buf};
  }
  void summary(const std::vector<std::vector<std::string>>& lines) const override {
    std::vector<PlanetState> states(kBodies.size());
    for (const auto& node_lines : lines)
      for (const auto& l : node_lines) {
        std::size_t i;
        PlanetState s;
        if (std::sscanf(l.c_str(), "planet_state %zu %" SCNd64 " %la %la %la %la", &i, &s.t,
                        &s.pos.x, &s.pos.y, &s.vel.x, &s.vel.y) == 6 &&
            i < states.size()) {
          s.body = kBodies[i];
          states[i] = s;
        }
      }
    for (const auto& s : states) std::cout << planet_line(s) << "\n";
    std::printf("final state digest: %016" PRIx64 "\n", planets_digest(states));
  }

 private:
  Time stop_;
  std::size_t queue_;
  std::vector<PlanetState> states_;
};

// ---------------------------------------------------------------- options

struct Options {
  std::string executor = "threads";
  std::string transport;  // the in-process one unless told
  WaitPolicy wait;
  std::string cpus;
  PeerOptions timing;  // of every transport of one node per process
  // Real-time mode, as given (checked by pacing()).
  std::string realtime, late_policy = "block";
  std::int64_t late_tolerance_us = 0;
  std::string timing_json;  // where to write the timing of a paced run, if anywhere
  // The settings of each transport of one node per process, in the registry's order.
  std::vector<std::pair<std::string, std::unique_ptr<TransportConfig>>> configs;

  const TransportEntry& entry() const { return transports().at(transport); }
  TransportConfig& config() const {
    for (const auto& [name, c] : configs)
      if (name == transport) return *c;
    throw std::runtime_error("`node` runs over --transport " +
                             or_list(transports().names(&TransportEntry::per_process)));
  }
};

// The pacing of the command line: off without --realtime. @throws std::invalid_argument
// naming the option and its value.
PacingOptions pacing(const Options& o) {
  PacingOptions p;
  if (!o.realtime.empty()) p.factor = parse_pacing_factor(o.realtime, "--realtime");
  parse_late_policy(o.late_policy, "--late-policy");
  if (o.late_tolerance_us < 0)
    throw std::invalid_argument("--late-tolerance-us " + std::to_string(o.late_tolerance_us) +
                                ": expected >= 0");
  return p;
}

// The late policy of the command line, given to every input of `node`.
void set_late_policy(Node& node, const Options& o) {
  node.set_late_policy(parse_late_policy(o.late_policy),
                       std::chrono::microseconds(o.late_tolerance_us));
}

// The command-line arguments that give this run's pacing to a node process.
std::vector<std::string> pacing_arguments(const Options& o) {
  if (o.realtime.empty()) return {};
  return {"--realtime",          o.realtime,
          "--late-policy",       o.late_policy,
          "--late-tolerance-us", std::to_string(o.late_tolerance_us)};
}

// A node process's timing as lines its parent reads back (timing_node, timing_flow).
std::string timing_lines(const NodeTiming& n, const TimingStats& run) {
  std::ostringstream os;
  char factor[64];
  std::snprintf(factor, sizeof factor, "%a", run.factor);
  os << "timing_node " << n.node << " " << n.started << " " << n.first_event_ns << " "
     << n.first_lateness_ns << " " << n.last_event_ns << " " << run.epoch_realtime_ns << " "
     << factor << " " << run.late_threshold_s << "\n";
  for (const auto& f : n.flows)
    os << "timing_flow " << n.node << " " << f.flow << " " << (f.output ? "out" : "in") << " "
       << f.on_time << " " << f.late << " " << f.dropped << " " << f.dropped_max_ns << " "
       << f.lateness.to_text() << "\n";
  return os.str();
}

// Reads a line of timing_lines() into `stats`; false if it is not one.
bool read_timing_line(const std::string& line, TimingStats& stats) {
  std::istringstream is(line);
  std::string kind, node;
  is >> kind >> node;
  if (kind == "timing_node") {
    NodeTiming n;
    n.node = node;
    std::string factor;
    if (!(is >> n.started >> n.first_event_ns >> n.first_lateness_ns >> n.last_event_ns >>
          stats.epoch_realtime_ns >> factor >> stats.late_threshold_s))
      throw std::runtime_error("malformed timing line from a node process: " + line);
    stats.factor = std::strtod(factor.c_str(), nullptr);
    stats.nodes.push_back(n);
    return true;
  }
  if (kind == "timing_flow") {
    FlowTiming f;
    std::string dir, hist;
    if (stats.nodes.empty() || stats.nodes.back().node != node ||
        !(is >> f.flow >> dir >> f.on_time >> f.late >> f.dropped >> f.dropped_max_ns) ||
        !std::getline(is, hist) || !f.lateness.from_text(hist))
      throw std::runtime_error("malformed timing line from a node process: " + line);
    f.output = dir == "out";
    stats.nodes.back().flows.push_back(std::move(f));
    return true;
  }
  return false;
}

// The end of a paced run: its timing summary, and its JSON where asked.
void report_timing(const TimingStats& timing, const Options& o) {
  if (timing.factor <= 0) return;
  std::cout << timing.summary();
  std::cout.flush();
  if (o.timing_json.empty()) return;
  std::ofstream out(o.timing_json);
  out << timing.to_json();
  if (!out) throw std::runtime_error("--timing-json " + o.timing_json + ": cannot write it");
}

std::vector<int> parse_cpus(const std::string& list) {
  std::vector<int> cpus;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) cpus.push_back(std::stoi(item));
  return cpus;
}

struct CpuTimes {
  double user_s, sys_s;
};
CpuTimes cpu_times(int who) {
  rusage ru{};
  getrusage(who, &ru);
  auto sec = [](const timeval& tv) { return static_cast<double>(tv.tv_sec) + tv.tv_usec * 1e-6; };
  return {sec(ru.ru_utime), sec(ru.ru_stime)};
}

struct Totals {
  double wall_s = 0, user_s = 0, sys_s = 0;
  std::uint64_t messages = 0, queue_entries = 0;
  std::vector<std::vector<std::string>> lines;  // per node
  std::string transport_stats;
  TimingStats timing;
};

// ---------------------------------------------------------------- in process

Totals run_inproc(Workload& w, const Options& o) {
  System sys;
  const auto names = w.node_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    Node& n = sys.add_node(names[i]);
    w.declare(n, i);
    set_late_policy(n, o);
  }
  RunOptions ro;
  ro.pacing = pacing(o);
  ro.stop = w.stop();
  ro.executor = parse_executor(o.executor);
  ro.wait = o.wait;
  ro.cpus = parse_cpus(o.cpus);
  const CpuTimes c0 = cpu_times(RUSAGE_SELF);
  const RunStats st = sys.run(ro);
  const CpuTimes c1 = cpu_times(RUSAGE_SELF);
  Totals t;
  t.wall_s = st.wall_s;
  t.user_s = c1.user_s - c0.user_s;
  t.sys_s = c1.sys_s - c0.sys_s;
  t.messages = st.messages;
  t.queue_entries = st.queue_entries;
  t.timing = st.timing;
  for (std::size_t i = 0; i < names.size(); ++i) t.lines.push_back(w.result(i, *sys.nodes()[i]));
  return t;
}

// ---------------------------------------------------------------- one node per process

// Every node of the workload declared (so this process sees the whole topology), of which
// this process runs `me`.
struct OneNode {
  std::deque<Node> nodes;
  Topology topo;
  std::size_t me = 0;
};

OneNode declare_all(Workload& w, const std::string& name, const Options& o) {
  const auto names = w.node_names();
  OneNode one;
  one.me = names.size();
  TopologyBuilder b;
  for (std::size_t i = 0; i < names.size(); ++i) {
    one.nodes.emplace_back(names[i]);
    w.declare(one.nodes.back(), i);
    set_late_policy(one.nodes.back(), o);
    one.nodes.back().declare(b);
    if (names[i] == name) one.me = i;
  }
  if (one.me == names.size()) throw std::runtime_error("no node '" + name + "' in the topology");
  one.topo = b.build();
  return one;
}

void print_counters(const std::vector<Counter>& counters) {
  for (const auto& [key, value] : counters) std::printf(" %s=%" PRIu64, key.c_str(), value);
  std::printf("\n");
}

// Runs node `name` of the workload in this process over the chosen transport, prints the
// node's result lines, then its stats line (the run's wall time and the transport's
// counters, summed by `run`/`planets`) and the cost of this process (all its threads).
int run_node(Workload& w, const std::string& name, const Options& o) {
  PeerOptions timing = o.timing;
  timing.pacing = pacing(o);
  timing.identity.config = hash_name(w.identity());
  const std::unique_ptr<PeerTransport> tr = o.config().make(name, timing);
  OneNode one = declare_all(w, name, o);
  tr->connect(one.topo);
  Node& node = one.nodes[one.me];
  node.attach(one.topo, *tr, w.stop());
  const auto t0 = std::chrono::steady_clock::now();
  tr->run(node);
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& l : w.result(one.me, node)) std::cout << l << "\n";
  std::cout.flush();
  const CpuTimes c = cpu_times(RUSAGE_SELF);
  std::printf("stats emitted=%" PRIu64 " queue_entries=%" PRIu64 " run_s=%.6f", node.emitted(),
              node.queue_entries(), run_s);
  print_counters(tr->counters());
  std::printf("%s_process %-8s user_s=%.3f sys_s=%.3f", o.transport.c_str(), name.c_str(), c.user_s,
              c.sys_s);
  print_counters(tr->process_counters());
  std::fflush(stdout);
  if (const TimingStats ts = tr->timing(node); ts.factor > 0) {
    std::cout << timing_lines(node.timing(), ts);
    report_timing(ts, o);
  }
  return 0;
}

// ---------------------------------------------------------------- one process per node

std::string self_exe() {
  std::vector<char> buf(4096);
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  return n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : "dsaam";
}

// Spawns `dsaam node NAME ...` for every node, gathers their output in node order.
Totals run_processes(Workload& w, const std::vector<std::string>& workload_args, const Options& o,
                     bool is_skyobs) {
  const auto names = w.node_names();
  struct Child {
    pid_t pid;
    int fd;
    std::string out;
    int status = 0;
    bool done = false;
  };
  std::vector<Child> kids;
  const std::string exe = self_exe();
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& name : names) {
    std::vector<std::string> args = {exe};
    if (is_skyobs) args.push_back("dsaam");
    args.insert(args.end(), {"node", name});
    args.insert(args.end(), workload_args.begin(), workload_args.end());
    args.insert(args.end(), {"--transport", o.transport});
    for (const auto& opt : o.config().options()) {
      const auto a = arguments(opt);
      args.insert(args.end(), a.begin(), a.end());
    }
    PeerOptions timing = o.timing;
    for (const auto& opt : peer_timing_options(timing)) {
      const auto a = arguments(opt);
      args.insert(args.end(), a.begin(), a.end());
    }
    const auto paced = pacing_arguments(o);
    args.insert(args.end(), paced.begin(), paced.end());
    int pipefd[2];
    if (pipe(pipefd) != 0) throw std::runtime_error("pipe failed");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      dup2(pipefd[1], STDOUT_FILENO);
      close(pipefd[0]);
      close(pipefd[1]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(exe.c_str(), argv.data());
      _exit(127);
    }
    close(pipefd[1]);
    kids.push_back({pid, pipefd[0], {}});
  }
  // Read every child's stdout until all exit.
  std::size_t open = kids.size();
  while (open > 0) {
    std::vector<pollfd> fds;
    for (auto& k : kids)
      if (k.fd >= 0) fds.push_back({k.fd, POLLIN, 0});
    poll(fds.data(), fds.size(), 200);
    for (auto& k : kids) {
      if (k.fd < 0) continue;
      char buf[4096];
      pollfd p{k.fd, POLLIN, 0};
      if (poll(&p, 1, 0) <= 0) continue;
      const ssize_t n = read(k.fd, buf, sizeof buf);
      if (n > 0) {
        k.out.append(buf, static_cast<std::size_t>(n));
      } else {
        close(k.fd);
        k.fd = -1;
        --open;
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string failed;
  for (std::size_t i = 0; i < kids.size(); ++i) {
    waitpid(kids[i].pid, &kids[i].status, 0);
    if (!WIFEXITED(kids[i].status) || WEXITSTATUS(kids[i].status) != 0)
      failed += (failed.empty() ? "" : ", ") + names[i];
  }
  if (!failed.empty()) throw std::runtime_error("node process(es) failed: " + failed);
  Totals t;
  const CpuTimes c = cpu_times(RUSAGE_CHILDREN);
  t.user_s = c.user_s;
  t.sys_s = c.sys_s;
  std::map<std::string, std::uint64_t> sums;
  std::string per_process;
  for (auto& k : kids) {
    std::vector<std::string> lines;
    std::istringstream is(k.out);
    std::string l;
    while (std::getline(is, l)) {
      if (l.rfind("stats ", 0) == 0) {
        std::istringstream ss(l.substr(6));
        std::string kv;
        while (ss >> kv) {
          const auto eq = kv.find('=');
          const std::string key = kv.substr(0, eq), val = kv.substr(eq + 1);
          if (key == "run_s")
            t.wall_s = std::max(t.wall_s, std::stod(val));
          else
            sums[key] += std::stoull(val);
        }
      } else if (l.rfind(o.transport + "_process ", 0) == 0) {
        per_process += l + "\n";
      } else if (read_timing_line(l, t.timing) || l.rfind("timing: ", 0) == 0) {
        // the node's timing, gathered here; its own summary of it
      } else {
        lines.push_back(l);
      }
    }
    t.lines.push_back(lines);
  }
  t.messages = sums["emitted"];
  t.queue_entries = sums["queue_entries"];
  std::ostringstream ts;
  ts << o.transport << ": processes=" << kids.size() << " processes_wall_s=" << wall;
  for (const auto& [k, v] : sums)
    if (k != "emitted" && k != "queue_entries") ts << " " << k << "=" << v;
  const auto& per_message = o.entry().per_message;
  if (t.messages > 0 && !per_message.empty()) {
    ts << "\n" << o.transport << ":";
    for (const auto& [label, key] : per_message) {
      char buf[96];
      std::snprintf(buf, sizeof buf, " %s_per_message=%.3f", label.c_str(),
                    static_cast<double>(sums[key]) / static_cast<double>(t.messages));
      ts << buf;
    }
  }
  if (!per_process.empty()) ts << "\n" << per_process.substr(0, per_process.size() - 1);
  t.transport_stats = ts.str();
  return t;
}

double rate(const Totals& t) {
  return t.wall_s > 0 ? static_cast<double>(t.messages) / t.wall_s : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DSAAM: decentralised time management for distributed simulations", "dsaam"};
  app.require_subcommand(1);
  Options o;
  const TransportRegistry& registry = transports();
  const auto in_process = [](const TransportEntry& e) { return !e.per_process(); };
  o.transport = registry.names(in_process).front();
  for (const auto& e : registry.entries())
    if (e.per_process()) o.configs.emplace_back(e.name, e.configure());
  auto add_exec = [&](CLI::App* sub, bool with_transport) {
    sub->add_option("--executor", o.executor, "threads (one per node) or single")
        ->check(CLI::IsMember({"threads", "single"}));
    sub->add_option("--spin", o.wait.spin, "[iterations] pause-spins of a blocked thread");
    sub->add_option("--yield", o.wait.yield, "[iterations] sched_yield calls before sleeping");
    sub->add_option("--cpus", o.cpus, "pin node threads to these CPUs, e.g. 0,1");
    if (!with_transport) return;
    sub->add_option("--transport", o.transport,
                    or_list(registry.names(in_process)) + ", or " +
                        or_list(registry.names(&TransportEntry::per_process)) +
                        " (one process per node)")
        ->check(transport_names(registry.names()));
    for (const auto& [name, config] : o.configs)
      for (const auto& opt : config->options()) add_transport_option(*sub, opt);
    for (const auto& opt : peer_timing_options(o.timing)) add_transport_option(*sub, opt);
    sub->add_option("--realtime", o.realtime,
                    "pace simulation time to wall time: FACTOR > 0 (1 real time, 0.5 half "
                    "speed, 4 four times faster; [us] of simulation per [us] of wall time)");
    sub->add_option("--late-policy", o.late_policy,
                    "paced runs: block (wait for late messages) or drop_late (skip a message "
                    "not there by its deadline + --late-tolerance-us)");
    sub->add_option("--late-tolerance-us", o.late_tolerance_us,
                    "[us] drop_late: how long after its deadline a message is awaited");
    sub->add_option("--timing-json", o.timing_json, "paced runs: write the timing as JSON here");
  };

  std::string topo_path;
  auto* run = app.add_subcommand("run", "run a topology YAML with synthetic work");
  run->add_option("topology", topo_path, "topology file")->required();
  add_exec(run, true);

  Time stop = 100000;
  std::size_t queue = 3;
  auto* planets = app.add_subcommand("planets", "the planets benchmark of thesis appendix 2.A");
  planets->add_option("--stop", stop, "[ticks] stop time")->check(CLI::PositiveNumber);
  planets->add_option("--queue", queue, "sink buffer size")->check(CLI::PositiveNumber);
  bool print_state = false;
  planets->add_flag("--state", print_state, "also print each body's exact state (hex floats)");
  add_exec(planets, true);

  std::string node_name, node_topo;
  auto* node = app.add_subcommand(
      "node",
      "run one node of a topology (or of `planets`) in this process, over LCM, DDS or ROS 1");
  node->add_option("name", node_name, "node name")->required();
  node->add_option("topology", node_topo, "topology file, or the word planets")->required();
  node->add_option("--stop", stop, "[ticks] stop time (planets)")->check(CLI::PositiveNumber);
  node->add_option("--queue", queue, "sink buffer size (planets)")->check(CLI::PositiveNumber);
  add_exec(node, true);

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
  const std::string exe = self_exe();
  const bool is_skyobs = exe.substr(exe.rfind('/') + 1) == "skyobs";  // else the dsaam binary
  try {
    pacing(o);  // bad pacing options fail before anything starts
    if (*gen) {
      GenerateOptions go;
      go.stop = gen_stop;
      std::cout << to_yaml(generate_topology(seed, go));
      return 0;
    }
    if (*node) {
      o.config();  // a transport of one node per process
      if (node_topo == "planets") {
        PlanetsWorkload w(stop, queue);
        return run_node(w, node_name, o);
      }
      SyntheticWorkload w(load_topology(node_topo));
      return run_node(w, node_name, o);
    }
    if (*run) {
      SyntheticWorkload w(load_topology(topo_path));
      const Totals t =
          o.entry().per_process() ? run_processes(w, {topo_path}, o, is_skyobs) : run_inproc(w, o);
      for (const auto& ls : t.lines)
        for (const auto& l : ls) std::cout << l << "\n";
      if (!t.transport_stats.empty()) std::cout << t.transport_stats << "\n";
      std::printf("total messages=%" PRIu64 " queue_entries=%" PRIu64
                  " wall_s=%.3f messages/s=%.0f\n",
                  t.messages, t.queue_entries, t.wall_s, rate(t));
      std::fflush(stdout);
      report_timing(t.timing, o);
      return 0;
    }
    if (*planets) {
      const bool per_process = o.entry().per_process();
      PlanetsWorkload w(stop, queue);
      std::printf("planets: 4 bodies, 8 flows, stop=%" PRId64 " ticks, queue=%zu, %s\n", stop,
                  queue,
                  (per_process ? "transport=" + o.transport + ", one process per node"
                               : "executor=" + o.executor)
                      .c_str());
      std::fflush(stdout);
      const Totals t = per_process ? run_processes(w,
                                                   {"planets", "--stop", std::to_string(stop),
                                                    "--queue", std::to_string(queue)},
                                                   o, is_skyobs)
                                   : run_inproc(w, o);
      w.summary(t.lines);
      if (print_state)
        for (const auto& ls : t.lines)
          for (const auto& l : ls) std::cout << l << "\n";
      if (!t.transport_stats.empty()) std::cout << t.transport_stats << "\n";
      std::printf("wall_s: %.3f user_s: %.3f sys_s: %.3f\n", t.wall_s, t.user_s, t.sys_s);
      std::printf("messages: %" PRIu64 " queue_entries: %" PRIu64 "\n", t.messages,
                  t.queue_entries);
      std::printf("messages/s: %.0f\n", rate(t));
      std::fflush(stdout);
      report_timing(t.timing, o);
      return 0;
    }
  } catch (const std::exception& e) {
    dsaam::log_line(std::string("dsaam: ") + e.what());
    return 1;
  }
  return 2;
}

}  // namespace dsaam::apps
