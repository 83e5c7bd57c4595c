// SPDX-License-Identifier: MIT
// The live station's inbox: good messages of each vehicle are kept in order, stamped in
// station time; every kind of bad message is refused, counted, and named once per channel;
// a silent vehicle goes stale and comes back; signed links refuse what does not sign.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <skyobs/gp_model_t.hpp>

#include "skyobs/station/live_inbox.hpp"

namespace {

using skyobs::aircraft_state_t;
using skyobs::wind_sample_t;
using skyobs::station::InboxOptions;
using skyobs::station::LiveInbox;
using skyobs::station::Refusal;
using ::testing::HasSubstr;

constexpr std::int64_t kEpoch = 1'766'620'800'000'000;  // [us since the Unix epoch]

template <class T>
std::vector<std::uint8_t> encode(const T& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

wind_sample_t sample(int uav, std::int64_t t_s) {
  wind_sample_t m{};
  m.utime = kEpoch + t_s * 1'000'000;
  m.uav_id = uav;
  m.p_WB[2] = 1500;
  m.wind_W[2] = 0.5 + t_s;
  return m;
}

aircraft_state_t state(int uav, std::int64_t t_s) {
  aircraft_state_t m{};
  m.utime = kEpoch + t_s * 1'000'000;
  m.uav_id = uav;
  m.airspeed = 15;
  m.energy_j = 1e5;
  m.command.turn_radius = std::numeric_limits<double>::infinity();  // straight
  m.command.airspeed = 15;
  return m;
}

template <class T>
bool give(LiveInbox& in, const std::string& channel, const T& m, std::int64_t now_s) {
  const auto b = encode(m);
  return in.receive(channel, b.data(), b.size(), kEpoch + now_s * 1'000'000);
}

InboxOptions fleet(int n) {
  InboxOptions o;
  o.num_uavs = n;
  o.epoch_utime = kEpoch;
  return o;
}

TEST(LiveInboxTest, KeepsEachVehiclesMessagesInSessionTime) {
  LiveInbox in(fleet(2));
  EXPECT_TRUE(give(in, "firmware0/wind_sample", sample(0, 1), 1));
  EXPECT_TRUE(give(in, "firmware0/wind_sample", sample(0, 2), 2));
  EXPECT_TRUE(give(in, "firmware1/state", state(1, 2), 2));
  const auto w = in.take_wind_samples(0, 2'000'000);  // before t = 2 s
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].utime, 1'000'000);
  EXPECT_EQ(w[0].wind_W[2], 1.5);
  EXPECT_EQ(in.take_wind_samples(0, 3'000'000).size(), 1u);
  EXPECT_TRUE(in.take_wind_samples(1, 3'000'000).empty());
  const auto s = in.take_states(1, 3'000'000);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].utime, 2'000'000);
  EXPECT_EQ(in.vehicles()[1].state->utime, 2'000'000);
  EXPECT_EQ(in.accepted(), 3u);
  EXPECT_TRUE(in.refused().empty());
}

TEST(LiveInboxTest, RefusesEachKindOfBadMessageOnceNamedAndCounted) {
  LiveInbox in(fleet(2));
  auto bytes = encode(sample(0, 1));
  // A channel of no vehicle, twice: counted twice, named once.
  EXPECT_FALSE(in.receive("firmware7/wind_sample", bytes.data(), bytes.size(), kEpoch));
  EXPECT_FALSE(in.receive("firmware7/wind_sample", bytes.data(), bytes.size(), kEpoch));
  // Truncated, a foreign type, garbage.
  EXPECT_FALSE(in.receive("firmware0/wind_sample", bytes.data(), bytes.size() - 3, kEpoch));
  const auto foreign = encode(skyobs::gp_model_t{});
  EXPECT_FALSE(in.receive("firmware0/state", foreign.data(), foreign.size(), kEpoch));
  // Another vehicle's id on this channel, a NaN, before the station's start, and back in time.
  EXPECT_FALSE(give(in, "firmware0/wind_sample", sample(1, 1), 1));
  auto nan = sample(0, 1);
  nan.wind_W[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(give(in, "firmware0/wind_sample", nan, 1));
  EXPECT_FALSE(give(in, "firmware0/wind_sample", sample(0, -5), 1));
  EXPECT_TRUE(give(in, "firmware0/wind_sample", sample(0, 4), 4));
  EXPECT_FALSE(give(in, "firmware0/wind_sample", sample(0, 3), 4));
  EXPECT_FALSE(give(in, "firmware0/wind_sample", sample(0, 4), 4));  // the same again
  EXPECT_TRUE(give(in, "firmware0/wind_sample", sample(0, 5), 5));   // and it goes on
  // Out of range: a turn of no radius, a negative variance; a command's NaN.
  auto no_radius = state(1, 6);
  no_radius.command.turn_radius = 0;
  EXPECT_FALSE(give(in, "firmware1/state", no_radius, 6));
  auto negative = sample(1, 6);
  negative.wind_var[2] = -1;
  EXPECT_FALSE(give(in, "firmware1/wind_sample", negative, 6));
  auto nan_command = state(1, 6);
  nan_command.command.p_in = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(give(in, "firmware1/state", nan_command, 6));
  EXPECT_TRUE(give(in, "firmware1/state", state(1, 6), 6));  // straight (R = +inf) is fine

  const auto& r = in.refused();
  EXPECT_EQ(r.at(Refusal::kUnknownChannel), 2u);
  EXPECT_EQ(r.at(Refusal::kUndecodable), 2u);
  EXPECT_EQ(r.at(Refusal::kWrongVehicle), 1u);
  EXPECT_EQ(r.at(Refusal::kNotFinite), 2u);
  EXPECT_EQ(r.at(Refusal::kOutOfRange), 2u);
  EXPECT_EQ(r.at(Refusal::kBeforeStart), 1u);
  EXPECT_EQ(r.at(Refusal::kTimeBackwards), 2u);
  const auto log = in.take_log();
  std::string all;
  for (const auto& l : log) all += l + "\n";
  EXPECT_EQ(log.size(), 10u) << all;  // time_backwards named once
  EXPECT_THAT(all, HasSubstr("station: firmware7/wind_sample: dropped (unknown_channel): no "
                             "vehicle of the fleet (firmware0..1) speaks on it"));
  EXPECT_THAT(all, HasSubstr("firmware0/state: dropped (undecodable): "));
  EXPECT_THAT(all, HasSubstr("dropped (wrong_vehicle): uav_id 1 on the channel of vehicle 0"));
  EXPECT_THAT(all, HasSubstr("dropped (not_finite): wind_W is not finite"));
  EXPECT_THAT(all, HasSubstr("dropped (before_start)"));
  EXPECT_THAT(all, HasSubstr("firmware1/state: dropped (out_of_range): command.turn_radius is 0"));
  EXPECT_THAT(all,
              HasSubstr("firmware1/wind_sample: dropped (out_of_range): wind_var is negative"));
  EXPECT_THAT(all, HasSubstr("firmware1/state: dropped (not_finite): command.p_in is not finite"));
  EXPECT_THAT(all, HasSubstr("dropped (time_backwards): utime"));
  EXPECT_TRUE(in.take_log().empty());
  EXPECT_EQ(in.take_wind_samples(0, 10'000'000).size(), 2u);
}

TEST(LiveInboxTest, SilentVehiclesGoStaleAndComeBack) {
  InboxOptions o = fleet(2);
  o.stale_after_s = 3;
  LiveInbox in(o);
  const auto us = [](double s) { return kEpoch + static_cast<std::int64_t>(s * 1e6); };
  EXPECT_TRUE(in.update(us(0)).empty());  // never heard: stale from the start
  give(in, "firmware0/state", state(0, 1), 1);
  give(in, "firmware1/state", state(1, 1), 1);
  EXPECT_THAT(in.update(us(1)), ::testing::ElementsAre("firmware0 is heard", "firmware1 is heard"));
  give(in, "firmware1/state", state(1, 3), 3);
  EXPECT_THAT(in.update(us(4.5)), ::testing::ElementsAre("firmware0 is stale: silent for 3.5 s"));
  EXPECT_TRUE(in.vehicles()[0].stale);
  EXPECT_FALSE(in.vehicles()[1].stale);
  give(in, "firmware0/state", state(0, 5), 5);
  EXPECT_THAT(in.update(us(5)), ::testing::ElementsAre("firmware0 is back"));
}

TEST(LiveInboxTest, SignedLinkRefusesWhatDoesNotSign) {
  std::array<std::uint8_t, 32> b{};
  b[0] = 7;
  InboxOptions o = fleet(1);
  o.key = skyobs::link::make_link_key(b, "test");
  LiveInbox in(o);
  skyobs::link::LinkSigner signer(*o.key, "firmware0");
  const auto plain = encode(sample(0, 1));
  auto signed_msg = signer.sign("firmware0/wind_sample", plain.data(), plain.size());
  EXPECT_FALSE(in.receive("firmware0/wind_sample", plain.data(), plain.size(), kEpoch));
  EXPECT_TRUE(in.receive("firmware0/wind_sample", signed_msg.data(), signed_msg.size(), kEpoch));
  EXPECT_FALSE(in.receive("firmware0/wind_sample", signed_msg.data(), signed_msg.size(), kEpoch));
  signed_msg[3] ^= 1;
  EXPECT_FALSE(in.receive("firmware0/wind_sample", signed_msg.data(), signed_msg.size(), kEpoch));
  EXPECT_EQ(in.refused().at(Refusal::kUnsigned), 1u);
  EXPECT_EQ(in.refused().at(Refusal::kReplayed), 1u);
  EXPECT_EQ(in.refused().at(Refusal::kTampered), 1u);
  EXPECT_EQ(in.take_wind_samples(0, 5'000'000).size(), 1u);
}

TEST(LiveInboxTest, BadOptionsAreNamed) {
  InboxOptions o = fleet(0);
  EXPECT_THROW(LiveInbox{o}, std::invalid_argument);
  o = fleet(1);
  o.stale_after_s = 0;
  EXPECT_THROW(LiveInbox{o}, std::invalid_argument);
}

}  // namespace
