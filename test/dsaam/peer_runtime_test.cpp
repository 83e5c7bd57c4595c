// SPDX-License-Identifier: MIT
// The peer runtime's windows: a source never has more than a sink's buffer emitted and not
// consumed; a sink's buffer holds what arrives out of order, checks the time contract in
// order, and grants credit by its policy.
#include "dsaam/peer_runtime.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

dsaam::FlowDesc flow(std::size_t sinks, std::size_t queue) {
  dsaam::FlowDesc f;
  f.name = "a/x";
  f.source = "a";
  for (std::size_t k = 0; k < sinks; ++k) f.sinks.push_back({"s" + std::to_string(k), queue});
  return f;
}

dsaam::Message msg(std::uint64_t seq, dsaam::Time t, dsaam::Time next) {
  dsaam::Message m;
  m.seq = seq;
  m.t = t;
  m.next = next;
  return m;
}

TEST(PeerWindowTest, SourceWaitsForTheSlowestSinksCredit) {
  const dsaam::FlowDesc f = flow(2, 3);
  dsaam::PeerOutput o;
  o.flow = &f;
  o.consumed = {0, 0};
  o.queue = {3, 2};
  EXPECT_EQ(o.sink("s1"), 1u);
  EXPECT_EQ(o.sink("nobody"), 2u);
  o.sent = 1;
  EXPECT_TRUE(o.open());
  o.sent = 2;  // s1's buffer (2) is full
  EXPECT_FALSE(o.open());
  o.consumed[1] = 1;
  EXPECT_TRUE(o.open());
}

TEST(PeerWindowTest, SinkHoldsReorderedMessagesAndChecksThemInOrder) {
  const dsaam::FlowDesc f = flow(1, 3);
  dsaam::PeerInput in(f, 0, 3, 42);
  using Placed = dsaam::PeerInput::Placed;
  EXPECT_EQ(in.place(msg(3, 3, 4)), Placed::kBeyond);  // #0..#2 fit
  EXPECT_EQ(in.place(msg(2, 2, 3)), Placed::kHeld);
  EXPECT_EQ(in.place(msg(2, 2, 3)), Placed::kDuplicate);
  std::string breach;
  EXPECT_FALSE(in.advance(&breach));  // #0 is missing
  EXPECT_EQ(in.ahead(), 1u);
  EXPECT_EQ(in.front(), nullptr);
  EXPECT_EQ(in.place(msg(1, 7, 8)), Placed::kHeld);  // breaks the contract: #1 is at t=1
  EXPECT_EQ(in.place(msg(0, 0, 1)), Placed::kHeld);
  EXPECT_TRUE(in.advance(&breach));
  EXPECT_EQ(breach, "message #1 has t=7 but the flow's next timestamp is t=1 (time contract)");
  EXPECT_EQ(in.received, 1);
  EXPECT_EQ(in.place(msg(0, 0, 1)), Placed::kDuplicate);
  EXPECT_EQ(in.place(msg(1, 1, 2)), Placed::kHeld);  // the valid #1 takes the dropped one's place
  breach.clear();
  EXPECT_TRUE(in.advance(&breach));
  EXPECT_EQ(breach, "");
  EXPECT_EQ(in.received, 3);
  EXPECT_EQ(in.ahead(), 0u);
  ASSERT_NE(in.front(), nullptr);
  EXPECT_EQ(in.front()->seq, 0u);
  in.pop();
  EXPECT_EQ(in.front()->seq, 1u);
  EXPECT_EQ(in.place(msg(3, 3, 4)), Placed::kHeld);  // room again
}

TEST(PeerWindowTest, CreditPoliciesAgreeOnTheBoundAndDifferInHowOften) {
  const dsaam::FlowDesc f = flow(1, 4);
  dsaam::PeerInput in(f, 0, 4, 42);
  using P = dsaam::CreditPolicy;
  for (std::uint64_t k = 0; k < 3; ++k) in.place(msg(k, static_cast<dsaam::Time>(k), k + 1));
  in.advance(nullptr);
  for (P p : {P::kWhenBlocked, P::kHalfBuffer, P::kEveryMessage})
    EXPECT_FALSE(in.credit_due(p)) << "nothing consumed yet";
  in.pop();
  EXPECT_FALSE(in.credit_due(P::kWhenBlocked));  // the source may send #3 still
  EXPECT_FALSE(in.credit_due(P::kHalfBuffer));
  EXPECT_TRUE(in.credit_due(P::kEveryMessage));
  in.pop();
  EXPECT_TRUE(in.credit_due(P::kHalfBuffer));  // half the buffer is free
  EXPECT_FALSE(in.credit_due(P::kWhenBlocked));
  in.place(msg(3, 3, 4));
  in.advance(nullptr);
  EXPECT_TRUE(in.credit_due(P::kWhenBlocked));  // the source has sent all it may
  in.credited = in.consumed;
  for (P p : {P::kWhenBlocked, P::kHalfBuffer, P::kEveryMessage}) EXPECT_FALSE(in.credit_due(p));
}

}  // namespace
