// SPDX-License-Identifier: MIT
// The sink side of the LCM transport against a scripted source (this test plays node
// 'a' by publishing datagrams itself): malformed datagrams, an unknown source, another
// topology, a message beyond the buffer and one that breaks the time contract are
// rejected and never consumed; duplicates and reordering are repaired.
#include <gtest/gtest.h>
#include <lcm/lcm.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <dsaam/ack_t.hpp>
#include <dsaam/hello_t.hpp>
#include <mutex>
#include <thread>
#include <vector>
#include "dsaam/apps/wire_types.hpp"

#include "dsaam/envelope.hpp"
#include "dsaam/identity.hpp"
#include "dsaam/lcm/lcm_transport.hpp"
#include "dsaam/node.hpp"
#include "scripted_peer.hpp"
#include "test_ports.hpp"

namespace {

using dsaam::Time;

using dsaam::test::hashed_pid;
using dsaam::test::publish_hello;

// Runs `node` over `tr` on a thread; what it throws lands in `error`.
std::thread run_in_background(dsaam::lcm::LcmTransport& tr, dsaam::Node& node, std::string& error) {
  return std::thread([&tr, &node, &error] {
    try {
      tr.run(node);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
}

TEST(LcmSinkTest, RejectsForgedDatagramsAndConsumesOnlyValidOnes) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(20000 + hashed_pid() % 30000) + "?ttl=0";
  dsaam::Node a("a"), b("b");
  dsaam::OutputOptions oo;
  oo.start = 0;
  a.publish<dsaam::synthetic_t>(
      "a/x", [](Time t, dsaam::synthetic_t&) { return t + 1; }, oo);
  std::vector<std::int64_t> consumed;
  dsaam::InputOptions io;
  io.queue = 3;
  b.subscribe<dsaam::synthetic_t>(
      "a/x",
      [&](const dsaam::synthetic_t& m, Time t, Time) {
        EXPECT_EQ(m.utime, t);
        consumed.push_back(m.value);
      },
      io);
  dsaam::TopologyBuilder tb;
  a.declare(tb);
  b.declare(tb);
  const dsaam::Topology topo = tb.build();
  const std::uint64_t topo_id = dsaam::topology_id(topo);

  dsaam::lcm::LcmOptions lo;
  lo.url = url;
  lo.peer.start_timeout_s = 5;
  dsaam::lcm::LcmTransport tr("b", lo);
  tr.connect(topo);
  b.attach(topo, tr, /*stop=*/4);
  std::string error;
  std::thread runner = run_in_background(tr, b, error);

  lcm_t* l = lcm_create(url.c_str());
  ASSERT_NE(l, nullptr);
  std::atomic<std::int8_t> phase{dsaam::hello_t::PHASE_RUNNING};
  std::atomic<bool> stop{false};
  std::thread hello([&] {
    while (!stop) {
      publish_hello(l, topo_id, phase);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  auto send = [&](std::int64_t seq, Time t, Time next, std::int64_t value,
                  std::uint64_t source = dsaam::hash_name("a"), std::uint64_t topology = 0) {
    dsaam::Message m;
    m.t = t;
    m.next = next;
    m.seq = static_cast<std::uint64_t>(seq);
    auto p = std::make_shared<dsaam::synthetic_t>();
    p->utime = t;
    p->value = value;
    m.payload = p;
    std::vector<std::uint8_t> d;
    dsaam::encode_data(dsaam::codec_for<dsaam::synthetic_t>(), m, source,
                       topology ? topology : topo_id, d);
    lcm_publish(l, "a/x", d.data(), static_cast<unsigned>(d.size()));
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  };
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // barrier
  const std::uint8_t junk[] = {1, 2, 3, 4, 5};
  lcm_publish(l, "a/x", junk, sizeof junk);                // malformed
  send(0, 0, 1, 666, dsaam::hash_name("mallory"));         // unknown source
  send(0, 0, 1, 667, dsaam::hash_name("a"), topo_id + 1);  // another topology
  send(10, 10, 11, 668);                                   // beyond the buffer
  send(1, 7, 8, 669);  // out of order, and breaks the contract: #1 must be at t=1
  send(0, 0, 1, 100);  // the real #0: #1 above is now checked and rejected
  send(1, 1, 2, 101);
  send(1, 1, 2, 101);  // duplicate
  send(3, 3, 4, 103);  // reordered: #3 before #2
  send(2, 2, 3, 102);
  phase = dsaam::hello_t::PHASE_DONE;
  runner.join();
  stop = true;
  hello.join();
  lcm_destroy(l);
  EXPECT_EQ(error, "");
  EXPECT_EQ(consumed, (std::vector<std::int64_t>{100, 101, 102, 103}));
  const auto s = tr.stats();
  EXPECT_EQ(s.rejected, 5u);
  EXPECT_GE(s.duplicates, 1u);
  EXPECT_GE(s.acks_sent + s.nacks_sent, 1u);
}

// A lost credit is sent again while the sink waits. Sink b consumes a/x and a/y (queue 3)
// from the scripted source a and stops, waiting for a/y #1, with a/x #2 still buffered:
// no gap and an idle a/x, so no NACK would ever carry a/x's credit again. If the acks
// of the first 150 ms are lost (this test ignores them), b must still repeat a/x's
// credit (consumed 2) on its own, or a blocked source and b would wait on each other.
TEST(LcmSinkTest, LostCreditIsSentAgainWhileTheSinkWaits) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(20000 + (hashed_pid() + 3571) % 30000) + "?ttl=0";
  dsaam::Node a("a"), b("b");
  dsaam::OutputOptions oo;
  oo.start = 0;
  for (const char* f : {"a/x", "a/y"})
    a.publish<dsaam::synthetic_t>(
        f, [](Time t, dsaam::synthetic_t&) { return t + 1; }, oo);
  dsaam::InputOptions io;
  io.queue = 3;
  std::mutex consumed_mu;  // b consumes on its runner thread
  std::vector<std::string> consumed;
  auto consumed_now = [&] {
    std::lock_guard<std::mutex> lock(consumed_mu);
    return consumed;
  };
  for (const char* f : {"a/x", "a/y"})
    b.subscribe<dsaam::synthetic_t>(
        f,
        [&consumed, &consumed_mu, f](const dsaam::synthetic_t&, Time t, Time) {
          std::lock_guard<std::mutex> lock(consumed_mu);
          consumed.push_back(std::string(f) + "@" + std::to_string(t));
        },
        io);
  dsaam::TopologyBuilder tb;
  a.declare(tb);
  b.declare(tb);
  const dsaam::Topology topo = tb.build();
  const std::uint64_t topo_id = dsaam::topology_id(topo);
  dsaam::lcm::LcmOptions lo;
  lo.url = url;
  lo.peer.start_timeout_s = 5;
  dsaam::lcm::LcmTransport tr("b", lo);
  tr.connect(topo);
  b.attach(topo, tr, /*stop=*/2);
  std::string error;
  std::thread runner = run_in_background(tr, b, error);

  lcm_t* l = lcm_create(url.c_str());
  ASSERT_NE(l, nullptr);
  using Clock = std::chrono::steady_clock;
  struct Credit {
    Clock::time_point at;
    std::int64_t consumed;
  };
  std::mutex mu;
  std::vector<Credit> x_credits;  // b's acks of a/x
  std::pair<std::mutex*, std::vector<Credit>*> sink_ctx{&mu, &x_credits};
  lcm_subscribe(
      l, "DSAAM_ACK/b/a",
      [](const lcm_recv_buf_t* rb, const char*, void* u) {
        auto* ctx = static_cast<std::pair<std::mutex*, std::vector<Credit>*>*>(u);
        dsaam::ack_t ack;
        if (ack.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
        std::lock_guard<std::mutex> lock(*ctx->first);
        for (std::size_t e = 0; e < ack.flow.size(); ++e)
          if (ack.flow[e] == "a/x") ctx->second->push_back({Clock::now(), ack.consumed[e]});
      },
      &sink_ctx);
  std::atomic<std::int8_t> phase{dsaam::hello_t::PHASE_RUNNING};
  std::atomic<bool> stop{false};
  std::thread hello([&] {
    while (!stop) {
      publish_hello(l, topo_id, phase);
      lcm_handle_timeout(l, 10);
    }
  });
  auto send = [&](const std::string& flow, std::int64_t seq) {
    dsaam::Message m;
    m.t = seq;
    m.next = seq + 1;
    m.seq = static_cast<std::uint64_t>(seq);
    auto p = std::make_shared<dsaam::synthetic_t>();
    p->utime = seq;
    m.payload = p;
    std::vector<std::uint8_t> d;
    dsaam::encode_data(dsaam::codec_for<dsaam::synthetic_t>(), m, dsaam::hash_name("a"), topo_id,
                       d);
    lcm_publish(l, flow.c_str(), d.data(), static_cast<unsigned>(d.size()));
  };
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // barrier
  for (std::int64_t k = 0; k < 3; ++k) send("a/x", k);          // a's whole window on a/x
  send("a/y", 0);
  const auto sent = Clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  {
    std::lock_guard<std::mutex> lock(mu);
    int repeated = 0;  // a/x credits of 2, heard after the first 150 ms
    for (const auto& c : x_credits)
      if (c.consumed == 2 && c.at - sent > std::chrono::milliseconds(150)) ++repeated;
    EXPECT_GE(repeated, 2) << "b did not repeat its a/x credit while waiting (" << x_credits.size()
                           << " a/x credits in all)";
  }
  EXPECT_EQ(consumed_now(), (std::vector<std::string>{"a/x@0", "a/y@0", "a/x@1"}));
  send("a/y", 1);
  phase = dsaam::hello_t::PHASE_DONE;
  runner.join();
  stop = true;
  hello.join();
  lcm_destroy(l);
  EXPECT_EQ(error, "");
  EXPECT_EQ(consumed, (std::vector<std::string>{"a/x@0", "a/y@0", "a/x@1", "a/y@1"}));
}

// Stop propagates: a peer that aborts (phase ABORTED with its reason) stops this node with
// an error naming it and the reason, instead of leaving it waiting.
TEST(LcmSinkTest, PeerAbortStopsTheNodeWithItsReason) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(20000 + (hashed_pid() + 7919) % 30000) + "?ttl=0";
  dsaam::Node a("a"), b("b");
  a.publish<dsaam::synthetic_t>("a/x", [](Time t, dsaam::synthetic_t&) { return t + 1; });
  b.subscribe<dsaam::synthetic_t>("a/x", [](const dsaam::synthetic_t&, Time, Time) {});
  dsaam::TopologyBuilder tb;
  a.declare(tb);
  b.declare(tb);
  const dsaam::Topology topo = tb.build();
  dsaam::lcm::LcmOptions lo;
  lo.url = url;
  dsaam::lcm::LcmTransport tr("b", lo);
  tr.connect(topo);
  b.attach(topo, tr, 100);
  std::string error;
  std::thread runner = run_in_background(tr, b, error);
  lcm_t* l = lcm_create(url.c_str());
  ASSERT_NE(l, nullptr);
  for (int i = 0; i < 100 && error.empty(); ++i) {
    const bool running = i < 20;
    publish_hello(l, dsaam::topology_id(topo),
                  running ? dsaam::hello_t::PHASE_RUNNING : dsaam::hello_t::PHASE_ABORTED,
                  running ? "" : "sensor exploded");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  runner.join();
  lcm_destroy(l);
  EXPECT_NE(error.find("node 'b': peer 'a' aborted: sensor exploded"), std::string::npos) << error;
  EXPECT_NE(error.find("waiting for input 'a/x' at t=0"), std::string::npos) << error;
}

// Identity: a peer of the same topology whose run note tells another build, or one that
// cannot be read, is refused at the barrier with both builds; this node's own is spelt out.
TEST(LcmSinkTest, PeerOfAnotherBuildIsRefusedWithBothBuilds) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(20000 + (hashed_pid() + 4241) % 30000) + "?ttl=0";
  for (const auto& [note, says] : std::vector<std::pair<std::string, std::string>>{
           {"dsaam-run config=0000000000000000 build=0000000000000001 factor=0x0p+0 epoch_ns=0",
            "node 'b': peer 'a' was built from other sources (build 0000000000000001; this "
            "node's 0000000000000002, skyobs test): every process of a run must run the same "
            "build"},
           {"dsaam-pacing factor=0x1p+0",
            "peer 'a' was built from other sources (build 'dsaam-pacing factor=0x1p+0', "
            "unreadable; this node's 0000000000000002"}}) {
    dsaam::Node a("a"), b("b");
    a.publish<dsaam::synthetic_t>("a/x", [](Time t, dsaam::synthetic_t&) { return t + 1; });
    b.subscribe<dsaam::synthetic_t>("a/x", [](const dsaam::synthetic_t&, Time, Time) {});
    dsaam::TopologyBuilder tb;
    a.declare(tb);
    b.declare(tb);
    const dsaam::Topology topo = tb.build();
    dsaam::lcm::LcmOptions lo;
    lo.url = url;
    lo.peer.identity.build = 2;
    lo.peer.identity.build_text = "skyobs test";
    dsaam::lcm::LcmTransport tr("b", lo);
    tr.connect(topo);
    b.attach(topo, tr, 100);
    std::string error;
    std::thread runner = run_in_background(tr, b, error);
    lcm_t* l = lcm_create(url.c_str());
    ASSERT_NE(l, nullptr);
    for (int i = 0; i < 200 && error.empty(); ++i) {
      publish_hello(l, dsaam::topology_id(topo), dsaam::hello_t::PHASE_WAITING, note);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    runner.join();
    lcm_destroy(l);
    EXPECT_NE(error.find(says), std::string::npos) << error;
  }
}

}  // namespace
