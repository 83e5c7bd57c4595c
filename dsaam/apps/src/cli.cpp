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
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "dsaam/apps/planets.hpp"
#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/lcm/lcm_transport.hpp"
#include "dsaam/log.hpp"
#include "dsaam/system.hpp"
#ifdef DSAAM_WITH_DDS
#include "dsaam/dds/dds_transport.hpp"
#endif
#ifdef DSAAM_WITH_ROS1
#include "dsaam/ros1/ros1_transport.hpp"
#endif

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
  std::string transport = "inproc";
  WaitPolicy wait;
  std::string cpus;
  lcm::LcmOptions lcm;  // its timeouts are DDS's too
  std::uint64_t seed = 1;
  std::uint32_t dds_domain = 0;
  std::vector<std::string> dds_interfaces = {"lo"};
  std::vector<std::string> dds_peers = {"127.0.0.1"};
  std::string ros_master;  // empty: ROS_MASTER_URI
  std::string ros_namespace = "dsaam";
  std::string ros_acks = "every";
};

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
};

// ---------------------------------------------------------------- in process

Totals run_inproc(Workload& w, const Options& o) {
  System sys;
  const auto names = w.node_names();
  for (std::size_t i = 0; i < names.size(); ++i) w.declare(sys.add_node(names[i]), i);
  RunOptions ro;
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

OneNode declare_all(Workload& w, const std::string& name) {
  const auto names = w.node_names();
  OneNode one;
  one.me = names.size();
  TopologyBuilder b;
  for (std::size_t i = 0; i < names.size(); ++i) {
    one.nodes.emplace_back(names[i]);
    w.declare(one.nodes.back(), i);
    one.nodes.back().declare(b);
    if (names[i] == name) one.me = i;
  }
  if (one.me == names.size()) throw std::runtime_error("no node '" + name + "' in the topology");
  one.topo = b.build();
  return one;
}

// Runs node `name` of the workload over `tr` (constructed, not yet connected), prints the
// node's result lines, then calls print_stats(node, run_s, cpu) with the run's wall time and
// the cost of this process (all its threads), for the summary of `run`/`planets`.
template <typename Transport, typename PrintStats>
int run_one_node(Workload& w, const std::string& name, Transport& tr, PrintStats&& print_stats) {
  OneNode one = declare_all(w, name);
  tr.connect(one.topo);
  Node& node = one.nodes[one.me];
  node.attach(one.topo, tr, w.stop());
  const auto t0 = std::chrono::steady_clock::now();
  tr.run(node);
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& l : w.result(one.me, node)) std::cout << l << "\n";
  std::cout.flush();
  print_stats(node, run_s, cpu_times(RUSAGE_SELF));
  std::fflush(stdout);
  return 0;
}

// The two stats lines of a transport whose sinks grant their sources flow control
// messages (DDS credits, ROS 1 acks).
[[maybe_unused]] void print_flow_control_stats(const char* transport, const char* control,
                                               const std::string& name, const Node& node,
                                               double run_s, const CpuTimes& c, std::uint64_t sent,
                                               std::uint64_t control_sent,
                                               std::uint64_t control_received,
                                               std::uint64_t rejected, std::uint64_t max_buffered) {
  std::printf("stats emitted=%" PRIu64 " queue_entries=%" PRIu64 " run_s=%.6f sent=%" PRIu64
              " %s_sent=%" PRIu64 " %s_received=%" PRIu64 " rejected=%" PRIu64 "\n",
              node.emitted(), node.queue_entries(), run_s, sent, control, control_sent, control,
              control_received, rejected);
  std::printf("%s_process %-8s user_s=%.3f sys_s=%.3f max_buffered=%" PRIu64 "\n", transport,
              name.c_str(), c.user_s, c.sys_s, max_buffered);
}

// ---------------------------------------------------------------- one node over LCM

int run_lcm_node(Workload& w, const std::string& name, const Options& o) {
  lcm::LcmOptions lo = o.lcm;
  lo.faults.seed = o.seed;
  lcm::LcmTransport tr(name, lo);
  return run_one_node(w, name, tr, [&](const Node& node, double run_s, const CpuTimes& c) {
    const lcm::LcmStats s = tr.stats();
    std::printf("stats emitted=%" PRIu64 " queue_entries=%" PRIu64 " run_s=%.6f sent=%" PRIu64
                " retransmitted=%" PRIu64 " acks=%" PRIu64 " nacks=%" PRIu64 " duplicates=%" PRIu64
                " rejected=%" PRIu64 " dropped=%" PRIu64 " duplicated=%" PRIu64
                " reordered=%" PRIu64 " delayed=%" PRIu64 " datagrams_out=%" PRIu64
                " datagrams_in=%" PRIu64 "\n",
                node.emitted(), node.queue_entries(), run_s, s.data_sent, s.retransmitted,
                s.acks_sent, s.nacks_sent, s.duplicates, s.rejected, s.dropped, s.duplicated,
                s.reordered, s.delayed, s.datagrams_out, s.datagrams_in);
    std::printf("lcm_process %-8s user_s=%.3f sys_s=%.3f datagrams_out=%" PRIu64
                " datagrams_in=%" PRIu64 " acks_sent=%" PRIu64 "\n",
                name.c_str(), c.user_s, c.sys_s, s.datagrams_out, s.datagrams_in, s.acks_sent);
  });
}

// ---------------------------------------------------------------- one node over DDS

int run_dds_node(Workload& w, const std::string& name, const Options& o) {
#ifdef DSAAM_WITH_DDS
  dds::DdsOptions d;
  d.domain = o.dds_domain;
  d.interfaces = o.dds_interfaces;
  d.peers = o.dds_peers;
  d.start_timeout_s = o.lcm.start_timeout_s;
  d.peer_timeout_s = o.lcm.peer_timeout_s;
  dds::DdsTransport tr(name, d);
  return run_one_node(w, name, tr, [&](const Node& node, double run_s, const CpuTimes& c) {
    const dds::DdsStats s = tr.stats();
    print_flow_control_stats("dds", "credits", name, node, run_s, c, s.data_sent, s.credits_sent,
                             s.credits_received, s.rejected, s.max_buffered);
  });
#else
  (void)w;
  (void)name;
  (void)o;
  throw std::runtime_error(
      "this build has no DDS transport (SKYOBS_WITH_DDS is off: Cyclone DDS was not found)");
#endif
}

// ---------------------------------------------------------------- one node over ROS 1

#ifdef DSAAM_WITH_ROS1
constexpr bool kWithRos1 = true;
#else
constexpr bool kWithRos1 = false;
#endif
#ifdef DSAAM_WITH_DDS
constexpr bool kWithDds = true;
#else
constexpr bool kWithDds = false;
#endif

// Fails at once, before any process is spawned, for a transport this build lacks.
void require_transport(const std::string& transport) {
  if (transport == "ros1" && !kWithRos1)
    throw std::runtime_error(
        "this build has no ROS 1 transport (SKYOBS_WITH_ROS was off, or roscpp or gencpp was "
        "not found, or catkin's python3 lacks catkin_pkg: reconfigure with "
        "-DSKYOBS_WITH_ROS=ON -DPYTHON_EXECUTABLE=/usr/bin/python3)");
  if (transport == "dds" && !kWithDds)
    throw std::runtime_error(
        "this build has no DDS transport (SKYOBS_WITH_DDS is off: Cyclone DDS was not found)");
}

int run_ros1_node(Workload& w, const std::string& name, const Options& o) {
  require_transport("ros1");
#ifdef DSAAM_WITH_ROS1
  ros1::RosOptions r;
  r.master_uri = o.ros_master;
  r.ns = o.ros_namespace;
  r.acks = o.ros_acks == "half" ? ros1::AckPolicy::kHalfBuffer : ros1::AckPolicy::kEveryMessage;
  r.start_timeout_s = o.lcm.start_timeout_s;
  r.peer_timeout_s = o.lcm.peer_timeout_s;
  ros1::RosTransport tr(name, r);
  return run_one_node(w, name, tr, [&](const Node& node, double run_s, const CpuTimes& c) {
    const ros1::RosStats& s = tr.stats();
    print_flow_control_stats("ros1", "acks", name, node, run_s, c, s.data_sent, s.acks_sent,
                             s.acks_received, s.rejected, s.max_buffered);
  });
#else
  (void)w;
  (void)name;
  (void)o;
  return 1;
#endif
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
    auto num = [](double v) {
      std::ostringstream os;
      os.precision(17);
      os << v;
      return os.str();
    };
    if (o.transport == "dds") {
      args.insert(args.end(), {"--transport", "dds", "--dds-domain", std::to_string(o.dds_domain),
                               "--peer-timeout", num(o.lcm.peer_timeout_s), "--start-timeout",
                               num(o.lcm.start_timeout_s)});
      for (const auto& i : o.dds_interfaces) args.insert(args.end(), {"--dds-interface", i});
      for (const auto& p : o.dds_peers) args.insert(args.end(), {"--dds-peer", p});
    } else if (o.transport == "ros1") {
      args.insert(args.end(),
                  {"--transport", "ros1", "--ros-namespace", o.ros_namespace, "--ros-acks",
                   o.ros_acks, "--peer-timeout", num(o.lcm.peer_timeout_s), "--start-timeout",
                   num(o.lcm.start_timeout_s)});
      if (!o.ros_master.empty()) args.insert(args.end(), {"--ros-master", o.ros_master});
    } else {
      args.insert(
          args.end(),
          {"--transport", "lcm", "--lcm-url", o.lcm.url, "--seed", std::to_string(o.seed), "--drop",
           num(o.lcm.faults.drop), "--duplicate", num(o.lcm.faults.duplicate), "--reorder",
           num(o.lcm.faults.reorder), "--delay", num(o.lcm.faults.delay), "--peer-timeout",
           num(o.lcm.peer_timeout_s), "--start-timeout", num(o.lcm.start_timeout_s)});
    }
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
      } else if (l.rfind("lcm_process ", 0) == 0 || l.rfind("dds_process ", 0) == 0 ||
                 l.rfind("ros1_process ", 0) == 0) {
        per_process += l + "\n";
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
  if (t.messages > 0 && o.transport == "dds") {
    char buf[64];
    std::snprintf(buf, sizeof buf, "\ndds: credits_per_message=%.3f",
                  static_cast<double>(sums["credits_sent"]) / static_cast<double>(t.messages));
    ts << buf;
  } else if (t.messages > 0 && o.transport == "ros1") {
    char buf[64];
    std::snprintf(buf, sizeof buf, "\nros1: acks_per_message=%.3f",
                  static_cast<double>(sums["acks_sent"]) / static_cast<double>(t.messages));
    ts << buf;
  } else if (t.messages > 0) {
    const double m = static_cast<double>(t.messages);
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "\nlcm: acks_per_message=%.3f datagrams_in_per_message=%.3f"
                  " datagrams_out_per_message=%.3f",
                  static_cast<double>(sums["acks"]) / m,
                  static_cast<double>(sums["datagrams_in"]) / m,
                  static_cast<double>(sums["datagrams_out"]) / m);
    ts << buf;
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
  auto add_exec = [&](CLI::App* sub, bool with_transport) {
    sub->add_option("--executor", o.executor, "threads (one per node) or single")
        ->check(CLI::IsMember({"threads", "single"}));
    sub->add_option("--spin", o.wait.spin, "[iterations] pause-spins of a blocked thread");
    sub->add_option("--yield", o.wait.yield, "[iterations] sched_yield calls before sleeping");
    sub->add_option("--cpus", o.cpus, "pin node threads to these CPUs, e.g. 0,1");
    if (!with_transport) return;
    sub->add_option("--transport", o.transport,
                    "inproc, or lcm, dds or ros1 (one process per node)")
        ->check(CLI::IsMember({"inproc", "lcm", "dds", "ros1"}));
    sub->add_option("--dds-domain", o.dds_domain, "DDS domain id, one per run (dds)")
        ->check(CLI::Range(0, 230));
    sub->add_option("--dds-interface", o.dds_interfaces, "network interface(s) DDS uses (dds)");
    sub->add_option("--dds-peer", o.dds_peers, "unicast discovery peer(s), one per host (dds)");
    sub->add_option("--ros-master", o.ros_master, "ROS master URI (ros1; default: ROS_MASTER_URI)");
    sub->add_option("--ros-namespace", o.ros_namespace,
                    "ROS namespace of the run's nodes and topics, one per run (ros1)");
    sub->add_option("--ros-acks", o.ros_acks,
                    "every: ack each consumed message (thesis 2.5); half: when the source "
                    "may wait or half the buffer is free (ros1)")
        ->check(CLI::IsMember({"every", "half"}));
    sub->add_option("--lcm-url", o.lcm.url, "LCM provider URL");
    sub->add_option("--drop", o.lcm.faults.drop, "fraction of datagrams to drop (lcm)");
    sub->add_option("--duplicate", o.lcm.faults.duplicate, "fraction of datagrams to send twice");
    sub->add_option("--reorder", o.lcm.faults.reorder, "fraction of datagrams to reorder");
    sub->add_option("--delay", o.lcm.faults.delay, "fraction of datagrams to delay 2 ms");
    sub->add_option("--seed", o.seed, "seed of the fault injection");
    sub->add_option("--peer-timeout", o.lcm.peer_timeout_s, "[s] a silent peer has died");
    sub->add_option("--start-timeout", o.lcm.start_timeout_s, "[s] wait for peers at start");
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
    if (*gen) {
      GenerateOptions go;
      go.stop = gen_stop;
      std::cout << to_yaml(generate_topology(seed, go));
      return 0;
    }
    if (*node) {
      if (o.transport == "inproc")
        throw std::runtime_error("`node` runs over --transport lcm, dds or ros1");
      require_transport(o.transport);
      const auto run_node = o.transport == "dds"    ? run_dds_node
                            : o.transport == "ros1" ? run_ros1_node
                                                    : run_lcm_node;
      if (node_topo == "planets") {
        PlanetsWorkload w(stop, queue);
        return run_node(w, node_name, o);
      }
      SyntheticWorkload w(load_topology(node_topo));
      return run_node(w, node_name, o);
    }
    if (*run) {
      require_transport(o.transport);
      SyntheticWorkload w(load_topology(topo_path));
      const Totals t =
          o.transport != "inproc" ? run_processes(w, {topo_path}, o, is_skyobs) : run_inproc(w, o);
      for (const auto& ls : t.lines)
        for (const auto& l : ls) std::cout << l << "\n";
      if (!t.transport_stats.empty()) std::cout << t.transport_stats << "\n";
      std::printf("total messages=%" PRIu64 " queue_entries=%" PRIu64
                  " wall_s=%.3f messages/s=%.0f\n",
                  t.messages, t.queue_entries, t.wall_s, rate(t));
      return 0;
    }
    if (*planets) {
      require_transport(o.transport);
      PlanetsWorkload w(stop, queue);
      std::printf("planets: 4 bodies, 8 flows, stop=%" PRId64 " ticks, queue=%zu, %s\n", stop,
                  queue,
                  (o.transport != "inproc" ? "transport=" + o.transport + ", one process per node"
                                           : "executor=" + o.executor)
                      .c_str());
      std::fflush(stdout);
      const Totals t = o.transport != "inproc"
                           ? run_processes(w,
                                           {"planets", "--stop", std::to_string(stop), "--queue",
                                            std::to_string(queue)},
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
      return 0;
    }
  } catch (const std::exception& e) {
    dsaam::log_line(std::string("dsaam: ") + e.what());
    return 1;
  }
  return 2;
}

}  // namespace dsaam::apps
