// SPDX-License-Identifier: MIT
// Event flows over LCM with one process per node: the grants travel as empty envelopes on
// the flow's channel, the requests in the sinks' acks. Each node sees what it sees in one
// process, with and without injected faults. Every URL stays on this host (ttl=0) on a port
// of its own.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dsaam/executor.hpp"
#include "dsaam/inproc/inproc_transport.hpp"
#include "dsaam/lcm/lcm_transport.hpp"
#include "dsaam/node.hpp"
#include "dsaam/topology.hpp"
#include "test_ports.hpp"

namespace {

using dsaam::Time;

constexpr Time kStop = 60;

std::string url() {
  static int n = 0;
  const int port =
      20000 +
      static_cast<int>((dsaam::test::hashed_pid() + 8 + static_cast<std::uint64_t>(n++)) % 40000);
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

// camera -(pred, 1)-> slam -(event: keyframes on images t % 7 == 3)-> sink, and
// clock -(pred, 5)-> sink. `log` gets what the sink and the slam see, in order.
std::vector<std::unique_ptr<dsaam::Node>> make_nodes(std::string& log) {
  std::vector<std::unique_ptr<dsaam::Node>> nodes;
  for (const char* n : {"camera", "slam", "clock", "sink"})
    nodes.push_back(std::make_unique<dsaam::Node>(n, 2));
  dsaam::Node& camera = *nodes[0];
  dsaam::Node& slam = *nodes[1];
  dsaam::Node& clock = *nodes[2];
  dsaam::Node& sink = *nodes[3];
  camera.publish<std::int32_t>("camera/image", [](Time t, std::int32_t& v) {
    v = static_cast<std::int32_t>(t);
    return t + 1;
  });
  auto kf = slam.publish_event<std::int32_t>("slam/keyframe");
  slam.subscribe<std::int32_t>("camera/image",
                               [&slam, kf, &log](const std::int32_t& v, Time t, Time) {
                                 if (t % 7 != 3) return;
                                 slam.emit(kf, 100 + v);
                                 log += "slam kf@" + std::to_string(t) + "\n";
                               });
  clock.publish<std::int32_t>("clock/tick", [](Time t, std::int32_t& v) {
    v = static_cast<std::int32_t>(t);
    return t + 5;
  });
  sink.subscribe<std::int32_t>("clock/tick", [&log](const std::int32_t& v, Time t, Time) {
    log += "sink tick@" + std::to_string(t) + "=" + std::to_string(v) + "\n";
  });
  sink.subscribe<std::int32_t>("slam/keyframe", [&log](const std::int32_t& v, Time t, Time) {
    log += "sink kf@" + std::to_string(t) + "=" + std::to_string(v) + "\n";
  });
  return nodes;
}

// The logs of every node in one process: the reference.
std::string in_process() {
  std::string log;
  auto nodes = make_nodes(log);
  dsaam::TopologyBuilder b;
  for (const auto& n : nodes) n->declare(b);
  const dsaam::Topology topo = b.build();
  dsaam::inproc::InprocTransport tr;
  tr.connect(topo);
  std::vector<dsaam::Node*> ptrs;
  for (const auto& n : nodes) {
    n->attach(topo, tr, kStop);
    ptrs.push_back(n.get());
  }
  dsaam::execute(ptrs, dsaam::Executor::kSingle);
  return log;
}

// Node `index` alone in a child process over LCM; its log on `fd`.
[[noreturn]] void child(std::size_t index, const std::string& lcm_url, double drop, int fd) {
  int rc = 0;
  try {
    std::string log;
    auto nodes = make_nodes(log);
    dsaam::TopologyBuilder b;
    for (const auto& n : nodes) n->declare(b);
    const dsaam::Topology topo = b.build();
    dsaam::lcm::LcmOptions o;
    o.url = lcm_url;
    o.faults.drop = drop;
    o.faults.seed = 7;
    dsaam::lcm::LcmTransport tr(nodes[index]->name(), o);
    tr.connect(topo);
    nodes[index]->attach(topo, tr, kStop);
    tr.run(*nodes[index]);
    log += "grants=" + std::to_string(nodes[index]->grants()) + "\n";
    if (write(fd, log.data(), log.size()) != static_cast<ssize_t>(log.size())) rc = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "node %zu: %s\n", index, e.what());
    rc = 1;
  }
  close(fd);
  _exit(rc);
}

// The logs of the four nodes, each in a process of its own, in node order.
void over_lcm(double drop, std::vector<std::string>* per_node) {
  const std::string u = url();
  std::vector<pid_t> pids;
  std::vector<int> fds;
  for (std::size_t i = 0; i < 4; ++i) {
    int p[2];
    if (pipe(p) != 0) ADD_FAILURE() << "pipe";
    const pid_t pid = fork();
    if (pid == 0) {
      close(p[0]);
      child(i, u, drop, p[1]);
    }
    close(p[1]);
    pids.push_back(pid);
    fds.push_back(p[0]);
  }
  for (std::size_t i = 0; i < 4; ++i) {
    std::string s;
    char buf[4096];
    for (ssize_t n; (n = read(fds[i], buf, sizeof buf)) > 0;) s.append(buf, static_cast<size_t>(n));
    close(fds[i]);
    int status = 0;
    waitpid(pids[i], &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "node " << i;
    per_node->push_back(s);
  }
}

// Drops the counters line, keeps what the node saw.
std::string seen(const std::string& log) {
  return log.substr(0, log.rfind("grants="));
}

std::string lines_of(const std::string& log, const std::string& who) {
  std::string out;
  std::size_t at = 0;
  while (at < log.size()) {
    const std::size_t end = log.find('\n', at);
    const std::string line = log.substr(at, end - at + 1);
    if (line.rfind(who, 0) == 0) out += line;
    at = end + 1;
  }
  return out;
}

TEST(LcmEventFlowTest, SameLogsAsInOneProcessWithAndWithoutLosses) {
  const std::string ref = in_process();
  // 9 keyframes (t = 3, 10, ..., 59) among the 60 images, and the 12 ticks.
  const std::string kfs = lines_of(ref, "sink kf@");
  ASSERT_EQ(std::count(kfs.begin(), kfs.end(), '\n'), 9);
  ASSERT_EQ(lines_of(ref, "sink kf@59=159\n"), "sink kf@59=159\n");
  for (const double drop : {0.0, 0.1}) {
    SCOPED_TRACE("drop " + std::to_string(drop));
    std::vector<std::string> logs;
    over_lcm(drop, &logs);
    ASSERT_EQ(logs.size(), 4u);
    EXPECT_EQ(seen(logs[1]), lines_of(ref, "slam "));
    EXPECT_EQ(seen(logs[3]), lines_of(ref, "sink "));
    // The sink advanced on the slam's grants between its 9 keyframes.
    EXPECT_NE(logs[1].find("grants="), std::string::npos);
    EXPECT_EQ(logs[1].find("grants=0\n"), std::string::npos);
  }
}

}  // namespace
