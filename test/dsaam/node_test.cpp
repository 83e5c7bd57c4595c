// SPDX-License-Identifier: MIT
// The DSAAM rules (thesis 2.3 rules 1-4, observation flows of 2.6.2) on small systems,
// under both executors.
#include "dsaam/node.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <utility>
#include <vector>

#include "dsaam/system.hpp"
#include "flow_options.hpp"

namespace {

using dsaam::Executor;
using dsaam::FlowType;
using dsaam::Time;

struct Event {
  std::string what;  // "emit flow" or "consume flow"
  Time t;
  bool operator==(const Event& o) const { return what == o.what && t == o.t; }
};
std::ostream& operator<<(std::ostream& os, const Event& e) {
  return os << e.what << "@" << e.t;
}

using dsaam::test::out_opts;
using dsaam::test::queue;

// Declares a periodic output that logs its emissions.
void periodic(dsaam::Node& n, const std::string& flow, Time period, std::vector<Event>& log,
              FlowType type = FlowType::kPrediction, Time start = 0) {
  n.publish<int>(
      flow,
      [&log, flow, period](Time t, int& v) {
        log.push_back({"emit " + flow, t});
        v = static_cast<int>(t);
        return t + period;
      },
      out_opts(start, type));
}

void logged_input(dsaam::Node& n, const std::string& flow, std::vector<Event>& log,
                  std::size_t q = 3) {
  n.subscribe<int>(
      flow,
      [&log, flow](const int& v, Time t, Time) {
        EXPECT_EQ(v, t) << "payload of " << flow;
        log.push_back({"consume " + flow, t});
      },
      queue(q));
}

dsaam::RunOptions opts(Time stop, Executor e) {
  dsaam::RunOptions o;
  o.stop = stop;
  o.executor = e;
  return o;
}

class RulesTest : public ::testing::TestWithParam<Executor> {};

// Fig. 2.6/2.7: a (period 1) and b (period 2) in a loop. Each node emits its message of
// timestamp T before consuming the other's T (prediction flows), and consumes everything
// before T before emitting T.
TEST_P(RulesTest, TwoNodeLoopFollowsFigure27) {
  dsaam::System sys;
  std::vector<Event> la, lb;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  periodic(a, "a", 1, la);
  logged_input(a, "b", la);
  periodic(b, "b", 2, lb);
  logged_input(b, "a", lb);
  sys.run(opts(5, GetParam()));
  const std::vector<Event> want_a = {{"emit a", 0}, {"consume b", 0}, {"emit a", 1},
                                     {"emit a", 2}, {"consume b", 2}, {"emit a", 3},
                                     {"emit a", 4}, {"consume b", 4}};
  const std::vector<Event> want_b = {{"emit b", 0}, {"consume a", 0}, {"consume a", 1},
                                     {"emit b", 2}, {"consume a", 2}, {"consume a", 3},
                                     {"emit b", 4}, {"consume a", 4}};
  EXPECT_EQ(la, want_a);
  EXPECT_EQ(lb, want_b);
}

// Rule 1: inputs are consumed in increasing timestamp order whatever their source; equal
// timestamps go in input declaration order.
TEST_P(RulesTest, ConsumesAcrossInputsInTimestampOrderTiesByDeclaration) {
  dsaam::System sys;
  // One emission log per node: p and q run on threads of their own under the threads
  // executor, and one shared vector was a data race (ASan caught it).
  std::vector<Event> emitted_p, emitted_q, log;
  auto& p = sys.add_node("p");
  auto& q = sys.add_node("q");
  auto& c = sys.add_node("c");
  periodic(p, "p", 3, emitted_p);
  periodic(q, "q", 2, emitted_q);
  logged_input(c, "q", log, 1);  // declared first: wins ties
  logged_input(c, "p", log, 1);
  sys.run(opts(13, GetParam()));
  ASSERT_EQ(log.size(), 5u + 7u);
  for (std::size_t i = 1; i < log.size(); ++i) {
    ASSERT_LE(log[i - 1].t, log[i].t) << "rule 1 broken at " << i;
    if (log[i - 1].t == log[i].t) {
      EXPECT_EQ(log[i - 1].what, "consume q") << "tie order at " << i;
    }
  }
}

// Observation flows: the message of timestamp T is emitted after every input up to and
// including T was consumed; a prediction flow is emitted before inputs at T.
TEST_P(RulesTest, ObservationOutputWaitsForInputsAtItsTimestamp) {
  dsaam::System sys;
  std::vector<Event> lw, ls, lf;
  auto& world = sys.add_node("world");
  auto& sensor = sys.add_node("sensor");
  auto& fc = sys.add_node("fc");
  periodic(world, "state", 2, lw);
  logged_input(sensor, "state", ls);
  periodic(sensor, "reading", 2, ls, FlowType::kObservation);
  periodic(sensor, "status", 2, ls, FlowType::kPrediction);
  logged_input(fc, "reading", lf);
  logged_input(fc, "status", lf);
  sys.run(opts(5, GetParam()));
  const std::vector<Event> want = {{"emit status", 0}, {"consume state", 0}, {"emit reading", 0},
                                   {"emit status", 2}, {"consume state", 2}, {"emit reading", 2},
                                   {"emit status", 4}, {"consume state", 4}, {"emit reading", 4}};
  EXPECT_EQ(ls, want);
  EXPECT_EQ(lf.size(), 6u);
}

// Rule 4 and backpressure: with a slow sink and a buffer of Q, the source is never more
// than Q messages (+1 produced and waiting) ahead, and every message arrives.
TEST_P(RulesTest, FullBufferBlocksSourceAndNothingIsLost) {
  for (std::size_t q : {1u, 2u, 4u}) {
    dsaam::System sys;
    std::atomic<long> produced{0};
    long consumed = 0;
    long max_ahead = 0;
    auto& src = sys.add_node("src");
    auto& dst = sys.add_node("dst");
    src.publish<int>(
        "f",
        [&](Time t, int& v) {
          produced.fetch_add(1);
          v = static_cast<int>(t);
          return t + 1;
        },
        out_opts(0));
    dst.subscribe<int>(
        "f",
        [&](const int& v, Time t, Time next) {
          EXPECT_EQ(v, consumed);
          EXPECT_EQ(t, consumed);
          EXPECT_EQ(next, t + 1);
          max_ahead = std::max(max_ahead, produced.load() - consumed);
          ++consumed;
          volatile double x = 1;  // a slow consumer
          for (int i = 0; i < 2000; ++i) x = x * 1.0000001;
        },
        queue(q));
    sys.run(opts(500, GetParam()));
    EXPECT_EQ(consumed, 500);
    EXPECT_LE(max_ahead, static_cast<long>(q) + 1) << "queue " << q;
    EXPECT_GE(max_ahead, 1);
  }
}

TEST_P(RulesTest, FlowWithoutSinksStillEmitsAndVariablePeriodsAreFollowed) {
  dsaam::System sys;
  std::vector<Time> seen;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  int k = 0;
  a.publish<int>(
      "lonely", [](Time t, int&) { return t + 7; }, out_opts(0));
  a.publish<int>(
      "var", [&k](Time t, int&) { return t + (k++ % 2 ? 5 : 1); }, out_opts(3));
  b.subscribe<int>("var", [&seen](const int&, Time t, Time) { seen.push_back(t); });
  sys.run(opts(20, GetParam()));
  EXPECT_EQ(seen, (std::vector<Time>{3, 4, 9, 10, 15, 16}));
  EXPECT_EQ(a.emitted(), 3u + 6u);
}

INSTANTIATE_TEST_SUITE_P(BothExecutors, RulesTest,
                         ::testing::Values(Executor::kThreads, Executor::kSingle),
                         [](const auto& info) {
                           return std::string(dsaam::to_string(info.param));
                         });

}  // namespace
