// SPDX-License-Identifier: MIT
// DSAAM over Cyclone DDS with one process per node (test/dsaam/dds_node): the same digests
// as in process for the planets and a sample of generated topologies; the sink buffers stay
// within their queues; a missing, dead or mismatched node is reported, not waited for.
// Every run is on a DDS domain of its own, derived from the PID, on loopback only.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <deque>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dsaam/apps/planets.hpp"
#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/dds/dds_config.hpp"
#include "dsaam/identity.hpp"
#include "dsaam/system.hpp"
#include "dsaam_dds.h"  // after dds/dds.h

namespace {

using ::testing::HasSubstr;
using namespace dsaam::apps;

const std::string kNode = DDS_NODE_BIN;

// A DDS domain no other test process (nor an earlier run of this one) uses: Cyclone keeps
// a dead process' participants for their lease (10 s), so each run takes a fresh domain.
std::string domain() {
  static int n = 0;
  return std::to_string((static_cast<int>(getpid()) + 37 * n++) % 231);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

pid_t spawn(const std::vector<std::string>& args, const std::string& out_path) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(out_path.c_str(), "w", stdout)) _exit(126);
    dup2(STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Waits for `pid` at most `timeout`, then kills it. Returns its exit code (-1 if killed).
int wait_for(pid_t pid, std::chrono::seconds timeout) {
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() - t0 > timeout) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct NodeRun {
  int rc;
  std::string out;
};

// Runs every node of `names` in its own dds_node process on domain `d`.
std::vector<NodeRun> run_nodes(const std::vector<std::string>& names,
                               const std::vector<std::string>& workload,
                               const std::string& d = domain()) {
  std::vector<pid_t> pids;
  std::vector<std::string> outs;
  for (const auto& n : names) {
    std::vector<std::string> args = {kNode, n};
    args.insert(args.end(), workload.begin(), workload.end());
    args.insert(args.end(), {"--domain", d});
    outs.push_back(::testing::TempDir() + "/dds_" + d + "_" + std::to_string(pids.size()) + ".out");
    pids.push_back(spawn(args, outs.back()));
  }
  std::vector<NodeRun> runs;
  for (std::size_t i = 0; i < pids.size(); ++i)
    runs.push_back({wait_for(pids[i], std::chrono::seconds(60)), slurp(outs[i])});
  return runs;
}

// The value of `key=` in a node's stats line.
std::uint64_t stat(const std::string& out, const std::string& key) {
  std::istringstream is(out);
  std::string line;
  while (std::getline(is, line)) {
    if (line.rfind("stats ", 0) != 0) continue;
    const auto at = line.find(" " + key + "=");
    if (at != std::string::npos) return std::stoull(line.substr(at + key.size() + 2));
  }
  return ~0ull;  // no stats line: the node failed (its exit code says so too)
}

std::string write_topology(std::uint64_t seed) {
  const std::string path = ::testing::TempDir() + "/dds_topo_" + std::to_string(seed) + ".yaml";
  GenerateOptions g;
  g.max_nodes = 4;
  g.stop = 150;
  std::ofstream(path) << to_yaml(generate_topology(seed, g));
  return path;
}

// In process, single thread: each node's result line.
std::vector<std::string> synthetic_in_process(const TopologySpec& spec) {
  dsaam::System sys;
  std::deque<SyntheticState> states;
  for (const auto& n : spec.nodes)
    declare_synthetic_node(sys.add_node(n.name), spec, states.emplace_back());
  dsaam::RunOptions o;
  o.stop = spec.stop;
  o.executor = dsaam::Executor::kSingle;
  sys.run(o);
  std::vector<std::string> lines;
  for (std::size_t i = 0; i < spec.nodes.size(); ++i)
    lines.push_back(node_line(*sys.nodes()[i], states[i]));
  return lines;
}

// The result line of a synthetic node's output ("node <name> t=... digest=...").
std::string result_line(const std::string& out) {
  std::istringstream is(out);
  std::string line;
  while (std::getline(is, line))
    if (line.rfind("node ", 0) == 0) return line;
  return "(no result line in: " + out + ")";
}

class DdsGeneratedTest : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(DdsGeneratedTest, SameDigestsAsInProcess) {
  const std::string topo = write_topology(GetParam());
  const TopologySpec spec = load_topology(topo);
  const std::vector<std::string> ref = synthetic_in_process(spec);
  std::vector<std::string> names;
  for (const auto& n : spec.nodes) names.push_back(n.name);
  const auto runs = run_nodes(names, {topo});
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ASSERT_EQ(runs[i].rc, 0) << names[i] << ":\n" << runs[i].out;
    EXPECT_EQ(result_line(runs[i].out), ref[i]) << names[i];
    EXPECT_EQ(stat(runs[i].out, "rejected"), 0u) << runs[i].out;
  }
}

INSTANTIATE_TEST_SUITE_P(Sample, DdsGeneratedTest, ::testing::Values(3, 11, 17, 29, 41, 57));

// Planets over DDS: same final states (bit for bit) as in process; no sink ever buffered
// more than its queue.
class DdsPlanetsTest : public ::testing::TestWithParam<std::size_t> {};

TEST_P(DdsPlanetsTest, SameFinalStateAsInProcessWithinTheQueues) {
  const std::size_t queue = GetParam();
  const dsaam::Time stop = 3000;
  dsaam::System sys;
  std::vector<PlanetState> ref(kBodies.size());
  for (std::size_t i = 0; i < kBodies.size(); ++i)
    declare_planet_node(sys.add_node(body_name(kBodies[i])), kBodies[i], queue, ref[i]);
  dsaam::RunOptions o;
  o.stop = stop;
  o.executor = dsaam::Executor::kSingle;
  sys.run(o);

  std::vector<std::string> names;
  for (Body b : kBodies) names.push_back(body_name(b));
  const auto runs = run_nodes(
      names, {"planets", "--stop", std::to_string(stop), "--queue", std::to_string(queue)});
  std::vector<PlanetState> got(kBodies.size());
  std::uint64_t emitted = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ASSERT_EQ(runs[i].rc, 0) << names[i] << ":\n" << runs[i].out;
    std::size_t k = 0;
    PlanetState& s = got[i];
    ASSERT_EQ(std::sscanf(runs[i].out.c_str(), "planet_state %zu %" SCNd64 " %la %la %la %la", &k,
                          &s.t, &s.pos.x, &s.pos.y, &s.vel.x, &s.vel.y),
              6)
        << runs[i].out;
    EXPECT_EQ(k, i);
    s.body = kBodies[i];
    EXPECT_EQ(planet_line(s), planet_line(ref[i]));
    EXPECT_LE(stat(runs[i].out, "max_buffered"), queue) << runs[i].out;
    EXPECT_EQ(stat(runs[i].out, "rejected"), 0u);
    emitted += stat(runs[i].out, "emitted");
  }
  EXPECT_EQ(planets_digest(got), planets_digest(ref));
  EXPECT_EQ(emitted, 12500u);
}

INSTANTIATE_TEST_SUITE_P(Queues, DdsPlanetsTest, ::testing::Values(1, 3));

std::string two_node_topology(const std::string& file, dsaam::Time stop, int queue_b) {
  const std::string path = ::testing::TempDir() + "/" + file;
  std::ofstream(path) << "stop: " << stop << "\nnodes: [{name: a}, {name: b}]\nflows:\n"
                      << "  - {name: a/x, from: a, to: [b], period: 1}\n"
                      << "  - {name: b/x, from: b, to: [a], period: 1, queue: " << queue_b << "}\n";
  return path;
}

// A fast source and a slow sink: the sink's buffer fills up to its queue, never beyond
// (the source waits for credit), and nothing is lost.
TEST(DdsBackpressureTest, SlowSinkHoldsItsSourceAtTheQueue) {
  const std::string topo = ::testing::TempDir() + "/dds_slow.yaml";
  std::ofstream(topo) << "stop: 2000\nnodes: [{name: a}, {name: b, work: 20000}]\nflows:\n"
                         "  - {name: a/x, from: a, to: [b], period: 1, queue: 2}\n";
  const std::vector<std::string> ref = synthetic_in_process(load_topology(topo));
  const auto runs = run_nodes({"a", "b"}, {topo});
  ASSERT_EQ(runs[0].rc, 0) << runs[0].out;
  ASSERT_EQ(runs[1].rc, 0) << runs[1].out;
  EXPECT_EQ(result_line(runs[1].out), ref[1]);
  EXPECT_EQ(stat(runs[1].out, "max_buffered"), 2u) << runs[1].out;
  EXPECT_GT(stat(runs[1].out, "credits_sent"), 0u);
}

TEST(DdsBarrierTest, MissingNodeIsNamedAfterTheStartTimeout) {
  const std::string topo = two_node_topology("dds_alone.yaml", 100, 3);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string out = ::testing::TempDir() + "/dds_alone.out";
  const int rc =
      wait_for(spawn({kNode, "a", topo, "--domain", domain(), "--start-timeout", "1"}, out),
               std::chrono::seconds(20));
  EXPECT_EQ(rc, 1);
  EXPECT_THAT(slurp(out), HasSubstr("node 'a': node 'b' did not appear within 1"));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
}

TEST(DdsBarrierTest, PeerWithAnotherTopologyIsAnError) {
  const std::string d = domain();
  const std::string topo_a = two_node_topology("dds_mismatch_a.yaml", 100, 3);
  const std::string topo_b = two_node_topology("dds_mismatch_b.yaml", 100, 2);
  const std::string out_a = ::testing::TempDir() + "/dds_mismatch_a.out";
  const pid_t a = spawn({kNode, "a", topo_a, "--domain", d, "--start-timeout", "5"}, out_a);
  const pid_t b = spawn({kNode, "b", topo_b, "--domain", d, "--start-timeout", "5"},
                        ::testing::TempDir() + "/dds_mismatch_b.out");
  EXPECT_EQ(wait_for(a, std::chrono::seconds(20)), 1);
  wait_for(b, std::chrono::seconds(20));
  EXPECT_THAT(slurp(out_a), HasSubstr("node 'a': peer 'b' runs a different topology"));
}

TEST(DdsLivenessTest, DeadNodeIsReportedByItsPeersWithinTheTimeout) {
  const std::string topo = two_node_topology("dds_long.yaml", 100000000, 3);
  const std::string d = domain();
  auto args = [&](const char* n) {
    return std::vector<std::string>{kNode, n, topo, "--domain", d, "--peer-timeout", "1"};
  };
  const std::string out_a = ::testing::TempDir() + "/dds_live_a.out";
  const pid_t a = spawn(args("a"), out_a);
  const pid_t b = spawn(args("b"), ::testing::TempDir() + "/dds_live_b.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // running by now
  ASSERT_EQ(kill(b, SIGKILL), 0);
  waitpid(b, nullptr, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = wait_for(a, std::chrono::seconds(10));
  ASSERT_NE(rc, -1) << "node a hung after its peer died";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  EXPECT_EQ(rc, 1);
  const std::string out = slurp(out_a);
  EXPECT_THAT(out, HasSubstr("node 'a': no word from node 'b' for 1"));
  EXPECT_THAT(out,
              ::testing::ContainsRegex("was waiting for (input|output) '(a|b)/x' at t=[0-9]+"));
}

// A third party writes well-formed envelopes on a flow's topic while the system runs: of
// another topology, and of this topology from a stranger. The sink rejects and logs them
// (a few lines, not one per sample) and the results are those of the clean run.
TEST(DdsRejectTest, StrangersSamplesAreRejectedAndNeverConsumed) {
  const std::string topo = two_node_topology("dds_forged.yaml", 6000, 3);
  const TopologySpec spec = load_topology(topo);
  const std::vector<std::string> ref = synthetic_in_process(spec);
  std::uint64_t topology_id = 0;
  {
    std::deque<dsaam::Node> nodes;
    std::deque<SyntheticState> states;
    dsaam::TopologyBuilder b;
    for (const auto& n : spec.nodes) {
      declare_synthetic_node(nodes.emplace_back(n.name), spec, states.emplace_back());
      nodes.back().declare(b);
    }
    topology_id = dsaam::topology_id(b.build());
  }
  const std::string d = domain();
  const pid_t forger = fork();
  if (forger == 0) {
    dsaam::dds::DdsOptions o;
    o.domain = static_cast<std::uint32_t>(std::stoi(d));
    const std::string config = dsaam::dds::cyclone_config(o);
    const dds_entity_t dom = dds_create_domain(o.domain, config.c_str());
    const dds_entity_t p = dds_create_participant(o.domain, nullptr, nullptr);
    const dds_entity_t t =
        dds_create_topic(p, &dsaam_dds_Envelope_desc,
                         dsaam::dds::topic_name("dsaam_flow_", "a/x").c_str(), nullptr, nullptr);
    const dds_entity_t w = dds_create_writer(p, t, nullptr, nullptr);
    if (dom < 0 || p < 0 || t < 0 || w < 0) {
      std::fprintf(stderr, "forger: cannot create its DDS entities (%d %d %d %d)\n", dom, p, t, w);
      _exit(1);
    }
    std::uint8_t junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    dsaam_dds_Envelope e{};
    e.next = 1;
    e.payload._buffer = junk;
    e.payload._length = e.payload._maximum = sizeof junk;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);  // or killed
    while (std::chrono::steady_clock::now() < until) {
      e.topology_id = topology_id ^ 1;  // another topology
      e.source_id = dsaam::hash_name("a");
      const dds_return_t rc = dds_write(w, &e);
      if (rc != DDS_RETCODE_OK) std::fprintf(stderr, "forger: %s\n", dds_strretcode(rc));
      e.topology_id = topology_id;  // this topology, a stranger
      e.source_id = dsaam::hash_name("mallory");
      dds_write(w, &e);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    _exit(0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the forger is discovered
  const auto runs = run_nodes({"a", "b"}, {topo}, d);
  int status = 0;
  kill(forger, SIGKILL);
  waitpid(forger, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status)) << "the forger failed";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ASSERT_EQ(runs[i].rc, 0) << runs[i].out;
    EXPECT_EQ(result_line(runs[i].out), ref[i]);
  }
  const std::string& b = runs[1].out;
  EXPECT_THAT(b, HasSubstr("rejected a sample on 'a/x': a message of another topology"));
  EXPECT_THAT(b, HasSubstr("rejected a sample on 'a/x': a message from an unknown source"));
  EXPECT_GT(stat(b, "rejected"), 0u);
  EXPECT_LE(std::count(b.begin(), b.end(), '\n'), 15) << "rejections flood the log";
}

// The `skyobs dsaam` command over DDS, one process per node: the same result lines as in
// process (the lines LCM's tests compare too: per-node digests, final states, counts).
std::string result_lines(const std::string& out) {
  std::string keep, line;
  std::istringstream is(out);
  while (std::getline(is, line))
    if (line.rfind("node ", 0) == 0 || line.rfind("total messages=", 0) == 0 ||
        line.rfind("final state digest", 0) == 0 || line.rfind("messages: ", 0) == 0 ||
        line.rfind("red ", 0) == 0 || line.rfind("yellow ", 0) == 0)
      keep += line.substr(0, line.find(" wall_s")) + "\n";
  return keep;
}

std::pair<int, std::string> sh(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int rc = pclose(p);
  return {WEXITSTATUS(rc), out};
}

TEST(DdsCliTest, RunAndPlanetsPrintTheInProcessLines) {
  const std::string bin = SKYOBS_BIN;
  const auto [rc0, ref] = sh(bin + " dsaam planets --stop 2000 --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  const auto [rc1, dds] =
      sh(bin + " dsaam planets --stop 2000 --transport dds --dds-domain " + domain());
  ASSERT_EQ(rc1, 0) << dds;
  EXPECT_EQ(result_lines(dds), result_lines(ref));
  EXPECT_THAT(dds, HasSubstr("transport=dds, one process per node"));
  EXPECT_THAT(dds, ::testing::ContainsRegex("dds: credits_per_message=0\\.[0-9]+"));

  const std::string topo = write_topology(17);
  const auto [rc2, ref2] = sh(bin + " dsaam run " + topo + " --executor single");
  ASSERT_EQ(rc2, 0) << ref2;
  const auto [rc3, dds2] =
      sh(bin + " dsaam run " + topo + " --transport dds --dds-domain " + domain());
  ASSERT_EQ(rc3, 0) << dds2;
  EXPECT_EQ(result_lines(dds2), result_lines(ref2));
  EXPECT_THAT(result_lines(dds2), HasSubstr("node n0 "));
}

// A paced run over this transport: the unpaced state, its timing, and at least its span over
// the factor in wall time (2000 ticks at 0.02: 0.1 s).
TEST(DdsCliTest, PacedPlanetsGiveTheUnpacedStateAndTheirTiming) {
  const std::string bin = SKYOBS_BIN;
  const auto [rc0, ref] = sh(bin + " dsaam planets --stop 2000 --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  const auto [rc1, paced] = sh(
      bin + " dsaam planets --stop 2000 --realtime 0.02 --transport dds --dds-domain " + domain());
  ASSERT_EQ(rc1, 0) << paced;
  EXPECT_EQ(result_lines(paced), result_lines(ref));
  EXPECT_THAT(paced,
              ::testing::ContainsRegex("timing: emitted on_time=[0-9]+ late=[0-9]+ dropped=0"));
  EXPECT_THAT(paced, HasSubstr("timing: start skew"));
  const auto wall = paced.find("processes_wall_s=");
  ASSERT_NE(wall, std::string::npos) << paced;
  EXPECT_GE(std::stod(paced.substr(wall + 17)), 1999e-6 / 0.02);
}

TEST(DdsConfigTest, LoopbackUnicastByDefault) {
  const std::string x = dsaam::dds::cyclone_config({});
  EXPECT_THAT(x, HasSubstr("<NetworkInterface name=\"lo\"/>"));
  EXPECT_THAT(x, HasSubstr("<AllowMulticast>false</AllowMulticast>"));
  EXPECT_THAT(x, HasSubstr("<Peers><Peer address=\"127.0.0.1\"/></Peers>"));
  EXPECT_THAT(x, HasSubstr("<LeaseDuration>5.000 s</LeaseDuration>"));
  dsaam::dds::DdsOptions o;
  o.interfaces = {"10.0.0.1"};
  o.peers = {"10.0.0.1", "10.0.0.2"};
  const std::string y = dsaam::dds::cyclone_config(o);
  EXPECT_THAT(y, HasSubstr("<NetworkInterface address=\"10.0.0.1\"/>"));
  EXPECT_THAT(y, HasSubstr("<Peer address=\"10.0.0.2\"/>"));
}

TEST(DdsConfigTest, BadOptionsAreNamed) {
  dsaam::dds::DdsOptions o;
  o.interfaces = {};
  EXPECT_THROW(
      {
        try {
          dsaam::dds::cyclone_config(o);
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("no network interface"));
          throw;
        }
      },
      std::invalid_argument);
  o = {};
  o.domain = 231;
  EXPECT_THROW(dsaam::dds::cyclone_config(o), std::invalid_argument);
  o = {};
  o.peers = {"a\"/><x"};
  EXPECT_THROW(dsaam::dds::cyclone_config(o), std::invalid_argument);
}

TEST(DdsConfigTest, TopicNamesAreEscapedAndDistinct) {
  EXPECT_EQ(dsaam::dds::topic_name("f_", "red/pos"), "f_red_2Fpos");
  EXPECT_NE(dsaam::dds::topic_name("f_", "a_2F"), dsaam::dds::topic_name("f_", "a/"));
}

}  // namespace
