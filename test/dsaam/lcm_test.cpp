// SPDX-License-Identifier: MIT
// DSAAM over LCM with one process per node: same digests as in process, with and without
// injected faults; a missing or dead node is reported, not waited for; forged datagrams
// are rejected. Every LCM URL here stays on this host (ttl=0) on a port of its own.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include "shell.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <map>
#include <set>
#include "dsaam/apps/wire_types.hpp"

#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/envelope.hpp"
#include "test_ports.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;

using dsaam::test::sh;

// A port no other test process uses at the same time.
std::string url() {
  static int n = 0;
  const int port =
      20000 +
      static_cast<int>((dsaam::test::hashed_pid() + static_cast<std::uint64_t>(n++)) % 40000);
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

// The lines that must be identical: everything but timings and transport counters.
std::string results(const std::string& out) {
  std::string keep, line;
  std::istringstream is(out);
  while (std::getline(is, line))
    if (line.rfind("node ", 0) == 0 || line.rfind("total messages=", 0) == 0 ||
        line.rfind("final state digest", 0) == 0 || line.rfind("red ", 0) == 0 ||
        line.rfind("yellow ", 0) == 0)
      keep += line.substr(0, line.find(" wall_s")) + "\n";
  return keep;
}

std::string write_topology(std::uint64_t seed) {
  const std::string path = ::testing::TempDir() + "/lcm_topo_" + std::to_string(seed) + ".yaml";
  dsaam::apps::GenerateOptions g;
  g.max_nodes = 4;
  g.stop = 150;
  std::ofstream(path) << dsaam::apps::to_yaml(dsaam::apps::generate_topology(seed, g));
  return path;
}

const std::string kBin = SKYOBS_BIN;

class LcmGeneratedTest : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(LcmGeneratedTest, SameDigestsAsInProcessAlsoWithFaults) {
  const std::string topo = write_topology(GetParam());
  const auto [rc0, ref] = sh(kBin + " dsaam run " + topo + " --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  ASSERT_THAT(ref, HasSubstr("node n0 "));
  const auto [rc1, clean] =
      sh(kBin + " dsaam run " + topo + " --transport lcm --lcm-url '" + url() + "'");
  ASSERT_EQ(rc1, 0) << clean;
  EXPECT_EQ(results(clean), results(ref));
  const auto [rc2, faulty] =
      sh(kBin + " dsaam run " + topo + " --transport lcm --lcm-url '" + url() +
         "' --drop 0.05 --duplicate 0.01 --reorder 0.05 --seed " + std::to_string(GetParam()));
  ASSERT_EQ(rc2, 0) << faulty;
  EXPECT_EQ(results(faulty), results(ref));
  EXPECT_THAT(faulty, ::testing::ContainsRegex("dropped=[1-9]"));
}

INSTANTIATE_TEST_SUITE_P(Sample, LcmGeneratedTest, ::testing::Values(3, 11, 17, 29, 41, 57));

TEST(LcmPlanetsTest, SameFinalStateAsInProcessAlsoWithFaults) {
  const auto [rc0, ref] = sh(kBin + " dsaam planets --stop 3000 --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  const auto [rc1, clean] =
      sh(kBin + " dsaam planets --stop 3000 --transport lcm --lcm-url '" + url() + "'");
  ASSERT_EQ(rc1, 0) << clean;
  EXPECT_EQ(results(clean), results(ref));
  EXPECT_THAT(clean, HasSubstr("messages: 12500 queue_entries: 16000"));
  const auto [rc2, faulty] =
      sh(kBin + " dsaam planets --stop 3000 --transport lcm --lcm-url '" + url() +
         "' --drop 0.05 --duplicate 0.01 --reorder 0.05 --delay 0.01");
  ASSERT_EQ(rc2, 0) << faulty;
  EXPECT_EQ(results(faulty), results(ref));
  EXPECT_THAT(faulty, ::testing::ContainsRegex("retransmitted=[1-9]"));
}

TEST(LcmBarrierTest, MissingNodeIsNamedAfterTheStartTimeout) {
  const std::string topo = write_topology(3);
  const auto t0 = std::chrono::steady_clock::now();
  const auto [rc, out] = sh(kBin + " dsaam node n0 " + topo +
                            " --transport lcm --start-timeout 1 --lcm-url '" + url() + "'");
  EXPECT_NE(rc, 0);
  EXPECT_THAT(out, HasSubstr("did not appear within 1"));
  EXPECT_THAT(out, HasSubstr("node 'n0': node '"));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
}

pid_t spawn(const std::vector<std::string>& args, const std::string& out_path) {
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* f = freopen(out_path.c_str(), "w", stdout);
    (void)f;
    dup2(STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(LcmLivenessTest, DeadNodeIsReportedByItsPeersWithinTheTimeout) {
  const std::string topo = ::testing::TempDir() + "/lcm_long.yaml";
  std::ofstream(topo) << "stop: 100000000\nnodes: [{name: a}, {name: b}]\nflows:\n"
                         "  - {name: a/x, from: a, to: [b], period: 1}\n"
                         "  - {name: b/x, from: b, to: [a], period: 1}\n";
  const std::string u = url();
  auto args = [&](const char* n) {
    return std::vector<std::string>{kBin, "dsaam",          "node", n,
                                    topo, "--transport",    "lcm",  "--lcm-url",
                                    u,    "--peer-timeout", "1"};
  };
  const std::string out_a = ::testing::TempDir() + "/lcm_a.out";
  const pid_t a = spawn(args("a"), out_a);
  const pid_t b = spawn(args("b"), ::testing::TempDir() + "/lcm_b.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // running by now
  ASSERT_EQ(kill(b, SIGKILL), 0);
  int status = 0;
  waitpid(b, &status, 0);
  const auto t0 = std::chrono::steady_clock::now();
  bool exited = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) {
    if (waitpid(a, &status, WNOHANG) == a) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!exited) {
    kill(a, SIGKILL);
    waitpid(a, &status, 0);
  }
  ASSERT_TRUE(exited) << "node a hung after its peer died";
  EXPECT_NE(WEXITSTATUS(status), 0);
  const std::string out = slurp(out_a);
  EXPECT_THAT(out, HasSubstr("node 'a': no word from node 'b' for 1"));
  EXPECT_THAT(out, HasSubstr("was waiting for "));
  EXPECT_THAT(out, ::testing::ContainsRegex("'(a|b)/x' at t=[0-9]+"));
}

// A third party publishes garbage, datagrams from an unknown source and datagrams that
// break the time contract on a flow's channel while the system runs: the sink logs and
// rejects them, and the results are those of the clean run.
TEST(LcmRejectTest, ForgedDatagramsAreRejectedAndNeverConsumed) {
  const std::string topo = ::testing::TempDir() + "/lcm_forged.yaml";
  std::ofstream(topo) << "stop: 6000\nnodes: [{name: a}, {name: b}]\nflows:\n"
                         "  - {name: a/x, from: a, to: [b], period: 1}\n"
                         "  - {name: b/x, from: b, to: [a], period: 2}\n";
  const auto [rc0, ref] = sh(kBin + " dsaam run " + topo + " --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  const std::string u = url();
  const pid_t pid = fork();
  if (pid == 0) {
    lcm_t* l = lcm_create(u.c_str());
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    std::vector<std::uint8_t> junk(64, 0xab);
    // A datagram in the right format from a stranger: a copy of a valid header would need
    // the topology id; a plausible-looking one is just as good a test of the checks.
    while (std::chrono::steady_clock::now() < until) {
      lcm_publish(l, "a/x", junk.data(), static_cast<unsigned>(junk.size()));
      lcm_publish(l, "a/x", junk.data(), 3);
      lcm_publish(l, "DSAAM_ACK/b/a", junk.data(), 20);  // b's acks to a
      lcm_publish(l, "DSAAM_HELLO", junk.data(), 10);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    lcm_destroy(l);
    _exit(0);
  }
  const auto [rc, out] = sh(kBin + " dsaam run " + topo + " --transport lcm --lcm-url '" + u + "'");
  int status;
  waitpid(pid, &status, 0);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(results(out), results(ref));
  EXPECT_THAT(out, ::testing::ContainsRegex("rejected=[1-9]"));
  EXPECT_THAT(out, HasSubstr("rejected datagram on 'a/x'"));
  EXPECT_THAT(out, HasSubstr("rejected datagram on 'DSAAM_ACK': malformed dsaam.ack_t"));
}

// lcm-logger, a passive observer, records every flow; each event decodes as the flow's
// LCM type (the DSAAM header follows the payload and LCM decoders ignore it).
TEST(LcmLoggerTest, LcmLoggerRecordsEveryFlowDecodableAsItsType) {
  const std::string u = url();
  const std::string log = ::testing::TempDir() + "/planets.lcm";
  std::remove(log.c_str());
  const pid_t logger = spawn({"/usr/bin/lcm-logger", "-f", "--flush-interval=20",
                              "--lcm-url=" + u + "&recv_buf_size=4194304", log},
                             ::testing::TempDir() + "/logger.out");
  // Start only once the logger records: probe until the log file has something in it.
  {
    lcm_t* probe = lcm_create(u.c_str());
    ASSERT_NE(probe, nullptr);
    const std::uint8_t byte = 0;
    long size = 0;
    for (int i = 0; i < 100 && size <= 0; ++i) {
      lcm_publish(probe, "PROBE", &byte, 1);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::ifstream f(log, std::ios::ate | std::ios::binary);
      size = f ? static_cast<long>(f.tellg()) : 0;
    }
    lcm_destroy(probe);
    ASSERT_GT(size, 0) << "lcm-logger did not start recording within 5 s";
  }
  const auto [rc, out] =
      sh(kBin + " dsaam planets --stop 2000 --state --transport lcm --lcm-url '" + u + "'");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(logger, SIGINT);
  int status;
  waitpid(logger, &status, 0);
  ASSERT_EQ(rc, 0) << out;
  lcm_eventlog_t* ev = lcm_eventlog_create(log.c_str(), "r");
  ASSERT_NE(ev, nullptr) << "lcm-logger wrote no log";
  std::map<std::string, std::set<std::int64_t>> utimes;
  std::map<std::string, dsaam::planet_vec2_t> last;
  int acks = 0;
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(ev)) {
    const std::string ch(e->channel, static_cast<std::size_t>(e->channellen));
    if (ch.rfind("DSAAM_ACK/", 0) == 0) ++acks;
    if (ch.find("/pos") != std::string::npos || ch.find("/speed") != std::string::npos) {
      if (ch.rfind("DSAAM", 0) != 0) {
        dsaam::planet_vec2_t v;
        const int n = v.decode(e->data, 0, static_cast<int>(e->datalen));
        EXPECT_GT(n, 0) << ch;
        const auto d = dsaam::decode_data(dsaam::codec_for<dsaam::planet_vec2_t>(),
                                          static_cast<const std::uint8_t*>(e->data),
                                          static_cast<std::size_t>(e->datalen));
        EXPECT_TRUE(d.ok) << d.error;
        EXPECT_EQ(d.message.t, v.utime);
        utimes[ch].insert(v.utime);
        if (!last.count(ch) || v.utime >= last[ch].utime) last[ch] = v;
      }
    }
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(ev);
  // lcm-logger is passive (no credits, no NACKs) and its LCM subscription keeps LCM's
  // default queue of 30 messages: on a loaded machine (ctest -j2) it drops some, which
  // DSAAM's own sinks would have had retransmitted. What must hold: every flow is there
  // and every recorded event decodes as its type.
  for (const char* body : {"red", "green", "blue", "yellow"})
    for (const char* what : {"/pos", "/speed"}) {
      const std::string ch = std::string(body) + what;
      EXPECT_FALSE(utimes[ch].empty()) << "lcm-logger recorded nothing on " << ch;
    }
  // At ~55k msg/s the logger's 30-message queue loses a share that depends on the load
  // (918 of 2000 seen in one CI-like run): a loose floor only, against a logger that
  // records next to nothing.
  EXPECT_LE(utimes["yellow/pos"].size(), 2000u);
  EXPECT_GE(utimes["yellow/pos"].size(), 100u);
  EXPECT_GT(acks, 0);
  // A recorded value is the one the simulation computed: the last yellow position, when
  // recorded, is the final state the run reports.
  if (last["yellow/pos"].utime == 1999) {
    char want[128];
    std::snprintf(want, sizeof want, "planet_state 3 1999 %a %a", last["yellow/pos"].x,
                  last["yellow/pos"].y);
    EXPECT_THAT(out, HasSubstr(want));
  }
}

// Real-time mode between processes: a paced run of a generated topology (its times scaled
// to milliseconds, so that pacing sets the pace) gives the results of the unpaced run in
// one process, takes at least its span over the factor, and its processes agree on one
// epoch: the start skew is printed (a figure, not asserted).
TEST(LcmRealtimeTest, PacedRunGivesTheUnpacedResultsAndStartsTogether) {
  constexpr double kFactor = 20;
  dsaam::apps::GenerateOptions g;
  g.max_nodes = 4;
  g.stop = 1000;
  dsaam::apps::TopologySpec spec = dsaam::apps::generate_topology(17, g);
  spec.stop *= 1000;
  for (auto& f : spec.flows) {
    f.start *= 1000;
    for (auto& p : f.periods) p *= 1000;
  }
  const std::string topo = ::testing::TempDir() + "/lcm_paced.yaml";
  std::ofstream(topo) << dsaam::apps::to_yaml(spec);
  const auto [rc0, ref] = sh(kBin + " dsaam run " + topo + " --executor single");
  ASSERT_EQ(rc0, 0) << ref;
  const auto [rc1, paced] = sh(kBin + " dsaam run " + topo + " --transport lcm --lcm-url '" +
                               url() + "' --realtime " + std::to_string(kFactor));
  ASSERT_EQ(rc1, 0) << paced;
  EXPECT_EQ(results(paced), results(ref));
  EXPECT_THAT(paced,
              ::testing::ContainsRegex("timing: emitted on_time=[0-9]+ late=[0-9]+ dropped=0"));
  const auto skew = paced.find("timing: start skew");
  ASSERT_NE(skew, std::string::npos) << paced;
  std::cout << paced.substr(skew, paced.find('\n', skew) - skew) << "\n";
  // Every process waited for its last deadline, at the latest timestamp of its node.
  dsaam::Time last = 0;
  std::istringstream lines(ref);
  for (std::string l; std::getline(lines, l);)
    if (l.rfind("node ", 0) == 0)
      last = std::max<dsaam::Time>(last, std::stoll(l.substr(l.find(" t=") + 3)));
  const auto wall = paced.find("processes_wall_s=");
  ASSERT_NE(wall, std::string::npos);
  EXPECT_GE(std::stod(paced.substr(wall + 17)), static_cast<double>(last) * 1e-6 / kFactor);
  EXPECT_GT(last, 500000);
}

// Processes that pace differently are refused at the start barrier, naming what differs.
TEST(LcmRealtimeTest, PeerThatPacesOtherwiseIsRefusedAtTheBarrier) {
  const std::string topo = ::testing::TempDir() + "/lcm_two.yaml";
  std::ofstream(topo) << "stop: 100000\nnodes: [{name: a}, {name: b}]\nflows:\n"
                         "  - {name: a/x, from: a, to: [b], period: 1000}\n"
                         "  - {name: b/x, from: b, to: [a], period: 1000}\n";
  // Whichever process hears the other first refuses it; the other hears it abort.
  for (const auto& [pa, pb, says] : std::vector<std::array<std::string, 3>>{
           {"1", "2",
            "peer 'b' paces at realtime factor 2 but this node at 1|peer 'a' paces at "
            "realtime factor 1 but this node at 2"},
           {"1", "",
            "peer 'b' paces at realtime factor off but this node at 1|peer 'a' paces at "
            "realtime factor 1 but this node at off"}}) {
    const std::string u = url();
    auto args = [&](const char* n, const std::string& factor) {
      std::vector<std::string> a{kBin, "dsaam",           "node", n,
                                 topo, "--transport",     "lcm",  "--lcm-url",
                                 u,    "--start-timeout", "5"};
      if (!factor.empty()) a.insert(a.end(), {"--realtime", factor});
      return a;
    };
    const std::string out_a = ::testing::TempDir() + "/lcm_pace_a.out";
    const std::string out_b = ::testing::TempDir() + "/lcm_pace_b.out";
    const pid_t a = spawn(args("a", pa), out_a);
    const pid_t b = spawn(args("b", pb), out_b);
    int sa = 0, sb = 0;
    waitpid(a, &sa, 0);
    waitpid(b, &sb, 0);
    EXPECT_NE(WEXITSTATUS(sa), 0);
    EXPECT_NE(WEXITSTATUS(sb), 0);
    const std::string both = slurp(out_a) + slurp(out_b);
    EXPECT_THAT(both, ::testing::ContainsRegex(says));
    EXPECT_THAT(both, HasSubstr("every process of a run must pace alike (--realtime)"));
  }
}

// Processes of the same topology started from different configurations (here a period
// the topology does not show) would compute different data without any error: the start
// barrier refuses them, saying so.
TEST(LcmRealtimeTest, PeerOfAnotherConfigurationIsRefusedAtTheBarrier) {
  const std::string dir = ::testing::TempDir();
  auto topo = [&](const std::string& name, int period) {
    const std::string path = dir + "/" + name;
    std::ofstream(path) << "stop: 100000\nnodes: [{name: a}, {name: b}]\nflows:\n"
                           "  - {name: a/x, from: a, to: [b], period: "
                        << period << "}\n  - {name: b/x, from: b, to: [a], period: 1000}\n";
    return path;
  };
  const std::string u = url();
  auto args = [&](const char* n, const std::string& file) {
    return std::vector<std::string>{kBin, "dsaam",           "node", n,
                                    file, "--transport",     "lcm",  "--lcm-url",
                                    u,    "--start-timeout", "5"};
  };
  const std::string out_a = dir + "/lcm_config_a.out", out_b = dir + "/lcm_config_b.out";
  const pid_t a = spawn(args("a", topo("lcm_config_a.yaml", 1000)), out_a);
  const pid_t b = spawn(args("b", topo("lcm_config_b.yaml", 2000)), out_b);
  int sa = 0, sb = 0;
  waitpid(a, &sa, 0);
  waitpid(b, &sb, 0);
  EXPECT_NE(WEXITSTATUS(sa), 0);
  EXPECT_NE(WEXITSTATUS(sb), 0);
  const std::string both = slurp(out_a) + slurp(out_b);
  EXPECT_THAT(both, ::testing::ContainsRegex("peer '[ab]' was started from another configuration "
                                             "\\([0-9a-f]{16}; this node's [0-9a-f]{16}\\)"));
  EXPECT_THAT(both, Not(HasSubstr("different topology")));
}

}  // namespace
