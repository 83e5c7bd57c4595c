// SPDX-License-Identifier: MIT
// Real-time mode in one process: a paced run gives the bits of an unpaced one with both
// executors, and takes at least its simulated span divided by the factor; drop_late skips a
// message that comes too late and does not wait for it; block waits, names the node that
// falls behind, and loses nothing. Only lower bounds of wall time are asserted: a loaded
// machine makes runs slower, never faster. The commands' pacing options are in
// realtime_cli_test.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "dsaam/apps/planets.hpp"
#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/system.hpp"

namespace {

using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

struct Outcome {
  std::vector<std::uint64_t> digests, consumed;
  dsaam::Time last = 0;  // the latest timestamp any node performed
  dsaam::RunStats stats;
};

// A generated topology with its times scaled from microseconds to milliseconds, so that
// pacing, not computing, sets the pace of a run.
dsaam::apps::TopologySpec slow_topology(std::uint64_t seed) {
  dsaam::apps::GenerateOptions g;
  g.min_nodes = 4;
  g.max_nodes = 5;
  g.stop = 400;
  dsaam::apps::TopologySpec spec = dsaam::apps::generate_topology(seed, g);
  spec.stop *= 1000;
  for (auto& f : spec.flows) {
    f.start *= 1000;
    for (auto& p : f.periods) p *= 1000;
  }
  return spec;
}

Outcome run(const dsaam::apps::TopologySpec& spec, dsaam::Executor executor, double factor,
            dsaam::LatePolicy late = dsaam::LatePolicy::kBlock,
            std::chrono::microseconds tolerance = {}) {
  dsaam::System sys;
  std::deque<dsaam::apps::SyntheticState> states;
  for (const auto& n : spec.nodes) {
    auto& node = sys.add_node(n.name);
    dsaam::apps::declare_synthetic_node(node, spec, states.emplace_back());
    node.set_late_policy(late, tolerance);
  }
  dsaam::RunOptions o;
  o.stop = spec.stop;
  o.executor = executor;
  o.pacing.factor = factor;
  Outcome out;
  out.stats = sys.run(o);
  for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
    out.digests.push_back(states[i].digest);
    out.consumed.push_back(sys.nodes()[i]->consumed());
    out.last = std::max(out.last, sys.nodes()[i]->time());
  }
  return out;
}

TEST(RealtimeTest, PacedRunsGiveTheUnpacedDigestsWithBothExecutors) {
  constexpr double kFactor = 25;
  for (const std::uint64_t seed : {3, 7}) {
    const auto spec = slow_topology(seed);
    const Outcome ref = run(spec, dsaam::Executor::kSingle, 0);
    ASSERT_GT(ref.last, 100000) << "seed " << seed;
    EXPECT_EQ(ref.stats.timing.factor, 0);
    for (const auto executor : {dsaam::Executor::kThreads, dsaam::Executor::kSingle}) {
      const Outcome paced = run(spec, executor, kFactor);
      EXPECT_EQ(paced.digests, ref.digests) << "seed " << seed << " " << to_string(executor);
      EXPECT_EQ(paced.consumed, ref.consumed);
      // Pacing paces: the last event waited for its deadline.
      EXPECT_GE(paced.stats.wall_s, static_cast<double>(paced.last) * 1e-6 / kFactor);
      const dsaam::TimingStats& t = paced.stats.timing;
      EXPECT_EQ(t.factor, kFactor);
      ASSERT_EQ(t.nodes.size(), spec.nodes.size());
      const dsaam::FlowTiming out = t.total(true), in = t.total(false);
      EXPECT_EQ(out.on_time + out.late, paced.stats.messages);
      EXPECT_EQ(out.lateness.count(), paced.stats.messages);
      EXPECT_EQ(in.on_time + in.late, paced.stats.queue_entries);
      EXPECT_EQ(out.dropped + in.dropped, 0u);
      for (const auto& n : t.nodes) EXPECT_TRUE(n.started) << n.node;
      std::cout << "seed " << seed << " " << to_string(executor) << ": wall " << paced.stats.wall_s
                << " s for " << static_cast<double>(paced.last) * 1e-6 / kFactor
                << " s paced; emitted lateness p99 " << out.lateness.quantile_ns(0.99) * 1e-3
                << " us\n";
    }
  }
}

TEST(RealtimeTest, DropLateWithNothingLateGivesTheBitsOfBlock) {
  const auto spec = slow_topology(11);
  const Outcome ref = run(spec, dsaam::Executor::kSingle, 0);
  // A tolerance no scheduling delay reaches: nothing is dropped, so nothing changes.
  const Outcome paced = run(spec, dsaam::Executor::kThreads, 25, dsaam::LatePolicy::kDropLate,
                            std::chrono::seconds(5));
  EXPECT_EQ(paced.digests, ref.digests);
  EXPECT_EQ(paced.stats.dropped, 0u);
}

TEST(RealtimeTest, PlanetsKeepTheirDigestWhenPaced) {
  for (const auto executor : {dsaam::Executor::kThreads, dsaam::Executor::kSingle}) {
    dsaam::System sys;
    std::vector<dsaam::apps::PlanetState> states(4);
    for (std::size_t i = 0; i < 4; ++i)
      dsaam::apps::declare_planet_node(
          sys.add_node(dsaam::apps::body_name(dsaam::apps::kBodies[i])), dsaam::apps::kBodies[i], 3,
          states[i]);
    dsaam::RunOptions o;
    o.stop = 100000;
    o.executor = executor;
    o.pacing.factor = 50;
    o.pacing.behind_threshold_s = 1e9;  // the machine cannot keep up: no warnings here
    const dsaam::RunStats st = sys.run(o);
    EXPECT_EQ(dsaam::apps::planets_digest(states), 0x79ad170bebe16502u) << to_string(executor);
    EXPECT_GE(st.wall_s, 99999 * 1e-6 / 50);
  }
}

// a -> b, one message per millisecond; a's producer stalls `stall` on message #5. b also
// ticks on a flow of its own, which tells when b went on.
struct Stalled {
  std::vector<dsaam::Time> consumed;  // timestamps b consumed
  Clock::time_point late_sent{};      // when a's stalled producer returned
  Clock::time_point tick_done{};      // when b emitted its tick of t = 12 ms
  dsaam::RunStats stats;
  std::uint64_t dropped = 0;
};

Stalled run_stalled(dsaam::LatePolicy policy, std::chrono::milliseconds stall) {
  dsaam::System sys;
  Stalled s;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  a.publish<int>("a/x", [&](dsaam::Time t, int& v) {
    v = static_cast<int>(t);
    if (t == 5000) {
      std::this_thread::sleep_for(stall);
      s.late_sent = Clock::now();
    }
    return t + 1000;
  });
  dsaam::InputOptions in;
  in.late = policy;
  // Far beyond what a loaded machine delays a thread, far below the stall.
  in.late_tolerance = std::chrono::milliseconds(50);
  b.subscribe<int>(
      "a/x",
      [&](const int& v, dsaam::Time t, dsaam::Time) {
        EXPECT_EQ(v, static_cast<int>(t));
        s.consumed.push_back(t);
      },
      in);
  b.publish<int>("b/tick", [&](dsaam::Time t, int&) {
    if (t == 12000) s.tick_done = Clock::now();
    return t + 1000;
  });
  dsaam::RunOptions o;
  o.stop = 40000;
  o.pacing.factor = 1;
  o.pacing.behind_threshold_s = 0.05;  // the stall's lateness, not a loaded machine's
  s.stats = sys.run(o);
  s.dropped = b.dropped();
  return s;
}

TEST(RealtimeTest, DropLateSkipsADelayedMessageCountsItAndDoesNotWaitForIt) {
  ::testing::internal::CaptureStderr();
  const Stalled s = run_stalled(dsaam::LatePolicy::kDropLate, std::chrono::milliseconds(500));
  const std::string log = ::testing::internal::GetCapturedStderr();
  // Message #5 (t = 5 ms) came 500 ms late, beyond the 50 ms tolerance: skipped, never
  // consumed; b went on (its tick at 12 ms) before it came. The messages that followed it
  // came after b had passed their timestamps (its ticks went on to 39 ms): skipped too,
  // never consumed out of order. Only the last one, at b's own last time, may be consumed,
  // if it is there when b looks for it.
  EXPECT_THAT(s.consumed, ::testing::Contains(0));
  EXPECT_THAT(s.consumed, ::testing::Contains(4000));
  EXPECT_THAT(s.consumed, ::testing::Each(::testing::AnyOf(::testing::Le(4000), 39000)));
  EXPECT_GE(s.dropped, 30u);
  EXPECT_EQ(s.stats.dropped, s.dropped);
  EXPECT_LT(s.tick_done, s.late_sent) << "b waited for the late message";
  const dsaam::FlowTiming in = s.stats.timing.total(false);
  EXPECT_EQ(in.dropped, s.dropped);
  EXPECT_EQ(in.on_time + in.late + in.dropped, 40u);
  EXPECT_GE(in.dropped_max_ns, 50000000);
  // Logged once for the flow when it happened, then summarised.
  EXPECT_THAT(
      log, ::testing::ContainsRegex("node .b. input .a/x.: message #[0-9]+ at t=[0-9]+ not there"));
  EXPECT_THAT(log, HasSubstr("skipped as late (drop_late"));
  // The JSON carries the count.
  EXPECT_THAT(s.stats.timing.to_json(),
              HasSubstr("\"dropped\": " + std::to_string(s.dropped) + ","));
}

TEST(RealtimeTest, BlockWaitsForADelayedMessageLosesNothingAndWarns) {
  ::testing::internal::CaptureStderr();
  const Stalled s = run_stalled(dsaam::LatePolicy::kBlock, std::chrono::milliseconds(150));
  const std::string log = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(s.consumed.size(), 40u);
  for (std::size_t k = 0; k < s.consumed.size(); ++k)
    EXPECT_EQ(s.consumed[k], static_cast<dsaam::Time>(k) * 1000);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_GT(s.tick_done, s.late_sent);  // lockstep: b's tick at 12 ms followed message #5
  EXPECT_GE(s.stats.timing.total(false).late, 1u);
  EXPECT_THAT(log, HasSubstr("dsaam: node 'b' is behind the wall clock: input 'a/x' at t=5000"));
}

// A node driven by its own loop (next() / send()) is paced too: the same sequence as
// unpaced, each message emitted no sooner than its deadline.
TEST(RealtimeTest, ManualNodeIsPacedAndKeepsItsSequence) {
  auto run_manual = [](double factor) {
    dsaam::System sys;
    auto& a = sys.add_node("a");
    auto& b = sys.add_node("b");
    std::vector<std::string> seen;
    std::vector<Clock::time_point> sent;
    a.publish<int>("a", [](dsaam::Time t, int& v) {
      v = static_cast<int>(t);
      return t + 1000;
    });
    a.subscribe<int>("b", [](const int&, dsaam::Time, dsaam::Time) {});
    const auto out = b.publish_manual<int>("b");
    b.subscribe<int>("a", [&](const int&, dsaam::Time t, dsaam::Time) {
      seen.push_back("a@" + std::to_string(t));
    });
    dsaam::RunOptions o;
    o.stop = 20000;
    o.pacing.factor = factor;
    const auto t0 = Clock::now();
    sys.start(o);
    dsaam::Time t = -1;
    while (b.next(&t)) {
      seen.push_back("b@" + std::to_string(t));
      b.send(out, static_cast<int>(t), t + 2000);
    }
    const dsaam::RunStats st = sys.join();
    return std::make_tuple(seen, st, Clock::now() - t0);
  };
  const auto [ref, ref_stats, ref_wall] = run_manual(0);
  const auto [paced, stats, wall] = run_manual(1);
  EXPECT_EQ(paced, ref);
  EXPECT_EQ(stats.messages, ref_stats.messages);
  // b's last message (t = 18 ms) and a's (19 ms) left no sooner than their deadlines.
  EXPECT_GE(wall, std::chrono::milliseconds(19));
  EXPECT_EQ(stats.timing.total(true).lateness.count(), stats.messages);
}

// A paced run stopped early by request_stop() is the run of that stop time: every node
// stops before it, nothing before it is lost, and the digests are those of an unpaced run
// to the same stop. The run's epoch is the one given.
TEST(RealtimeTest, RequestStopEndsAPacedRunAsItsStopTimeWould) {
  const auto spec = slow_topology(5);
  dsaam::System sys;
  std::deque<dsaam::apps::SyntheticState> states;
  for (const auto& n : spec.nodes)
    dsaam::apps::declare_synthetic_node(sys.add_node(n.name), spec, states.emplace_back());
  dsaam::RunOptions o;
  o.stop = dsaam::kTimeMax;  // only the request ends it
  o.pacing.factor = 1;
  o.epoch_realtime_ns = dsaam::Pacer::realtime_now_ns() + 20000000;
  EXPECT_THROW(dsaam::System().request_stop(), std::logic_error);  // not started
  sys.start(o);
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  const dsaam::Time stop = sys.request_stop(/*align=*/5000, /*margin=*/20000);
  const dsaam::RunStats stats = sys.join();
  EXPECT_EQ(stats.timing.epoch_realtime_ns, o.epoch_realtime_ns);
  EXPECT_EQ(stop % 5000, 0);
  // 100 ms of simulation time ran (120 ms less the 20 ms before the epoch), + the margin.
  EXPECT_GE(stop, 100000 + 20000);
  EXPECT_LT(stop, 100000 + 20000 + 200000);  // generous: a loaded machine
  dsaam::apps::TopologySpec ref = spec;
  ref.stop = stop;
  const Outcome unpaced = run(ref, dsaam::Executor::kThreads, 0);
  for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
    EXPECT_LT(sys.nodes()[i]->time(), stop) << spec.nodes[i].name;
    EXPECT_EQ(states[i].digest, unpaced.digests[i]) << spec.nodes[i].name;
    EXPECT_EQ(sys.nodes()[i]->consumed(), unpaced.consumed[i]) << spec.nodes[i].name;
  }
}

// A run as fast as possible, stopped by its stop flag (what SIGINT sets): every node stops
// before one time, past the furthest any had reached, under both executors; none waits for
// a message that will not come; the run is the run of that stop time (the margin, a
// simulated minute, is far more than a node runs while the request lands).
TEST(RealtimeTest, StopFlagEndsAnUnpacedRunAsItsStopTimeWould) {
  const auto spec = slow_topology(5);
  for (const dsaam::Executor executor : {dsaam::Executor::kThreads, dsaam::Executor::kSingle}) {
    dsaam::System sys;
    std::deque<dsaam::apps::SyntheticState> states;
    for (const auto& n : spec.nodes)
      dsaam::apps::declare_synthetic_node(sys.add_node(n.name), spec, states.emplace_back());
    std::atomic<int> flag{0};
    dsaam::RunOptions o;
    o.stop = dsaam::kTimeMax;  // only the flag ends it
    o.executor = executor;
    o.stop_flag = &flag;
    o.stop_align = 1000;
    o.stop_margin = 60000000;
    std::thread raise([&flag] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      flag = 2;
    });
    const dsaam::RunStats stats = sys.run(o);
    raise.join();
    ASSERT_NE(stats.stopped_at, dsaam::kTimeMax);
    EXPECT_EQ(stats.stopped_at % 1000, 0);
    EXPECT_TRUE(stats.stop_exact);
    dsaam::apps::TopologySpec ref = spec;
    ref.stop = stats.stopped_at;
    const Outcome whole = run(ref, executor, 0);
    for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
      EXPECT_LT(sys.nodes()[i]->time(), stats.stopped_at) << spec.nodes[i].name;
      EXPECT_EQ(states[i].digest, whole.digests[i]) << spec.nodes[i].name;
      EXPECT_EQ(sys.nodes()[i]->consumed(), whole.consumed[i]) << spec.nodes[i].name;
    }
    // A later request changes nothing.
    EXPECT_EQ(sys.request_stop(), stats.stopped_at);
  }
}

}  // namespace
