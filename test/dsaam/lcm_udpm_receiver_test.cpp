// SPDX-License-Identifier: MIT
#include "dsaam/lcm/udpm_receiver.hpp"
#include "test_ports.hpp"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace {

using dsaam::lcm::parse_udpm_url;
using dsaam::lcm::UdpmAddress;
using dsaam::lcm::UdpmReceiver;

constexpr const char* kGroup = "239.255.76.67";

// A port no other test process uses at the same time.
int test_port() {
  static int n = 0;
  return 20000 + static_cast<int>(
                     (dsaam::test::hashed_pid() + 8 + static_cast<std::uint64_t>(n++)) % 40000);
}

std::string url_of(int port) {
  return "udpm://" + std::string(kGroup) + ":" + std::to_string(port) + "?ttl=0";
}

struct Received {
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> messages;
  bool has(const std::string& channel) const {
    for (const auto& [c, d] : messages)
      if (c == channel) return true;
    return false;
  }
};

// Receives until a message on `last` arrives (loopback multicast keeps one sender's
// order) or 2 s pass.
Received receive_until(UdpmReceiver& r, const std::string& last) {
  Received got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!got.has(last) && std::chrono::steady_clock::now() < until)
    r.receive(10, [&](const std::string& c, const std::uint8_t* d, std::size_t n) {
      got.messages.push_back({c, std::vector<std::uint8_t>(d, d + n)});
    });
  return got;
}

void publish(lcm_t* l, const std::string& channel, const std::vector<std::uint8_t>& d) {
  ASSERT_EQ(lcm_publish(l, channel.c_str(), d.data(), static_cast<unsigned>(d.size())), 0);
}

TEST(UdpmUrlTest, ParsesGroupPortAndReceiveBuffer) {
  const auto a = parse_udpm_url("udpm://239.255.1.2:7000?ttl=1&recv_buf_size=65536");
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->group, "239.255.1.2");
  EXPECT_EQ(a->port, 7000);
  EXPECT_EQ(a->recv_buf, 65536);
  const auto d = parse_udpm_url("udpm://");
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->group, "239.255.76.67");
  EXPECT_EQ(d->port, 7667);
  EXPECT_EQ(d->recv_buf, 0);
  EXPECT_FALSE(parse_udpm_url("mpudpm://239.255.76.67:7667?ttl=0").has_value());
  EXPECT_FALSE(parse_udpm_url("memq://").has_value());
  EXPECT_THROW(parse_udpm_url("udpm://239.255.76.67:76x7"), std::invalid_argument);
  EXPECT_THROW(parse_udpm_url("udpm://239.255.76.67:70000"), std::invalid_argument);
  EXPECT_THROW(parse_udpm_url("udpm://239.255.76.67:7667?recv_buf_size=big"),
               std::invalid_argument);
}

TEST(UdpmReceiverTest, DeliversItsChannelsOnlyAndTheKernelDropsTheOthers) {
  const int port = test_port();
  UdpmAddress addr;
  addr.port = port;
  UdpmReceiver r(addr, {"a/x", "DSAAM_HELLO", "DSAAM_ACK/b"});
  EXPECT_TRUE(r.kernel_filter());
  lcm_t* l = lcm_create(url_of(port).c_str());
  ASSERT_NE(l, nullptr);
  // Names that share a prefix or a suffix with a wanted one, longer and shorter ones.
  for (const char* other : {"a", "a/", "a/xy", "b/x", "A/x", "DSAAM_ACK/bb", "DSAAM_ACK/", "x"})
    publish(l, other, {1, 2, 3});
  publish(l, "a/x", {7, 8, 9});
  publish(l, "a/x", {});  // an empty payload is still a message
  publish(l, "DSAAM_ACK/b", {4});
  publish(l, "DSAAM_HELLO", {5});
  const Received got = receive_until(r, "DSAAM_HELLO");
  lcm_destroy(l);
  ASSERT_EQ(got.messages.size(), 4u);
  EXPECT_EQ(got.messages[0].first, "a/x");
  EXPECT_EQ(got.messages[0].second, (std::vector<std::uint8_t>{7, 8, 9}));
  EXPECT_EQ(got.messages[1].first, "a/x");
  EXPECT_TRUE(got.messages[1].second.empty());
  EXPECT_EQ(got.messages[2].first, "DSAAM_ACK/b");
  EXPECT_EQ(got.messages[3].first, "DSAAM_HELLO");
  // The kernel filter kept the other channels' datagrams off the socket altogether.
  EXPECT_EQ(r.datagrams(), 4u);
  EXPECT_EQ(r.ignored(), 0u);
}

TEST(UdpmReceiverTest, ReassemblesFragmentedMessagesOfItsChannels) {
  const int port = test_port();
  UdpmAddress addr;
  addr.port = port;
  addr.recv_buf = 4 << 20;
  UdpmReceiver r(addr, {"big", "end"});
  lcm_t* l = lcm_create(url_of(port).c_str());
  ASSERT_NE(l, nullptr);
  std::vector<std::uint8_t> big(300000), other(200000, 0xee);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::uint8_t>(i * 7 + i / 251);
  publish(l, "other", other);  // fragmented too, of another channel
  publish(l, "big", big);
  publish(l, "end", {1});
  const Received got = receive_until(r, "end");
  lcm_destroy(l);
  ASSERT_EQ(got.messages.size(), 2u);
  EXPECT_EQ(got.messages[0].first, "big");
  EXPECT_TRUE(got.messages[0].second == big) << "reassembled message differs";
  EXPECT_EQ(got.messages[1].first, "end");
  EXPECT_GT(r.datagrams(), 5u);  // fragments
}

TEST(UdpmReceiverTest, IgnoresMalformedDatagramsAndGoesOn) {
  const int port = test_port();
  UdpmAddress addr;
  addr.port = port;
  UdpmReceiver r(addr, {"a/x"});
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  const int ttl = 0;
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_aton(kGroup, &to.sin_addr);
  auto send = [&](std::vector<std::uint8_t> d) {
    sendto(fd, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  };
  const std::vector<std::uint8_t> lc02 = {'L', 'C', '0', '2', 0, 0, 0, 1};
  const std::vector<std::uint8_t> lc03 = {'L', 'C', '0', '3', 0, 0, 0, 2};
  auto cat = [](std::vector<std::uint8_t> a, const std::vector<std::uint8_t>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  send({'L', 'C'});                                                    // shorter than a header
  send(cat(lc02, {'a', '/', 'x'}));                                    // channel without its NUL
  send(cat({'X', 'C', '0', '2', 0, 0, 0, 1}, {'a', '/', 'x', 0, 1}));  // bad magic
  // Fragments: of a message of 0 fragments; one whose data lies beyond the message size;
  // a fragment number beyond the count; a first fragment without NUL.
  send(cat(lc03, {0, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, 0, 'a', '/', 'x', 0, 1}));
  send(cat(lc03, {0, 0, 0, 4, 0, 0, 0, 2, 0, 0, 0, 2, 'a', '/', 'x', 0, 1, 2, 3, 4}));
  send(cat(lc03, {0, 0, 0, 4, 0, 0, 0, 0, 0, 5, 0, 2, 1, 2}));
  send(cat(lc03, {0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 2, 'a', '/', 'x'}));
  send(cat(lc03, {0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0, 0, 0, 0, 2, 'a', '/', 'x', 0}));
  send(cat(lc02, {'a', '/', 'x', 0, 42}));  // valid
  close(fd);
  const Received got = receive_until(r, "a/x");
  ASSERT_EQ(got.messages.size(), 1u);
  EXPECT_EQ(got.messages[0].second, (std::vector<std::uint8_t>{42}));
  EXPECT_GE(r.ignored(), 4u);  // the fragments pass the kernel filter; each is ignored
}

TEST(UdpmReceiverTest, ReceiveReturnsAfterTheTimeoutWhenNothingArrives) {
  UdpmAddress addr;
  addr.port = test_port();
  UdpmReceiver r(addr, {"nothing"});
  const auto t0 = std::chrono::steady_clock::now();
  int calls = 0;
  EXPECT_EQ(r.receive(20, [&](const std::string&, const std::uint8_t*, std::size_t) { ++calls; }),
            0);
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(calls, 0);
  EXPECT_GE(waited, 0.015);
  EXPECT_LT(waited, 1.0);
}

TEST(UdpmReceiverTest, RejectsAnAddressThatIsNotIpv4) {
  UdpmAddress addr;
  addr.group = "not-an-address";
  EXPECT_THROW(UdpmReceiver(addr, {"a"}), std::runtime_error);
}

}  // namespace
