// SPDX-License-Identifier: MIT
// Event flows (thesis 2.6.2): a source that emits only some steps, sinks that advance on its
// grants, the key order at equal timestamps, chains of event flows, the circuit rule.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <tuple>
#include <vector>

#include "dsaam/error.hpp"
#include "dsaam/node.hpp"
#include "dsaam/system.hpp"
#include "dsaam/timing.hpp"
#include "flow_options.hpp"

namespace {

using dsaam::Executor;
using dsaam::FlowType;
using dsaam::Time;
using ::testing::HasSubstr;

struct Seen {
  std::string what;
  Time t;
  int value;
  bool operator==(const Seen& o) const { return what == o.what && t == o.t && value == o.value; }
};
std::ostream& operator<<(std::ostream& os, const Seen& s) {
  return os << s.what << "@" << s.t << "=" << s.value;
}

using dsaam::test::out_opts;
using dsaam::test::queue;

constexpr Time kStop = 60;
constexpr Time kTick = 5;  // [ticks] the sink's own periods

// A keyframe on some images only: those at t % 7 == 3, valued 100 + t.
bool keyframe_at(Time t) {
  return t % 7 == 3;
}

// camera -(pred, period 1)-> slam -(event: keyframes)-> sink, plus clock -(pred, 5)-> sink.
// The sink also has a prediction and an observation output of period 5, so that every key
// class meets the event input at equal timestamps (t = 10, 45).
struct Keyframes {
  std::vector<Seen> sink_log;
  std::uint64_t slam_emitted = 0, slam_grants = 0, sink_requests = 0;
  dsaam::TimingStats timing;

  void run(Executor executor, std::size_t q, double pacing_factor = 0) {
    dsaam::System sys;
    auto& camera = sys.add_node("camera");
    auto& slam = sys.add_node("slam");
    auto& clock = sys.add_node("clock");
    auto& sink = sys.add_node("sink");
    camera.publish<int>("camera/image", [](Time t, int& v) {
      v = static_cast<int>(t);
      return t + 1;
    });
    auto kf = slam.publish_event<int>("slam/keyframe");
    slam.subscribe<int>(
        "camera/image",
        [&slam, kf](const int& v, Time t, Time) {
          if (keyframe_at(t)) slam.emit(kf, 100 + v);
        },
        queue(q));
    clock.publish<int>("clock/tick", [](Time t, int& v) {
      v = static_cast<int>(t);
      return t + kTick;
    });
    sink.subscribe<int>(
        "clock/tick",
        [this](const int& v, Time t, Time) {
          sink_log.push_back({"tick", t, v});
        },
        queue(q));
    sink.subscribe<int>(
        "slam/keyframe",
        [this](const int& v, Time t, Time next) {
          EXPECT_EQ(next, t);  // delta = 0
          sink_log.push_back({"keyframe", t, v});
        },
        queue(q));
    sink.publish<int>(
        "sink/pred",
        [this](Time t, int& v) {
          sink_log.push_back({"pred", t, 0});
          v = 0;
          return t + kTick;
        },
        out_opts(0));
    sink.publish<int>(
        "sink/obs",
        [this](Time t, int& v) {
          sink_log.push_back({"obs", t, 0});
          v = 0;
          return t + kTick;
        },
        out_opts(0, FlowType::kObservation));
    dsaam::RunOptions opt;
    opt.stop = kStop;
    opt.executor = executor;
    opt.pacing.factor = pacing_factor;
    timing = sys.run(opt).timing;
    slam_emitted = slam.emitted();
    slam_grants = slam.grants();
    sink_requests = sink.requests();
  }
};

// The sink's events in key order, computed apart from DSAAM: (t, class, index) with
// class 0 prediction output, 1 input (tick declared first, then keyframe), 2 observation.
std::vector<Seen> expected_sink_log() {
  std::vector<std::tuple<Time, int, int, Seen>> e;
  for (Time t = 0; t < kStop; ++t) {
    if (t % kTick == 0) {
      e.push_back({t, 0, 0, {"pred", t, 0}});
      e.push_back({t, 1, 0, {"tick", t, static_cast<int>(t)}});
      e.push_back({t, 2, 0, {"obs", t, 0}});
    }
    if (keyframe_at(t)) e.push_back({t, 1, 1, {"keyframe", t, static_cast<int>(100 + t)}});
  }
  std::sort(e.begin(), e.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a), std::get<2>(a)) <
           std::tie(std::get<0>(b), std::get<1>(b), std::get<2>(b));
  });
  std::vector<Seen> out;
  for (const auto& x : e) out.push_back(std::get<3>(x));
  return out;
}

TEST(EventFlowTest, SinkSeesExactlyTheEmittedMessagesInKeyOrder) {
  const std::vector<Seen> expected = expected_sink_log();
  for (const Executor ex : {Executor::kThreads, Executor::kSingle})
    for (const std::size_t q : {1u, 2u, 5u}) {
      SCOPED_TRACE(std::string(dsaam::to_string(ex)) + " q=" + std::to_string(q));
      Keyframes k;
      k.run(ex, q);
      EXPECT_EQ(k.sink_log, expected);
      // Only real keyframes travel: 9 of the 60 images (t = 3, 10, ..., 59).
      EXPECT_EQ(k.slam_emitted, 9u);
      // The sink advanced on grants in between, and asked for them. How often it has to
      // ask depends on how the threads interleave (a grant may already be there), so the
      // counts are pinned only on the single executor, whose order is fixed.
      if (ex == Executor::kSingle) {
        EXPECT_GT(k.slam_grants, 0u);
        EXPECT_GT(k.sink_requests, 0u);
      }
      // One request per wait at most, answered by one grant: far fewer than the 60 images.
      EXPECT_LE(k.slam_grants, k.sink_requests + 1);
    }
}

// A source that never emits: the sink still runs to the stop time on grants (it does not
// wait for a message that never comes), under both executors.
TEST(EventFlowTest, SilentSourceDoesNotHoldItsSinkBack) {
  for (const Executor ex : {Executor::kThreads, Executor::kSingle}) {
    dsaam::System sys;
    auto& src = sys.add_node("src");
    auto& sink = sys.add_node("sink");
    src.publish<int>("src/beat", [](Time t, int& v) {
      v = 0;
      return t + 3;
    });
    src.publish_event<int>("src/never");
    std::vector<Time> beats;
    int events = 0;
    sink.subscribe<int>("src/beat", [&](const int&, Time t, Time) { beats.push_back(t); });
    sink.subscribe<int>("src/never", [&](const int&, Time, Time) { ++events; });
    dsaam::RunOptions opt;
    opt.stop = 30;
    opt.executor = ex;
    sys.run(opt);
    EXPECT_EQ(events, 0);
    EXPECT_EQ(beats, (std::vector<Time>{0, 3, 6, 9, 12, 15, 18, 21, 24, 27}));
    EXPECT_TRUE(sink.finished());
    EXPECT_EQ(src.emitted(), 10u);  // the beats only
  }
}

// Paced, event flows give the unpaced events: the emissions leave after their callbacks,
// the grants and requests whenever due, and every event of the sink waits for its deadline
// (60 ticks at 1/1000 of real time: 60 ms at least).
TEST(EventFlowTest, PacedRunGivesTheUnpacedEvents) {
  const std::vector<Seen> expected = expected_sink_log();
  for (const Executor ex : {Executor::kThreads, Executor::kSingle}) {
    SCOPED_TRACE(dsaam::to_string(ex));
    Keyframes k;
    const auto t0 = std::chrono::steady_clock::now();
    k.run(ex, 2, 1e-3);
    EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(59));
    EXPECT_EQ(k.sink_log, expected);
    EXPECT_EQ(k.slam_emitted, 9u);
    // The keyframes are in the emitted figures, the sink's consumptions in the consumed ones.
    std::uint64_t keyframes_emitted = 0, keyframes_consumed = 0;
    for (const dsaam::NodeTiming& n : k.timing.nodes)
      for (const dsaam::FlowTiming& f : n.flows)
        if (f.flow == "slam/keyframe")
          (f.output ? keyframes_emitted : keyframes_consumed) += f.on_time + f.late + f.dropped;
    EXPECT_EQ(keyframes_emitted, 9u);
    EXPECT_EQ(keyframes_consumed, 9u);
  }
}

// A sink whose only input is an event flow ends on the source's last grant.
TEST(EventFlowTest, SinkWithOnlyAnEventInputFinishes) {
  for (const Executor ex : {Executor::kThreads, Executor::kSingle}) {
    dsaam::System sys;
    auto& src = sys.add_node("src");
    auto& sink = sys.add_node("sink");
    auto ev = src.publish_event<int>("src/ev");
    src.publish<int>("src/clock", [&src, ev](Time t, int& v) {
      v = 0;
      if (t % 4 == 0) src.emit(ev, static_cast<int>(t));  // from a producer, at its t
      return t + 2;
    });
    auto& other = sys.add_node("other");
    other.subscribe<int>("src/clock", [](const int&, Time, Time) {});
    std::vector<Time> got;
    sink.subscribe<int>("src/ev", [&](const int& v, Time t, Time) {
      EXPECT_EQ(v, t);
      got.push_back(t);
    });
    dsaam::RunOptions opt;
    opt.stop = 20;
    opt.executor = ex;
    sys.run(opt);
    EXPECT_EQ(got, (std::vector<Time>{0, 4, 8, 12, 16}));
    EXPECT_TRUE(sink.finished());
  }
}

// Several emissions in one callback: same timestamp, in emission order.
TEST(EventFlowTest, EmissionsAtOneTimestampKeepTheirOrder) {
  dsaam::System sys;
  auto& src = sys.add_node("src");
  auto& sink = sys.add_node("sink");
  auto ev = src.publish_event<int>("src/ev");
  src.publish<int>("src/clock", [&src, ev](Time t, int& v) {
    v = 0;
    if (t == 6)
      for (int k = 0; k < 4; ++k) src.emit(ev, k);
    return t + 3;
  });
  auto& other = sys.add_node("other");
  other.subscribe<int>("src/clock", [](const int&, Time, Time) {});
  std::vector<std::pair<Time, int>> got;
  sink.subscribe<int>(
      "src/ev",
      [&](const int& v, Time t, Time) {
        got.push_back({t, v});
      },
      queue(1));
  dsaam::RunOptions opt;
  opt.stop = 12;
  opt.executor = Executor::kSingle;
  sys.run(opt);
  EXPECT_EQ(got, (std::vector<std::pair<Time, int>>{{6, 0}, {6, 1}, {6, 2}, {6, 3}}));
}

// More emissions in one callback than the sink's buffer holds, while the sink needs a later
// message of the same source at the same timestamp first (its input 'src/p2' at t goes
// before the event input at t): the source goes on at t with its emissions pending.
TEST(EventFlowTest, BurstBeyondTheSinkBufferAtOneTimestamp) {
  for (const Executor ex : {Executor::kSingle, Executor::kThreads}) {
    dsaam::System sys;
    auto& src = sys.add_node("src");
    auto& sink = sys.add_node("sink");
    auto ev = src.publish_event<int>("src/ev");
    src.publish<int>("src/p1", [&src, ev](Time t, int& v) {
      v = 0;
      for (int k = 0; k < 3; ++k) src.emit(ev, static_cast<int>(t) + k);
      return t + 10;
    });
    src.publish<int>("src/p2", [](Time t, int& v) {
      v = -1;
      return t + 10;
    });
    auto& other = sys.add_node("other");
    other.subscribe<int>("src/p1", [](const int&, Time, Time) {});
    std::vector<std::pair<Time, int>> got;
    sink.subscribe<int>(
        "src/p2",
        [&](const int& v, Time t, Time) {
          got.push_back({t, v});
        },
        queue(1));
    sink.subscribe<int>(
        "src/ev",
        [&](const int& v, Time t, Time) {
          got.push_back({t, v});
        },
        queue(1));
    dsaam::RunOptions opt;
    opt.stop = 25;
    opt.executor = ex;
    sys.run(opt);
    EXPECT_EQ(got, (std::vector<std::pair<Time, int>>{{0, -1},
                                                      {0, 0},
                                                      {0, 1},
                                                      {0, 2},
                                                      {10, -1},
                                                      {10, 10},
                                                      {10, 11},
                                                      {10, 12},
                                                      {20, -1},
                                                      {20, 20},
                                                      {20, 21},
                                                      {20, 22}}))
        << dsaam::to_string(ex);
  }
}

// a -(event)-> b -(event)-> c -(pred)-> a: b has no event of its own but its event input,
// so it asks a for what c asks of it (forwarded request). Were it to ask only for its own
// need (the stop time), a would wait for c's feedback, c for b and b for a: a deadlock.
TEST(EventFlowTest, ChainOfEventFlowsInALoopWithAPredictionFlow) {
  // Single first: a deadlock there is a stall error, not a hang.
  for (const Executor ex : {Executor::kSingle, Executor::kThreads}) {
    dsaam::System sys;
    auto& a = sys.add_node("a");
    auto& b = sys.add_node("b");
    auto& c = sys.add_node("c");
    auto a_ev = a.publish_event<int>("a/ev");
    auto b_ev = b.publish_event<int>("b/ev");
    std::vector<Seen> c_log;
    a.subscribe<int>("c/fb", [&a, a_ev](const int& v, Time t, Time) {
      if (t % 12 == 0) a.emit(a_ev, v + 1);
    });
    b.subscribe<int>("a/ev", [&b, b_ev](const int& v, Time, Time) { b.emit(b_ev, 10 * v); });
    c.subscribe<int>("b/ev", [&](const int& v, Time t, Time) { c_log.push_back({"ev", t, v}); });
    c.publish<int>("c/fb", [&](Time t, int& v) {
      c_log.push_back({"fb", t, 0});
      v = static_cast<int>(t);
      return t + 4;
    });
    dsaam::RunOptions opt;
    opt.stop = 40;
    opt.executor = ex;
    sys.run(opt);
    // c emits fb at 0, 4, ..., 36; a turns those at t % 12 == 0 into an event at t, which b
    // passes on at t; c consumes it at (t, 1) after its own emission at (t, 0).
    std::vector<Seen> expected;
    for (Time t = 0; t < 40; t += 4) {
      expected.push_back({"fb", t, 0});
      if (t % 12 == 0) expected.push_back({"ev", t, static_cast<int>(10 * (t + 1))});
    }
    EXPECT_EQ(c_log, expected) << dsaam::to_string(ex);
  }
}

TEST(EventFlowTest, EmitOutsideACallbackIsAContractError) {
  dsaam::Node n("n");
  auto ev = n.publish_event<int>("n/ev");
  EXPECT_THROW(n.emit(ev, 1), dsaam::ContractError);
}

std::string topology_error(dsaam::System& sys) {
  try {
    sys.topology();
  } catch (const dsaam::TopologyError& e) {
    return e.what();
  }
  return {};
}

TEST(EventFlowTopologyTest, RejectsACircuitOfEventFlows) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  a.publish_event<int>("a/ev");
  b.publish_event<int>("b/ev");
  a.subscribe<int>("b/ev", [](const int&, Time, Time) {});
  b.subscribe<int>("a/ev", [](const int&, Time, Time) {});
  EXPECT_THAT(topology_error(sys),
              HasSubstr("directed circuit of event and observation flows: a -(a/ev)-> b "
                        "-(b/ev)-> a"));
}

TEST(EventFlowTopologyTest, RejectsACircuitOfEventAndObservationFlows) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  auto& c = sys.add_node("c");
  a.publish_event<int>("a/ev");
  b.publish<int>(
      "b/obs", [](Time t, int&) { return t + 1; }, out_opts(0, FlowType::kObservation));
  c.publish_event<int>("c/ev");
  b.subscribe<int>("a/ev", [](const int&, Time, Time) {});
  c.subscribe<int>("b/obs", [](const int&, Time, Time) {});
  a.subscribe<int>("c/ev", [](const int&, Time, Time) {});
  EXPECT_THAT(topology_error(sys),
              HasSubstr("directed circuit of event and observation flows: a -(a/ev)-> b "
                        "-(b/obs)-> c -(c/ev)-> a"));
}

TEST(EventFlowTopologyTest, AcceptsACircuitWithAPredictionFlow) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  a.publish_event<int>("a/ev");
  b.publish<int>("b/pred", [](Time t, int&) { return t + 1; });
  b.subscribe<int>("a/ev", [](const int&, Time, Time) {});
  a.subscribe<int>("b/pred", [](const int&, Time, Time) {});
  EXPECT_EQ(topology_error(sys), "");
  EXPECT_EQ(sys.topology().flow("a/ev").type, FlowType::kEvent);
}

// A pure observation cycle keeps its own message.
TEST(EventFlowTopologyTest, ObservationCycleMessageUnchanged) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  a.publish<int>(
      "a/obs", [](Time t, int&) { return t + 1; }, out_opts(0, FlowType::kObservation));
  b.publish<int>(
      "b/obs", [](Time t, int&) { return t + 1; }, out_opts(0, FlowType::kObservation));
  a.subscribe<int>("b/obs", [](const int&, Time, Time) {});
  b.subscribe<int>("a/obs", [](const int&, Time, Time) {});
  EXPECT_THAT(topology_error(sys), HasSubstr("directed cycle of observation flows: a"));
}

}  // namespace
