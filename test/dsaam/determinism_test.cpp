// SPDX-License-Identifier: MIT
// Same inputs, same bits: whatever the thread timing, the executor, the queue sizes.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <random>
#include <thread>
#include <vector>

#include "dsaam/apps/synthetic.hpp"
#include "dsaam/apps/topology_spec.hpp"
#include "dsaam/system.hpp"

namespace {

using dsaam::apps::SyntheticState;
using dsaam::apps::TopologySpec;

struct Outcome {
  std::vector<std::uint64_t> digests;
  std::vector<std::uint64_t> consumed;
  std::vector<std::uint64_t> emitted;
  std::vector<dsaam::Time> times;
};

// Runs `spec`; with delay_seed != 0, every callback first sleeps 0-30 us drawn from a
// generator seeded per node and run, which shuffles the threads' timing.
Outcome run(const TopologySpec& spec, dsaam::Executor executor, std::uint64_t delay_seed = 0) {
  dsaam::System sys;
  std::deque<SyntheticState> states;
  std::deque<std::mt19937_64> rngs;
  for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
    auto& node = sys.add_node(spec.nodes[i].name);
    states.emplace_back();
    rngs.emplace_back(delay_seed * 1000003 + i);
    dsaam::apps::declare_synthetic_node(node, spec, states.back());
  }
  if (delay_seed != 0) {
    // Each node also publishes "<name>/jitter", a flow without sinks whose producer
    // sleeps: it moves the threads' timing and changes no digest (nobody consumes it).
    for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
      auto& rng = rngs[i];
      dsaam::OutputOptions o;
      o.start = 0;
      sys.node(spec.nodes[i].name)
          .publish<int>(
              spec.nodes[i].name + "/jitter",
              [&rng](dsaam::Time t, int&) {
                std::this_thread::sleep_for(std::chrono::microseconds(rng() % 30));
                return t + 1 + static_cast<dsaam::Time>(rng() % 3);
              },
              o);
    }
  }
  dsaam::RunOptions opt;
  opt.stop = spec.stop;
  opt.executor = executor;
  sys.run(opt);
  Outcome out;
  for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
    out.digests.push_back(states[i].digest);
    out.consumed.push_back(sys.nodes()[i]->consumed());
    out.emitted.push_back(sys.nodes()[i]->emitted());
    out.times.push_back(sys.nodes()[i]->time());
  }
  return out;
}

TEST(DeterminismTest, TwentyRunsWithRandomThreadDelaysGiveIdenticalDigests) {
  dsaam::apps::GenerateOptions g;
  g.min_nodes = 5;
  g.max_nodes = 5;
  g.stop = 300;
  const TopologySpec spec = dsaam::apps::generate_topology(7, g);
  const Outcome ref = run(spec, dsaam::Executor::kSingle);
  for (std::uint64_t r = 1; r <= 20; ++r) {
    const Outcome o = run(spec, dsaam::Executor::kThreads, r);
    ASSERT_EQ(o.digests, ref.digests) << "run " << r;
    ASSERT_EQ(o.consumed, ref.consumed) << "run " << r;
  }
}

// >= 200 generated well-formed topologies (cycles, fan-out, variable periods, mixed flow
// types, queues 1-4): all finish, threads == single, and every flow's message count is
// what its periods give (nothing lost, nothing extra).
TEST(DeterminismTest, GeneratedTopologiesAgreeAcrossExecutorsAndLoseNothing) {
  int with_obs = 0, with_cycle = 0;
  for (std::uint64_t seed = 1; seed <= 220; ++seed) {
    const TopologySpec spec = dsaam::apps::generate_topology(seed);
    const Outcome single = run(spec, dsaam::Executor::kSingle);
    const Outcome threads = run(spec, dsaam::Executor::kThreads);
    ASSERT_EQ(single.digests, threads.digests) << "seed " << seed << "\n" << to_yaml(spec);
    ASSERT_EQ(single.consumed, threads.consumed) << "seed " << seed;
    ASSERT_EQ(single.times, threads.times) << "seed " << seed;

    const auto expected = dsaam::apps::expected_messages(spec);
    std::vector<std::uint64_t> want_emitted(spec.nodes.size(), 0),
        want_consumed(spec.nodes.size(), 0);
    bool obs = false;
    for (std::size_t k = 0; k < spec.flows.size(); ++k) {
      const auto& f = spec.flows[k];
      obs = obs || f.type == dsaam::FlowType::kObservation;
      for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
        if (spec.nodes[i].name == f.from) want_emitted[i] += expected[k];
        for (const auto& t : f.to)
          if (t == spec.nodes[i].name) want_consumed[i] += expected[k];
      }
    }
    ASSERT_EQ(single.emitted, want_emitted) << "seed " << seed;
    ASSERT_EQ(single.consumed, want_consumed) << "seed " << seed;
    with_obs += obs;
    // A 2-cycle a->b->a exists in most generated topologies; count them to be sure.
    bool cycle = false;
    for (const auto& f : spec.flows)
      for (const auto& g2 : spec.flows)
        for (const auto& t : f.to)
          for (const auto& u : g2.to) cycle = cycle || (t == g2.from && u == f.from);
    with_cycle += cycle;
  }
  EXPECT_GT(with_obs, 50) << "the generator should mix flow types";
  EXPECT_GT(with_cycle, 100) << "the generator should make cycles";
}

}  // namespace
