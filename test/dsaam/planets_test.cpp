// SPDX-License-Identifier: MIT
#include "dsaam/apps/planets.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "dsaam/system.hpp"

namespace {

using dsaam::apps::PlanetState;

struct Result {
  std::uint64_t digest;
  dsaam::RunStats stats;
  std::vector<PlanetState> states;
};

Result run_planets(dsaam::Time stop, std::size_t queue, dsaam::Executor e,
                   std::vector<int> cpus = {}) {
  dsaam::System sys;
  std::vector<PlanetState> states(4);
  for (std::size_t i = 0; i < 4; ++i)
    dsaam::apps::declare_planet_node(sys.add_node(dsaam::apps::body_name(dsaam::apps::kBodies[i])),
                                     dsaam::apps::kBodies[i], queue, states[i]);
  dsaam::RunOptions o;
  o.stop = stop;
  o.executor = e;
  o.cpus = std::move(cpus);
  const dsaam::RunStats st = sys.run(o);
  return {dsaam::apps::planets_digest(states), st, states};
}

TEST(PlanetsTest, MessageCountsFollowThePeriods) {
  const Result r = run_planets(12000, 3, dsaam::Executor::kSingle);
  // red 3000, green 4000, blue 6000, yellow 12000 steps; two flows each.
  EXPECT_EQ(r.stats.messages, 2u * (3000 + 4000 + 6000 + 12000));
  // Sinks: red -> green, yellow; green -> blue, yellow; blue -> yellow; yellow -> red.
  EXPECT_EQ(r.stats.queue_entries, 2u * (2 * 3000 + 2 * 4000 + 6000 + 12000));
  EXPECT_EQ(r.states[0].t, 11996);
  EXPECT_EQ(r.states[3].t, 11999);
}

TEST(PlanetsTest, FinalStateIsBitIdenticalForAnyQueueExecutorAndPinning) {
  const Result ref = run_planets(20000, 3, dsaam::Executor::kSingle);
  // The bodies really move and interact (a frozen simulation would pass trivially).
  EXPECT_NE(ref.states[3].pos.x, 250.0);
  for (std::size_t q : {1u, 2u, 3u, 5u, 16u}) {
    EXPECT_EQ(run_planets(20000, q, dsaam::Executor::kSingle).digest, ref.digest) << "q=" << q;
    EXPECT_EQ(run_planets(20000, q, dsaam::Executor::kThreads).digest, ref.digest) << "q=" << q;
  }
  EXPECT_EQ(run_planets(20000, 3, dsaam::Executor::kThreads, {0}).digest, ref.digest);
  EXPECT_EQ(run_planets(20000, 3, dsaam::Executor::kThreads, {0, 1}).digest, ref.digest);
}

TEST(PlanetsTest, DifferentStopGivesDifferentState) {
  EXPECT_NE(run_planets(20000, 3, dsaam::Executor::kSingle).digest,
            run_planets(20004, 3, dsaam::Executor::kSingle).digest);
}

}  // namespace
