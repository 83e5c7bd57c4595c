// SPDX-License-Identifier: MIT
// The pull API of thesis listing 2.2: a node driven by its own loop with next() / send().
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dsaam/error.hpp"
#include "dsaam/system.hpp"

namespace {

using dsaam::Time;
using ::testing::HasSubstr;

dsaam::RunOptions opts(Time stop) {
  dsaam::RunOptions o;
  o.stop = stop;
  return o;
}

// Fig. 2.6 loop with b written as a loop of its own: the same sequence as fig. 2.7.
TEST(ManualNodeTest, LoopDrivenNodeFollowsTheSameRules) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  std::vector<std::string> lb;
  a.publish<int>("a", [](Time t, int& v) {
    v = static_cast<int>(t);
    return t + 1;
  });
  a.subscribe<int>("b", [](const int&, Time, Time) {});
  const auto out = b.publish_manual<int>("b");
  b.subscribe<int>("a", [&](const int& v, Time t, Time) {
    EXPECT_EQ(v, t);
    lb.push_back("consume a@" + std::to_string(t));
  });
  sys.start(opts(5));
  Time t = -1;
  while (b.next(&t)) {
    lb.push_back("emit b@" + std::to_string(t));
    b.send(out, static_cast<int>(10 * t), t + 2);
  }
  const auto st = sys.join();
  EXPECT_EQ(lb,
            (std::vector<std::string>{"emit b@0", "consume a@0", "consume a@1", "emit b@2",
                                      "consume a@2", "consume a@3", "emit b@4", "consume a@4"}));
  EXPECT_EQ(st.messages, 5u + 3u);
  EXPECT_TRUE(b.finished());
}

TEST(ManualNodeTest, SendingTheWrongOutputOrStepBackIsAContractError) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  const auto x = a.publish_manual<int>("x");
  const auto y = a.publish_manual<int>("y", [] {
    dsaam::OutputOptions o;
    o.start = 3;
    return o;
  }());
  b.subscribe<int>("x", [](const int&, Time, Time) {});
  b.subscribe<int>("y", [](const int&, Time, Time) {});
  sys.start(opts(10));
  EXPECT_THROW(a.send(x, 1, 1), dsaam::ContractError);  // before next(): nothing is due
  Time t;
  ASSERT_TRUE(a.next(&t));
  EXPECT_EQ(t, 0);
  try {
    a.send(y, 1, 5);
    FAIL();
  } catch (const dsaam::ContractError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("node 'a': send on flow 'y' at t=3 but the output due is 'x' at t=0"));
  }
  try {
    a.send(x, 1, 0);
    FAIL();
  } catch (const dsaam::ContractError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("next timestamp 0 is not after the message's t=0"));
  }
  a.send(x, 1, 4);
  ASSERT_TRUE(a.next(&t));
  EXPECT_EQ(t, 3);  // y at 3 comes before x at 4
  a.send(y, 2, 20);
  ASSERT_TRUE(a.next(&t));
  EXPECT_EQ(t, 4);
  a.send(x, 3, 20);
  EXPECT_FALSE(a.next(&t));
  sys.join();
  EXPECT_EQ(b.consumed(), 3u);
}

TEST(ManualNodeTest, RunRefusesManualNodesAndAnotherNodesErrorStopsNext) {
  {
    dsaam::System sys;
    auto& a = sys.add_node("a");
    a.publish_manual<int>("x");
    EXPECT_THROW(sys.run(opts(10)), dsaam::TopologyError);
  }
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  const auto x = a.publish_manual<int>("x");
  b.subscribe<int>("x", [](const int&, Time t, Time) {
    if (t == 7) throw std::runtime_error("boom");
  });
  b.publish<int>("y", [](Time t, int&) { return t + 1; });
  a.subscribe<int>("y", [](const int&, Time, Time) {});
  sys.start(opts(1000));
  Time t;
  try {
    while (a.next(&t)) a.send(x, 0, t + 1);
    FAIL() << "next() went on after b failed";
  } catch (const dsaam::NodeError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("the simulation stopped"));
  }
  try {
    sys.join();
    FAIL();
  } catch (const dsaam::NodeError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("node 'b': consumer of flow 'x' at t=7 threw: boom"));
  }
}

}  // namespace
