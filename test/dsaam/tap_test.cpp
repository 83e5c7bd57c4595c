// SPDX-License-Identifier: MIT
// Passive taps: see every message of a flow in order, change nothing, never block a source.
#include "dsaam/tap.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <thread>

#include <map>
#include "dsaam/apps/wire_types.hpp"

#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/error.hpp"
#include "dsaam/system.hpp"

namespace {

using dsaam::Time;
using dsaam::apps::SyntheticState;

std::vector<std::uint64_t> run(const dsaam::apps::TopologySpec& spec, dsaam::Executor e,
                               std::function<void(dsaam::System&)> add_taps) {
  dsaam::System sys;
  std::deque<SyntheticState> states;
  for (const auto& n : spec.nodes) {
    states.emplace_back();
    dsaam::apps::declare_synthetic_node(sys.add_node(n.name), spec, states.back());
  }
  if (add_taps) add_taps(sys);
  dsaam::RunOptions o;
  o.stop = spec.stop;
  o.executor = e;
  sys.run(o);
  std::vector<std::uint64_t> d;
  for (const auto& s : states) d.push_back(s.digest);
  return d;
}

class TapTest : public ::testing::TestWithParam<dsaam::Executor> {};

TEST_P(TapTest, SeesEveryMessageInOrderAndChangesNothing) {
  const auto spec = dsaam::apps::generate_topology(12);
  const auto ref = run(spec, GetParam(), nullptr);
  std::map<std::string, std::vector<Time>> seen;
  std::map<std::string, std::vector<Time>> typed;
  const auto with_tap = run(spec, GetParam(), [&](dsaam::System& sys) {
    sys.tap({}, [&](const std::string& flow, const dsaam::Message& m) {
      seen[flow].push_back(m.t);
      std::this_thread::sleep_for(std::chrono::microseconds(20));  // a slow observer
    });
    const std::string f0 = spec.flows[0].name;
    sys.tap<dsaam::synthetic_t>(f0, [&typed, f0](const dsaam::synthetic_t& m, Time t, Time) {
      EXPECT_EQ(m.utime, t);
      typed[f0].push_back(t);
    });
  });
  EXPECT_EQ(with_tap, ref);
  const auto expected = dsaam::apps::expected_messages(spec);
  for (std::size_t k = 0; k < spec.flows.size(); ++k) {
    const auto& ts = seen[spec.flows[k].name];
    ASSERT_EQ(ts.size(), expected[k]) << spec.flows[k].name;
    for (std::size_t i = 1; i < ts.size(); ++i) ASSERT_LT(ts[i - 1], ts[i]);
  }
  EXPECT_EQ(typed[spec.flows[0].name], seen[spec.flows[0].name]);
}

INSTANTIATE_TEST_SUITE_P(BothExecutors, TapTest,
                         ::testing::Values(dsaam::Executor::kThreads, dsaam::Executor::kSingle),
                         [](const auto& info) {
                           return std::string(dsaam::to_string(info.param));
                         });

TEST(TapTest, NeverBlocksTheSourceEvenWhenItsConsumerIsStuck) {
  std::atomic<bool> release{false};
  std::atomic<int> produced{0};
  dsaam::Tap tap([&](const std::string&, const dsaam::Message&) {
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  const std::string flow = "f";
  for (int i = 0; i < 10000; ++i) {
    dsaam::Message m;
    m.t = i;
    m.next = i + 1;
    tap.push(&flow, m);
    ++produced;
  }
  EXPECT_EQ(produced, 10000);  // all pushed while the consumer sits on the first one
  EXPECT_LE(tap.delivered(), 1u);
  release = true;
  tap.finish();
  EXPECT_EQ(tap.delivered(), 10000u);
}

TEST(TapTest, UnknownFlowOrWrongTypeIsATopologyError) {
  dsaam::apps::TopologySpec spec = dsaam::apps::generate_topology(1);
  EXPECT_THROW(run(spec, dsaam::Executor::kSingle,
                   [](dsaam::System& s) {
                     s.tap({"nope"}, [](const std::string&, const dsaam::Message&) {});
                   }),
               dsaam::TopologyError);
  EXPECT_THROW(run(spec, dsaam::Executor::kSingle,
                   [&](dsaam::System& s) {
                     s.tap<double>(spec.flows[0].name, [](const double&, Time, Time) {});
                   }),
               dsaam::TopologyError);
}

}  // namespace
