// SPDX-License-Identifier: MIT
#include "dsaam/apps/topology_spec.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shell.hpp"

#include <array>
#include <cstdio>
#include <memory>
#include <string>

namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

constexpr const char* kGood = R"(
stop: 100
nodes:
  - name: a
    work: 3
  - name: b
flows:
  - name: a/pos
    from: a
    to: [b]
    start: 0
    period: [4, 6]
    type: pred
    queue: 2
  - name: b/pos
    from: b
    to: a
    period: 5
    type: obs
)";

std::string parse_error(const std::string& yaml) {
  try {
    dsaam::apps::parse_topology(yaml, "t.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an error for:\n" << yaml;
  return {};
}

TEST(TopologySpecTest, ParsesEveryKeyAndRoundTripsThroughYaml) {
  const auto spec = dsaam::apps::parse_topology(kGood);
  ASSERT_EQ(spec.nodes.size(), 2u);
  EXPECT_EQ(spec.nodes[0].work, 3u);
  ASSERT_EQ(spec.flows.size(), 2u);
  EXPECT_EQ(spec.flows[0].periods, (std::vector<dsaam::Time>{4, 6}));
  EXPECT_EQ(spec.flows[0].queue, 2u);
  EXPECT_EQ(spec.flows[1].to, std::vector<std::string>{"a"});
  EXPECT_EQ(spec.flows[1].type, dsaam::FlowType::kObservation);
  EXPECT_EQ(spec.flows[1].queue, 3u);
  const auto again = dsaam::apps::parse_topology(dsaam::apps::to_yaml(spec));
  EXPECT_EQ(dsaam::apps::to_yaml(again), dsaam::apps::to_yaml(spec));
  EXPECT_EQ(dsaam::apps::expected_messages(spec), (std::vector<std::uint64_t>{20, 20}));
}

TEST(TopologySpecTest, ErrorsNameTheFileTheEntryAndTheKey) {
  std::string y = kGood;
  EXPECT_THAT(parse_error("stop: 10\nnodes: []\n"),
              HasSubstr("t.yaml: 'nodes' must be a non-empty list"));
  EXPECT_THAT(parse_error(std::string(kGood).replace(y.find("period: 5"), 9, "period: 0")),
              HasSubstr("t.yaml: flows[1] (b/pos): 'period' must be > 0, got 0"));
  EXPECT_THAT(parse_error(std::string(kGood).replace(y.find("to: a"), 5, "to: z")),
              HasSubstr("flows[1] (b/pos): 'to' names node 'z' that is not in nodes"));
  EXPECT_THAT(parse_error(std::string(kGood).replace(y.find("type: obs"), 9, "type: xyz")),
              HasSubstr("'type' must be pred or obs, got 'xyz'"));
  EXPECT_THAT(parse_error(std::string(kGood).replace(y.find("queue: 2"), 8, "queue: 0")),
              HasSubstr("flows[0] (a/pos): 'queue' must be >= 1, got 0"));
  EXPECT_THAT(parse_error(std::string(kGood).replace(y.find("stop: 100"), 9, "stop: abc")),
              HasSubstr("'stop' must be an integer, got 'abc'"));
  EXPECT_THAT(parse_error(std::string(kGood) + "extra: 1\n"), HasSubstr("unknown key 'extra'"));
  EXPECT_THAT(parse_error("stop: [1\n"), HasSubstr("not valid YAML"));
}

TEST(TopologySpecTest, GeneratorIsSeededAndWellFormed) {
  const auto a = dsaam::apps::to_yaml(dsaam::apps::generate_topology(5));
  EXPECT_EQ(a, dsaam::apps::to_yaml(dsaam::apps::generate_topology(5)));
  EXPECT_NE(a, dsaam::apps::to_yaml(dsaam::apps::generate_topology(6)));
  EXPECT_NO_THROW(dsaam::apps::parse_topology(a));
}

// The command line: per-node lines on success, a non-zero exit with the reason otherwise.
using dsaam::test::sh;

TEST(DsaamCliTest, RunPrintsOneLinePerNodeThenTotals) {
  const std::string path = ::testing::TempDir() + "/good.yaml";
  FILE* f = fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  fputs(kGood, f);
  fclose(f);
  for (const char* exec : {"threads", "single"}) {
    const auto [rc, out] =
        sh(std::string(SKYOBS_BIN) + " dsaam run " + path + " --executor " + exec);
    ASSERT_EQ(rc, 0) << out;
    EXPECT_THAT(out, HasSubstr("node a t=95 consumed=20 digest="));
    EXPECT_THAT(out, HasSubstr("node b t=95 consumed=20 digest="));
    EXPECT_THAT(out, HasSubstr("total messages=40 queue_entries=40 wall_s="));
    EXPECT_THAT(out, HasSubstr("messages/s="));
  }
  EXPECT_EQ(sh(std::string(SKYOBS_BIN) + " dsaam run " + path + " --executor threads")
                .second.substr(0, 80),
            sh(std::string(SKYOBS_BIN) + " dsaam run " + path + " --executor single")
                .second.substr(0, 80));
}

TEST(DsaamCliTest, BadTopologyExitsNonZeroWithTheReason) {
  const std::string path = ::testing::TempDir() + "/cycle.yaml";
  FILE* f = fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  fputs(
      "stop: 10\nnodes: [{name: a}, {name: b}]\nflows:\n"
      "  - {name: x, from: a, to: [b], period: 1, type: obs}\n"
      "  - {name: y, from: b, to: [a], period: 1, type: obs}\n",
      f);
  fclose(f);
  const auto [rc, out] = sh(std::string(SKYOBS_BIN) + " dsaam run " + path);
  EXPECT_NE(rc, 0);
  EXPECT_THAT(out, HasSubstr("directed cycle of observation flows"));
  const auto [rc2, out2] = sh(std::string(SKYOBS_BIN) + " dsaam run /nonexistent.yaml");
  EXPECT_NE(rc2, 0);
  EXPECT_THAT(out2, HasSubstr("/nonexistent.yaml: cannot open topology file"));
}

TEST(DsaamCliTest, PlanetsEndsWithMessagesPerSecond) {
  const auto [rc, out] =
      sh(std::string(SKYOBS_BIN) + " dsaam planets --stop 2000 --executor single");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_THAT(out, HasSubstr("messages: 8334 queue_entries: 10668"));
  EXPECT_THAT(out, MatchesRegex("(.|\n)*\nmessages/s: [0-9]+\n$"));
}

}  // namespace
