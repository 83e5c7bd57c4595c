// SPDX-License-Identifier: MIT
// The figures of a paced run: lateness quantiles, their text for gathering across
// processes, the JSON, and the parsing of the pacing options.
#include "dsaam/timing.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

#include "dsaam/pacing.hpp"

namespace {

using ::testing::HasSubstr;

TEST(LatenessHistogramTest, QuantilesAreWithinABucketOfTheExactOnes) {
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> d(10.0, 2.0);  // ~20 us, spread over decades
  dsaam::LatenessHistogram h;
  std::vector<std::int64_t> v;
  for (int i = 0; i < 20000; ++i) {
    v.push_back(static_cast<std::int64_t>(d(rng)));
    h.add(v.back());
  }
  std::sort(v.begin(), v.end());
  for (const double q : {0.01, 0.5, 0.9, 0.99, 1.0}) {
    const std::int64_t exact = v[static_cast<std::size_t>(std::ceil(q * v.size())) - 1];
    const std::int64_t got = h.quantile_ns(q);
    EXPECT_GE(got, exact) << q;
    EXPECT_LE(got, exact + exact / 16 + 1) << q;
  }
  EXPECT_EQ(h.max_ns(), v.back());
  EXPECT_EQ(h.count(), v.size());
  EXPECT_EQ(h.quantile_ns(1.0), v.back());
}

TEST(LatenessHistogramTest, SmallAndNegativeValuesAreExact) {
  dsaam::LatenessHistogram h;
  EXPECT_EQ(h.quantile_ns(0.5), 0);
  h.add(-50);  // performed before its deadline cannot happen; counted as 0
  h.add(3);
  h.add(7);
  EXPECT_EQ(h.quantile_ns(0.0), 0);
  EXPECT_EQ(h.quantile_ns(0.5), 3);
  EXPECT_EQ(h.quantile_ns(1.0), 7);
}

TEST(LatenessHistogramTest, TextRoundTripsAndMerges) {
  dsaam::LatenessHistogram a, b, back;
  for (std::int64_t x = 1; x < 1000000; x = x * 3 + 1) a.add(x);
  b.add(12345678);
  ASSERT_TRUE(back.from_text(a.to_text()));
  EXPECT_EQ(back.to_text(), a.to_text());
  EXPECT_EQ(back.quantile_ns(0.5), a.quantile_ns(0.5));
  back.merge(b);
  EXPECT_EQ(back.count(), a.count() + 1);
  EXPECT_EQ(back.max_ns(), 12345678);
  dsaam::LatenessHistogram empty;
  ASSERT_TRUE(back.from_text(empty.to_text()));
  EXPECT_EQ(back.count(), 0u);
  EXPECT_FALSE(back.from_text("3 10 5 1:2"));  // counts do not add up
  EXPECT_FALSE(back.from_text("garbage"));
  EXPECT_FALSE(back.from_text("1 1 1 99999:1"));  // no such bucket
}

TEST(TimingStatsTest, JsonAndSummaryCarryEveryFigure) {
  dsaam::TimingStats t;
  t.factor = 0.5;
  t.epoch_realtime_ns = 1700000000000000000;
  t.late_threshold_s = 1e-3;
  for (const char* name : {"a", "b\"q"}) {
    dsaam::NodeTiming n;
    n.node = name;
    n.started = true;
    n.first_lateness_ns = name[0] == 'a' ? 1000 : 4000;
    dsaam::FlowTiming f;
    f.flow = std::string(name) + "/x";
    f.output = true;
    f.on_time = 2;
    f.late = 1;
    f.lateness.add(100);
    f.lateness.add(200);
    f.lateness.add(2000000);
    n.flows.push_back(f);
    dsaam::FlowTiming g;
    g.flow = "c/y";
    g.dropped = 4;
    g.dropped_max_ns = 9000000;
    n.flows.push_back(g);
    t.nodes.push_back(n);
  }
  EXPECT_EQ(t.start_skew_ns(), 3000);
  const dsaam::FlowTiming out = t.total(true);
  EXPECT_EQ(out.on_time, 4u);
  EXPECT_EQ(out.late, 2u);
  EXPECT_EQ(out.lateness.max_ns(), 2000000);
  EXPECT_EQ(t.total(false).dropped, 8u);
  const std::string json = t.to_json();
  EXPECT_THAT(json, HasSubstr("\"factor\": 0.5,"));
  EXPECT_THAT(json, HasSubstr("\"epoch_realtime_ns\": 1700000000000000000,"));
  EXPECT_THAT(json, HasSubstr("\"start_skew_ns\": 3000,"));
  EXPECT_THAT(json, HasSubstr("\"outputs\": {\"messages\": 6, \"on_time\": 4, \"late\": 2,"));
  EXPECT_THAT(json, HasSubstr("\"inputs\": {\"messages\": 8, \"on_time\": 0, \"late\": 0, "
                              "\"dropped\": 8, \"dropped_max_lateness_ns\": 9000000"));
  EXPECT_THAT(json, HasSubstr("\"node\": \"b\\\"q\""));
  EXPECT_THAT(json, HasSubstr("\"max\": 2000000"));
  EXPECT_EQ(std::count(json.begin(), json.end(), '{'), std::count(json.begin(), json.end(), '}'));
  EXPECT_EQ(std::count(json.begin(), json.end(), '['), std::count(json.begin(), json.end(), ']'));
  const std::string text = t.summary();
  EXPECT_THAT(text, HasSubstr("timing: realtime factor 0.5"));
  EXPECT_THAT(text, HasSubstr("timing: emitted on_time=4 late=2 dropped=0"));
  EXPECT_THAT(text, HasSubstr("timing: start skew 3.0 us"));
  EXPECT_THAT(text, HasSubstr("timing: node a consumes c/y on_time=0 late=0 dropped=4"));
}

TEST(PacingTest, OptionsAreParsedOrRefusedNamingTheValue) {
  EXPECT_EQ(dsaam::parse_pacing_factor("1"), 1.0);
  EXPECT_EQ(dsaam::parse_pacing_factor("0.5"), 0.5);
  EXPECT_EQ(dsaam::parse_pacing_factor("4"), 4.0);
  for (const char* bad : {"0", "-1", "", "x", "2s", "nan", "inf"})
    EXPECT_THROW(dsaam::parse_pacing_factor(bad), std::invalid_argument) << bad;
  try {
    dsaam::parse_pacing_factor("-3", "--speed");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("--speed -3"));
  }
  EXPECT_EQ(dsaam::parse_late_policy("block"), dsaam::LatePolicy::kBlock);
  EXPECT_EQ(dsaam::parse_late_policy("drop_late"), dsaam::LatePolicy::kDropLate);
  EXPECT_THROW(dsaam::parse_late_policy("drop"), std::invalid_argument);
  EXPECT_EQ(dsaam::pacing_factor_text(0), "off");
  EXPECT_EQ(dsaam::pacing_factor_text(0.25), "0.25");
}

TEST(PacingTest, DeadlinesAreEpochPlusTimeOverFactor) {
  const std::int64_t epoch = dsaam::Pacer::realtime_now_ns();
  for (const double f : {1.0, 0.5, 4.0}) {
    dsaam::PacingOptions o;
    o.factor = f;
    const dsaam::Pacer p(o, epoch);
    EXPECT_EQ(p.deadline(0), p.epoch());
    EXPECT_EQ((p.deadline(1000000) - p.epoch()).count(), static_cast<std::int64_t>(1e9 / f)) << f;
    EXPECT_EQ((p.deadline(3) - p.epoch()).count(), static_cast<std::int64_t>(3000 / f)) << f;
  }
  dsaam::PacingOptions off;
  EXPECT_THROW(dsaam::Pacer(off, epoch), std::invalid_argument);
  // The conversion of the agreed epoch to the steady clock: within a millisecond of now.
  dsaam::PacingOptions o;
  o.factor = 1;
  const dsaam::Pacer now(o, dsaam::Pacer::realtime_now_ns());
  EXPECT_LT(std::chrono::abs(now.epoch() - dsaam::Pacer::Clock::now()),
            std::chrono::milliseconds(1));
}

}  // namespace
