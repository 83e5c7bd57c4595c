// SPDX-License-Identifier: MIT
// DSAAM over ROS 1 with one process per node (`skyobs dsaam node NAME ... --transport ros1`):
// the same digests as in process for the planets and a sample of generated topologies; the
// sink buffers stay within their queues; a missing, dead or mismatched node is reported,
// not waited for; a stranger publishing on a flow's topic changes nothing.
// The test starts its own roscore on a free loopback port (ROS_MASTER_URI, ROS_IP and
// ROS_HOSTNAME point every child there) and stops it at the end, also when a test fails.
// One roscore for the whole executable (it takes ~3 s to start and ~3 s to stop), so ctest
// runs this executable as one test; each run has a ROS namespace of its own.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ros/ros.h>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dsaam/apps/planets.hpp"
#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/identity.hpp"
#include "dsaam/ros1/inbound_envelope.hpp"
#include "dsaam/ros1/ros1_transport.hpp"
#include "dsaam/system.hpp"
#include "dsaam_ros1/Envelope.h"
#include "ros_master.hpp"
#include "shell.hpp"

namespace {

using ::testing::HasSubstr;
using namespace dsaam::apps;
using Clock = std::chrono::steady_clock;

const std::string kSkyobs = SKYOBS_BIN;

// ---------------------------------------------------------------- processes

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
    execvp(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Waits for `pid` at most `timeout`, then kills it. Returns its exit code (-1 if killed).
int wait_for(pid_t pid, std::chrono::seconds timeout) {
  const auto t0 = Clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (Clock::now() - t0 > timeout) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// ---------------------------------------------------------------- the test's roscore

// roscore on a free port for the whole executable (test/support). Children inherit its
// environment.
class Roscore : public ::testing::Environment {
 public:
  void SetUp() override {
    master_ = std::make_unique<skyobs::test::RosMaster>(::testing::TempDir() + "/ros1_home_" +
                                                        std::to_string(getpid()));
    uri_ = master_->uri();
  }
  void TearDown() override { master_.reset(); }
  static const std::string& uri() { return uri_; }

 private:
  std::unique_ptr<skyobs::test::RosMaster> master_;
  static std::string uri_;
};
std::string Roscore::uri_;

const auto* const kRoscore = ::testing::AddGlobalTestEnvironment(new Roscore);

// A ROS namespace no other run of this process (nor of another at the same time) uses.
std::string ns() {
  static int n = 0;
  return "t" + std::to_string(getpid()) + "_" + std::to_string(n++);
}

// ---------------------------------------------------------------- runs

struct NodeRun {
  int rc;
  std::string out;
};

std::vector<std::string> node_args(const std::string& name, const std::string& topo,
                                   const std::string& space,
                                   const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a = {kSkyobs, "dsaam",           "node", name, topo, "--transport",
                                "ros1",  "--ros-namespace", space};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Runs every node of `names` in its own process, in namespace `space`.
std::vector<NodeRun> run_nodes(const std::vector<std::string>& names,
                               const std::vector<std::string>& workload,
                               const std::vector<std::string>& extra = {},
                               const std::string& space = ns()) {
  std::vector<pid_t> pids;
  std::vector<std::string> outs;
  for (const auto& n : names) {
    std::vector<std::string> args = node_args(n, workload[0], space);
    args.insert(args.end(), workload.begin() + 1, workload.end());
    args.insert(args.end(), extra.begin(), extra.end());
    outs.push_back(::testing::TempDir() + "/ros1_" + space + "_" + std::to_string(pids.size()) +
                   ".out");
    pids.push_back(spawn(args, outs.back()));
  }
  std::vector<NodeRun> runs;
  for (std::size_t i = 0; i < pids.size(); ++i)
    runs.push_back({wait_for(pids[i], std::chrono::seconds(60)), slurp(outs[i])});
  return runs;
}

// The value of `key=` in a node's `stats` or `ros1_process` line.
std::uint64_t stat(const std::string& out, const std::string& key) {
  std::istringstream is(out);
  std::string line;
  while (std::getline(is, line)) {
    if (line.rfind("stats ", 0) != 0 && line.rfind("ros1_process ", 0) != 0) continue;
    const auto at = line.find(" " + key + "=");
    if (at != std::string::npos) return std::stoull(line.substr(at + key.size() + 2));
  }
  return ~0ull;  // no such line: the node failed (its exit code says so too)
}

std::string write_topology(std::uint64_t seed) {
  const std::string path = ::testing::TempDir() + "/ros1_topo_" + std::to_string(seed) + ".yaml";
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

// ---------------------------------------------------------------- digests

class Ros1GeneratedTest : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(Ros1GeneratedTest, SameDigestsAsInProcess) {
  const std::string topo = write_topology(GetParam());
  const TopologySpec spec = load_topology(topo);
  const std::vector<std::string> ref = synthetic_in_process(spec);
  std::vector<std::string> names;
  for (const auto& n : spec.nodes) names.push_back(n.name);
  // Every other seed with the DDS transport's ack rule: the same results, fewer acks.
  const std::vector<std::string> acks = {"--ros-acks", GetParam() % 2 ? "every" : "half"};
  const auto runs = run_nodes(names, {topo}, acks);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ASSERT_EQ(runs[i].rc, 0) << names[i] << ":\n" << runs[i].out;
    EXPECT_EQ(result_line(runs[i].out), ref[i]) << names[i];
    EXPECT_EQ(stat(runs[i].out, "rejected"), 0u) << runs[i].out;
  }
}

INSTANTIATE_TEST_SUITE_P(Sample, Ros1GeneratedTest, ::testing::Values(3, 11, 17, 29, 41, 58));

// Planets over ROS 1: same final states (bit for bit) as in process; no sink ever buffered
// more than its queue; with an ack per consumed message (thesis 2.5), as many acks as queue
// entries.
struct PlanetsCase {
  std::size_t queue;
  const char* acks;
};

class Ros1PlanetsTest : public ::testing::TestWithParam<PlanetsCase> {};

TEST_P(Ros1PlanetsTest, SameFinalStateAsInProcessWithinTheQueues) {
  const auto [queue, acks] = GetParam();
  const dsaam::Time stop = 3000;
  dsaam::System sys;
  std::vector<PlanetState> ref(kBodies.size());
  for (std::size_t i = 0; i < kBodies.size(); ++i)
    declare_planet_node(sys.add_node(body_name(kBodies[i])), kBodies[i], queue, ref[i]);
  dsaam::RunOptions o;
  o.stop = stop;
  o.executor = dsaam::Executor::kSingle;
  const dsaam::RunStats in_process = sys.run(o);

  std::vector<std::string> names;
  for (Body b : kBodies) names.push_back(body_name(b));
  const auto runs = run_nodes(
      names, {"planets", "--stop", std::to_string(stop), "--queue", std::to_string(queue)},
      {"--ros-acks", acks});
  std::vector<PlanetState> got(kBodies.size());
  std::uint64_t emitted = 0, acks_sent = 0, acks_received = 0;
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
    acks_sent += stat(runs[i].out, "acks_sent");
    acks_received += stat(runs[i].out, "acks_received");
  }
  EXPECT_EQ(planets_digest(got), planets_digest(ref));
  EXPECT_EQ(emitted, 12500u);
  EXPECT_EQ(acks_received, acks_sent);
  if (std::string(acks) == "every") {
    EXPECT_EQ(acks_sent, in_process.queue_entries);
  } else {
    EXPECT_LT(acks_sent, in_process.queue_entries);
  }
}

INSTANTIATE_TEST_SUITE_P(Queues, Ros1PlanetsTest,
                         ::testing::Values(PlanetsCase{1, "every"}, PlanetsCase{3, "every"},
                                           PlanetsCase{3, "half"}));

std::string two_node_topology(const std::string& file, dsaam::Time stop, int queue_b) {
  const std::string path = ::testing::TempDir() + "/" + file;
  std::ofstream(path) << "stop: " << stop << "\nnodes: [{name: a}, {name: b}]\nflows:\n"
                      << "  - {name: a/x, from: a, to: [b], period: 1}\n"
                      << "  - {name: b/x, from: b, to: [a], period: 1, queue: " << queue_b << "}\n";
  return path;
}

// A fast source and a slow sink: the sink's buffer fills up to its queue, never beyond (the
// source waits for acks), and nothing is lost.
TEST(Ros1BackpressureTest, SlowSinkHoldsItsSourceAtTheQueue) {
  const std::string topo = ::testing::TempDir() + "/ros1_slow.yaml";
  std::ofstream(topo) << "stop: 2000\nnodes: [{name: a}, {name: b, work: 20000}]\nflows:\n"
                         "  - {name: a/x, from: a, to: [b], period: 1, queue: 2}\n";
  const std::vector<std::string> ref = synthetic_in_process(load_topology(topo));
  const auto runs = run_nodes({"a", "b"}, {topo});
  ASSERT_EQ(runs[0].rc, 0) << runs[0].out;
  ASSERT_EQ(runs[1].rc, 0) << runs[1].out;
  EXPECT_EQ(result_line(runs[1].out), ref[1]);
  EXPECT_EQ(stat(runs[1].out, "max_buffered"), 2u) << runs[1].out;
  EXPECT_EQ(stat(runs[1].out, "acks_sent"), 2000u) << runs[1].out;
}

// ---------------------------------------------------------------- start, liveness, errors

TEST(Ros1BarrierTest, MissingNodeIsNamedAfterTheStartTimeout) {
  const std::string topo = two_node_topology("ros1_alone.yaml", 100, 3);
  const auto t0 = Clock::now();
  const std::string out = ::testing::TempDir() + "/ros1_alone.out";
  const int rc = wait_for(spawn(node_args("a", topo, ns(), {"--start-timeout", "1"}), out),
                          std::chrono::seconds(20));
  EXPECT_EQ(rc, 1);
  EXPECT_THAT(slurp(out), HasSubstr("node 'a': node 'b' did not appear within 1"));
  EXPECT_THAT(slurp(out), HasSubstr("ROS master " + Roscore::uri()));
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(5));
}

TEST(Ros1BarrierTest, PeerWithAnotherTopologyIsAnError) {
  const std::string space = ns();
  const std::string topo_a = two_node_topology("ros1_mismatch_a.yaml", 100, 3);
  const std::string topo_b = two_node_topology("ros1_mismatch_b.yaml", 100, 2);
  const std::string out_a = ::testing::TempDir() + "/ros1_mismatch_a.out";
  const pid_t a = spawn(node_args("a", topo_a, space, {"--start-timeout", "5"}), out_a);
  const pid_t b = spawn(node_args("b", topo_b, space, {"--start-timeout", "5"}),
                        ::testing::TempDir() + "/ros1_mismatch_b.out");
  EXPECT_EQ(wait_for(a, std::chrono::seconds(20)), 1);
  wait_for(b, std::chrono::seconds(20));
  EXPECT_THAT(slurp(out_a), HasSubstr("node 'a': peer 'b' runs a different topology"));
}

TEST(Ros1LivenessTest, DeadNodeIsReportedByItsPeersWithinTheTimeout) {
  const std::string topo = two_node_topology("ros1_long.yaml", 100000000, 3);
  const std::string space = ns();
  const std::string out_a = ::testing::TempDir() + "/ros1_live_a.out";
  const pid_t a = spawn(node_args("a", topo, space, {"--peer-timeout", "1"}), out_a);
  const pid_t b = spawn(node_args("b", topo, space, {"--peer-timeout", "1"}),
                        ::testing::TempDir() + "/ros1_live_b.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // running by now
  ASSERT_EQ(kill(b, SIGKILL), 0);
  waitpid(b, nullptr, 0);
  const auto t0 = Clock::now();
  const int rc = wait_for(a, std::chrono::seconds(10));
  ASSERT_NE(rc, -1) << "node a hung after its peer died";
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(3));
  EXPECT_EQ(rc, 1);
  const std::string out = slurp(out_a);
  EXPECT_THAT(out, HasSubstr("node 'a': no word from node 'b' for 1"));
  EXPECT_THAT(out,
              ::testing::ContainsRegex("was waiting for (input|output) '(a|b)/x' at t=[0-9]+"));
}

TEST(Ros1MasterTest, NoMasterIsNamed) {
  const int port = skyobs::test::free_port();
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  const auto [rc, out] = dsaam::test::sh(kSkyobs + " dsaam node red planets --transport ros1" +
                                         " --ros-master " + uri);
  EXPECT_EQ(rc, 1);
  EXPECT_THAT(out, HasSubstr("node 'red': no ROS master at " + uri + " (start roscore"));
}

// The serialisation of `e` with its payload's count replaced by `count`.
std::vector<std::uint8_t> forge_payload_count(const dsaam_ros1::Envelope& e, std::uint32_t count) {
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(e));
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(out, e);
  std::memcpy(bytes.data() + 40, &count, sizeof count);
  return bytes;
}

// What a sink decodes of an envelope's bytes: every field, and a reason for bytes that are
// not an envelope, before the payload is allocated.
TEST(Ros1InboundEnvelopeTest, DecodesWithinItsBytes) {
  dsaam_ros1::Envelope e;
  e.t = -7;
  e.next = 1'000'000;
  e.seq = 42;
  e.source_id = 0x0123456789abcdefu;
  e.topology_id = 0xfedcba9876543210u;
  e.payload = {1, 2, 3, 4, 5};
  std::vector<std::uint8_t> bytes = forge_payload_count(e, 5);  // the real count
  ASSERT_EQ(bytes.size(), 49u);
  dsaam_ros1::Envelope d;
  std::string error;
  ASSERT_TRUE(dsaam::ros1::decode_envelope(bytes.data(), bytes.size(), d, &error)) << error;
  EXPECT_EQ(d, e);

  for (std::size_t len = 0; len < bytes.size(); ++len) {
    EXPECT_FALSE(dsaam::ros1::decode_envelope(bytes.data(), len, d, &error)) << len;
  }
  EXPECT_EQ(error, "payload count 5 exceeds the 4 bytes left (a dsaam_ros1/Envelope of 48 bytes)");
  dsaam::ros1::decode_envelope(bytes.data(), 20, d, &error);
  EXPECT_EQ(error, "the message ends inside its header (a dsaam_ros1/Envelope of 20 bytes)");
  dsaam::ros1::decode_envelope(bytes.data(), 42, d, &error);
  EXPECT_EQ(error,
            "the message ends before the payload's count (a dsaam_ros1/Envelope of 42 bytes)");
  bytes.push_back(0);
  EXPECT_FALSE(dsaam::ros1::decode_envelope(bytes.data(), bytes.size(), d, &error));
  EXPECT_EQ(error, "1 bytes after the payload's 5 (a dsaam_ros1/Envelope of 50 bytes)");

  // A count of 2^32 - 1 over 5 bytes is refused with the payload never grown.
  const std::vector<std::uint8_t> forged = forge_payload_count(e, 0xffffffffu);
  dsaam_ros1::Envelope fresh;
  EXPECT_FALSE(dsaam::ros1::decode_envelope(forged.data(), forged.size(), fresh, &error));
  EXPECT_EQ(fresh.payload.capacity(), 0u);
  EXPECT_EQ(
      error,
      "payload count 4294967295 exceeds the 5 bytes left (a dsaam_ros1/Envelope of 49 bytes)");
}

// A third party publishes well-formed envelopes on a flow's topic while the system runs: of
// another topology, and of this topology from a stranger; and forged bytes whose payload
// count the message cannot hold. The sink rejects and logs them (a
// few lines, not one per message) and the results are those of the clean run.
TEST(Ros1RejectTest, StrangersMessagesAreRejectedAndNeverConsumed) {
  const std::string topo = two_node_topology("ros1_forged.yaml", 6000, 3);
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
  const std::string space = ns();
  const pid_t forger = fork();
  if (forger == 0) {  // roscpp only in this child: the test process never initialises it
    ros::M_string remap;
    remap["__ns"] = "/" + space;
    ros::init(remap, "mallory", ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
    ros::NodeHandle nh;
    ros::Publisher pub = nh.advertise<dsaam_ros1::Envelope>(
        "/" + space + "/flow_" + dsaam::ros1::ros_name("a/x"), 0);
    dsaam_ros1::Envelope e;
    e.next = 1;
    e.payload = {1, 2, 3, 4, 5, 6, 7, 8};
    // And forged bytes on the same topic: of this topology, from the flow's source, with a
    // payload count of 2^31 - 1 over 8 bytes.
    e.topology_id = topology_id;
    e.source_id = dsaam::hash_name("a");
    const dsaam::ros1::InboundEnvelope forged{forge_payload_count(e, 0x7fffffffu)};
    ros::Publisher raw = nh.advertise<dsaam::ros1::InboundEnvelope>(
        "/" + space + "/flow_" + dsaam::ros1::ros_name("a/x"), 0);
    const auto until = Clock::now() + std::chrono::seconds(60);  // or killed
    while (Clock::now() < until && ros::ok()) {
      e.topology_id = topology_id ^ 1;  // another topology
      e.source_id = dsaam::hash_name("a");
      pub.publish(e);
      e.topology_id = topology_id;  // this topology, a stranger
      e.source_id = dsaam::hash_name("mallory");
      pub.publish(e);
      raw.publish(forged);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    _exit(0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the forger has advertised
  const auto runs = run_nodes({"a", "b"}, {topo}, {}, space);
  int status = 0;
  kill(forger, SIGKILL);
  waitpid(forger, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status)) << "the forger failed";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    ASSERT_EQ(runs[i].rc, 0) << runs[i].out;
    EXPECT_EQ(result_line(runs[i].out), ref[i]);
  }
  const std::string& b = runs[1].out;
  EXPECT_THAT(b, HasSubstr("rejected a message on 'a/x': a message of another topology"));
  EXPECT_THAT(b, HasSubstr("rejected a message on 'a/x': a message from an unknown source"));
  EXPECT_THAT(b, HasSubstr("rejected a message on 'a/x': payload count 2147483647 exceeds the 8 "
                           "bytes left (a dsaam_ros1/Envelope of 52 bytes)"));
  EXPECT_GT(stat(b, "rejected"), 0u);
  // Thousands of rejections, three reasons of at most five lines each, and the run's lines.
  EXPECT_LE(std::count(b.begin(), b.end(), '\n'), 3 * 5 + 7) << "rejections flood the log";
}

// ---------------------------------------------------------------- the command

// `skyobs dsaam run|planets --transport ros1`, one process per node: the same result lines
// as in process (per-node digests, final states, counts).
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

TEST(Ros1CliTest, RunAndPlanetsPrintTheInProcessLines) {
  using dsaam::test::sh;
  const auto [rc0, ref] = sh(kSkyobs + " dsaam planets --stop 2000 --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  const auto [rc1, ros] =
      sh(kSkyobs + " dsaam planets --stop 2000 --transport ros1 --ros-namespace " + ns());
  ASSERT_EQ(rc1, 0) << ros;
  EXPECT_EQ(result_lines(ros), result_lines(ref));
  EXPECT_THAT(ros, HasSubstr("transport=ros1, one process per node"));
  EXPECT_THAT(ros, ::testing::ContainsRegex("ros1: acks_per_message=1\\.[0-9]+"));
  EXPECT_THAT(ros, ::testing::ContainsRegex("ros1_process yellow +user_s="));

  const std::string topo = write_topology(17);
  const auto [rc2, ref2] = sh(kSkyobs + " dsaam run " + topo + " --executor single");
  ASSERT_EQ(rc2, 0) << ref2;
  const auto [rc3, ros2] =
      sh(kSkyobs + " dsaam run " + topo + " --transport ros1 --ros-namespace " + ns());
  ASSERT_EQ(rc3, 0) << ros2;
  EXPECT_EQ(result_lines(ros2), result_lines(ref2));
  EXPECT_THAT(result_lines(ros2), HasSubstr("node n0 "));
}

// A paced run over this transport: the unpaced state, its timing, and at least its span over
// the factor in wall time (2000 ticks at 0.02: 0.1 s).
TEST(Ros1CliTest, PacedPlanetsGiveTheUnpacedStateAndTheirTiming) {
  using dsaam::test::sh;
  const auto [rc0, ref] = sh(kSkyobs + " dsaam planets --stop 2000 --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  const auto [rc1, paced] =
      sh(kSkyobs + " dsaam planets --stop 2000 --realtime 0.02 --transport ros1 --ros-namespace " +
         ns());
  ASSERT_EQ(rc1, 0) << paced;
  EXPECT_EQ(result_lines(paced), result_lines(ref));
  EXPECT_THAT(paced,
              ::testing::ContainsRegex("timing: emitted on_time=[0-9]+ late=[0-9]+ dropped=0"));
  EXPECT_THAT(paced, HasSubstr("timing: start skew"));
  const auto wall = paced.find("processes_wall_s=");
  ASSERT_NE(wall, std::string::npos) << paced;
  EXPECT_GE(std::stod(paced.substr(wall + 17)), 1999e-6 / 0.02);
}

// ---------------------------------------------------------------- names and options

TEST(Ros1NameTest, NamesAreEscapedAndDistinct) {
  EXPECT_EQ(dsaam::ros1::ros_name("red/pos"), "red_2Fpos");
  EXPECT_EQ(dsaam::ros1::ros_name("a_b"), "a_5Fb");
  EXPECT_NE(dsaam::ros1::ros_name("a_2F"), dsaam::ros1::ros_name("a/"));
}

TEST(Ros1OptionsTest, BadNamespaceIsNamed) {
  const auto [rc, out] = dsaam::test::sh(kSkyobs +
                                         " dsaam node red planets --transport ros1"
                                         " --ros-namespace 9lives");
  EXPECT_EQ(rc, 1);
  EXPECT_THAT(out, HasSubstr("ROS namespace '9lives': expected a letter"));
}

}  // namespace
