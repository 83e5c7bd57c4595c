// SPDX-License-Identifier: MIT
// Every contract and topology error, and what its message names.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "dsaam/error.hpp"
#include "dsaam/inproc/inproc_transport.hpp"
#include "dsaam/system.hpp"

namespace {

using dsaam::Executor;
using dsaam::FlowType;
using dsaam::Time;
using ::testing::HasSubstr;

dsaam::OutputOptions out_opts(Time start, FlowType type = FlowType::kPrediction) {
  dsaam::OutputOptions o;
  o.start = start;
  o.type = type;
  return o;
}

void source(dsaam::Node& n, const std::string& flow, FlowType type = FlowType::kPrediction) {
  n.publish<int>(
      flow, [](Time t, int&) { return t + 1; }, out_opts(0, type));
}
void sink(dsaam::Node& n, const std::string& flow) {
  n.subscribe<int>(flow, [](const int&, Time, Time) {});
}

std::string topology_error(dsaam::System& sys) {
  try {
    sys.topology();
  } catch (const dsaam::TopologyError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a TopologyError";
  return {};
}

TEST(TopologyTest, InputWithoutSourceNamesNodeAndFlow) {
  dsaam::System sys;
  sink(sys.add_node("c"), "ghost/pos");
  EXPECT_THAT(topology_error(sys),
              HasSubstr("node 'c' subscribes to flow 'ghost/pos' but no node publishes it"));
}

TEST(TopologyTest, SelfLoopIsRejected) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  source(a, "a/pos");
  sink(a, "a/pos");
  EXPECT_THAT(topology_error(sys),
              HasSubstr("node 'a' subscribes to its own flow 'a/pos' (self loop"));
}

TEST(TopologyTest, ObservationCycleIsRejectedAndNamed) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  auto& c = sys.add_node("c");
  source(a, "a/x", FlowType::kObservation);
  sink(b, "a/x");
  source(b, "b/x", FlowType::kObservation);
  sink(c, "b/x");
  source(c, "c/x", FlowType::kObservation);
  sink(a, "c/x");
  EXPECT_THAT(topology_error(sys),
              HasSubstr("directed cycle of observation flows: a -(a/x)-> b -(b/x)-> c -(c/x)-> a"));
}

TEST(TopologyTest, CycleWithOnePredictionFlowIsAccepted) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  source(a, "a/x", FlowType::kObservation);
  sink(b, "a/x");
  source(b, "b/x", FlowType::kPrediction);
  sink(a, "b/x");
  EXPECT_NO_THROW(sys.topology());
  EXPECT_NO_THROW(sys.run([] {
    dsaam::RunOptions o;
    o.stop = 50;
    return o;
  }()));
  EXPECT_EQ(sys.node("a").consumed(), 50u);
}

TEST(TopologyTest, TwoSourcesTypeMismatchAndDeclaredSinksAreChecked) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  auto& c = sys.add_node("c");
  source(a, "f");
  source(b, "f");
  dsaam::OutputOptions o = out_opts(0);
  o.sinks = {"c", "nobody"};
  a.publish<double>(
      "g", [](Time t, double&) { return t + 1; }, o);
  sink(c, "g");  // int, but g carries double
  const std::string what = topology_error(sys);
  EXPECT_THAT(what, HasSubstr("flow 'f' is published by both 'a' and 'b'"));
  EXPECT_THAT(what, HasSubstr("flow 'g': 'a' publishes type"));
  EXPECT_THAT(what, HasSubstr("flow 'g' declares sink 'nobody' but there is no node 'nobody'"));
}

TEST(TopologyTest, DuplicateNamesAndBadQueueAreRejected) {
  dsaam::System sys;
  sys.add_node("a");
  EXPECT_THROW(sys.add_node("a"), dsaam::TopologyError);
  EXPECT_THROW(dsaam::Node("x", 0), dsaam::TopologyError);
  auto& b = sys.add_node("b");
  source(b, "b/x");
  EXPECT_THROW(source(b, "b/x"), dsaam::TopologyError);
}

class ContractTest : public ::testing::TestWithParam<Executor> {
 protected:
  dsaam::RunOptions opts(Time stop) const {
    dsaam::RunOptions o;
    o.stop = stop;
    o.executor = GetParam();
    return o;
  }
};

// "Stepping back in time": a producer whose next timestamp does not move forward.
TEST_P(ContractTest, NextTimestampMustMoveForward) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  a.publish<int>(
      "a/pos", [](Time t, int&) { return t < 6 ? t + 3 : t - 1; }, out_opts(0));
  sink(b, "a/pos");
  try {
    sys.run(opts(100));
    FAIL() << "expected a ContractError";
  } catch (const dsaam::ContractError& e) {
    EXPECT_THAT(
        std::string(e.what()),
        HasSubstr("node 'a' flow 'a/pos': next timestamp 5 is not after the message's t=6"));
  }
}

// An exception in a callback stops every node (none hangs) and names node, flow and time.
TEST_P(ContractTest, CallbackExceptionStopsTheWholeSimulation) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  auto& c = sys.add_node("c");
  source(a, "a/pos");
  source(c, "c/pos");
  b.subscribe<int>("a/pos", [](const int&, Time t, Time) {
    if (t == 42) throw std::runtime_error("sensor exploded");
  });
  sink(b, "c/pos");
  sink(c, "a/pos");
  try {
    sys.run(opts(1000000));
    FAIL() << "expected a NodeError";
  } catch (const dsaam::NodeError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("node 'b': consumer of flow 'a/pos' at t=42 threw: sensor exploded"));
  }
}

INSTANTIATE_TEST_SUITE_P(BothExecutors, ContractTest,
                         ::testing::Values(Executor::kThreads, Executor::kSingle),
                         [](const auto& info) {
                           return std::string(dsaam::to_string(info.param));
                         });

// "Sending the wrong timestamp": a transport (here a wrapper around the in-process one)
// delivers a message whose timestamp is not the flow's next one: the sink rejects it.
class TamperingTransport final : public dsaam::Transport {
 public:
  explicit TamperingTransport(Time shift_at) : shift_at_(shift_at) {}
  void connect(const dsaam::Topology& t) override { inner_.connect(t); }
  std::unique_ptr<dsaam::OutputPort> open_output(const dsaam::FlowDesc& f,
                                                 dsaam::Signal& s) override {
    struct Out final : dsaam::OutputPort {
      std::unique_ptr<dsaam::OutputPort> inner;
      Time shift_at;
      bool try_send(const dsaam::Message& m) override {
        dsaam::Message copy = m;
        if (m.t == shift_at) copy.t += 1;  // mis-stamped
        return inner->try_send(copy);
      }
      bool writable() override { return inner->writable(); }
    };
    auto o = std::make_unique<Out>();
    o->inner = inner_.open_output(f, s);
    o->shift_at = shift_at_;
    return o;
  }
  std::unique_ptr<dsaam::InputPort> open_input(const dsaam::FlowDesc& f, std::size_t k,
                                               dsaam::Signal& s) override {
    return inner_.open_input(f, k, s);
  }

 private:
  dsaam::inproc::InprocTransport inner_;
  Time shift_at_;
};

TEST(ContractTest, WrongTimestampFromTheWireIsRejected) {
  dsaam::System sys;
  auto& a = sys.add_node("a");
  auto& b = sys.add_node("b");
  a.publish<int>(
      "a/pos", [](Time t, int&) { return t + 2; }, out_opts(0));
  sink(b, "a/pos");
  TamperingTransport tr(/*shift_at=*/4);
  dsaam::RunOptions o;
  o.stop = 20;
  try {
    sys.run(o, &tr);
    FAIL() << "expected a ContractError";
  } catch (const dsaam::ContractError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("node 'b' flow 'a/pos': received message #2 with t=5, next t=6, but "
                          "expected message #2 at t=4"));
  }
}

}  // namespace
