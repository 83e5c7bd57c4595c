// SPDX-License-Identifier: MIT
// The transport registry: transports by name, in the build's order, each with its options,
// and a clear error for a name it does not have.
#include "dsaam/transport_registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "dsaam/transports.hpp"

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(TransportRegistryTest, InProcessFirstThenTheBuiltOnesByName) {
  const dsaam::TransportRegistry& r = dsaam::transports();
  const auto names = r.names();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "inproc");
  EXPECT_EQ(names[1], "lcm");
  EXPECT_FALSE(r.at("inproc").per_process());
  for (const auto& e : r.entries()) {
    if (!e.per_process()) continue;
    const auto config = e.configure();
    EXPECT_FALSE(config->options().empty()) << e.name;
    EXPECT_FALSE(config->private_channel().flag.empty()) << e.name;
  }
  EXPECT_THAT(r.names([](const dsaam::TransportEntry& e) { return !e.per_process(); }),
              ElementsAre("inproc"));
}

TEST(TransportRegistryTest, UnknownNameListsTheRegisteredOnes) {
  dsaam::TransportRegistry r;
  r.add({"a", {}, false, {}});
  r.add({"b", {}, false, {}});
  EXPECT_THROW(r.add({"a", {}, false, {}}), std::logic_error);
  try {
    r.at("zz");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown transport 'zz' (this build has: a, b)");
  }
  EXPECT_EQ(dsaam::or_list({"a", "b", "c"}), "a, b or c");
  EXPECT_EQ(dsaam::or_list({"a"}), "a");
}

TEST(TransportRegistryTest, ArgumentsGiveTheValuesToAnotherProcess) {
  std::string text = "udpm://x";
  std::string empty;
  double real = 0.1;
  std::uint32_t id = 7;
  std::vector<std::string> list = {"lo", "eth1"};
  EXPECT_THAT(dsaam::arguments({"--url", "", &text, {}, {}}), ElementsAre("--url", "udpm://x"));
  EXPECT_TRUE(dsaam::arguments({"--master", "", &empty, {}, {}}).empty());
  EXPECT_THAT(dsaam::arguments({"--drop", "", &real, {}, {}}),
              ElementsAre("--drop", "0.10000000000000001"));
  EXPECT_THAT(dsaam::arguments({"--domain", "", &id, {}, {}}), ElementsAre("--domain", "7"));
  EXPECT_THAT(dsaam::arguments({"--if", "", &list, {}, {}}),
              ElementsAre("--if", "lo", "--if", "eth1"));
  dsaam::PeerOptions timing;
  const auto common = dsaam::peer_timing_options(timing);
  ASSERT_EQ(common.size(), 2u);
  EXPECT_THAT(dsaam::arguments(common[0]), ElementsAre("--peer-timeout", "5"));
}

TEST(TransportRegistryTest, PrivateChannelsDependOnTheKey) {
  const auto lcm = dsaam::transports().at("lcm").configure();
  const auto channel = [&](std::uint64_t key) {
    lcm->use_private_channel(key);
    return dsaam::arguments(lcm->private_channel());
  };
  // The key (a pid) hashed: neighbouring keys, processes started one after the other, get
  // ports far apart.
  EXPECT_THAT(channel(1234), ElementsAre("--lcm-url", "udpm://239.255.76.67:29522?ttl=0"));
  EXPECT_THAT(channel(1235), ElementsAre("--lcm-url", "udpm://239.255.76.67:37987?ttl=0"));
  EXPECT_THAT(dsaam::unknown_transport("x", {"a"}, "skyobs cloud runs over"),
              HasSubstr("(skyobs cloud runs over: a)"));
}

}  // namespace
