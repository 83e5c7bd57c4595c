// SPDX-License-Identifier: MIT
// The fingerprints of the published types are pinned: changing a field's name, type, order
// or size, or a nested type, changes the fingerprint and fails this test. LCM refuses to
// decode across a fingerprint mismatch, so an in-place change breaks every recorded log and
// every node built before it.
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "msgs_test_support.hpp"

namespace {

// T::getHash() as uint64. A new type gets its line here when it is published; a published
// line never changes.
const std::map<std::string, std::uint64_t> kPinned = {
    {"actuator_command_t", 0xd587815978c83d90ULL},
    {"aircraft_sensors_t", 0x894f382f4b69c5b1ULL},
    {"aircraft_state_t", 0xf2b3a19430e3f831ULL},
    {"camera_image_t", 0x4508957f735c0ac7ULL},
    {"control_plan_t", 0x3b7a9d8c70bbed89ULL},
    {"coverage_plan_t", 0x5835b8712e806227ULL},
    {"covisibility_edge_t", 0xf7c709eeec5acf25ULL},
    {"covisibility_graph_t", 0x95495113fd98728fULL},
    {"dubins_segment_t", 0x225b4deda5272276ULL},
    {"error_model_prediction_t", 0xe948cf9a2b3bdc35ULL},
    {"gp_hyperparameters_t", 0x230f404bbfaf7f07ULL},
    {"gp_model_t", 0xfcf0a66dac53e6c3ULL},
    {"gp_sample_t", 0x00735ce1a3bb30b2ULL},
    {"keyframe_pose_t", 0xd31eec695d68932bULL},
    {"keyframe_t", 0xfe5240600fb607deULL},
    {"mission_status_t", 0x10fa8355648a2b22ULL},
    {"wind_sample_t", 0x6b6ddba55685cf8dULL},
};

std::string hex(std::uint64_t v) {
  char text[32];
  std::snprintf(text, sizeof text, "0x%016llxULL", static_cast<unsigned long long>(v));
  return text;
}

TEST(MsgsFingerprintTest, PublishedFingerprintsArePinned) {
  int checked = 0;
  skyobs::msgs::testing::for_each_type([&](auto t) {
    using T = decltype(t);
    const std::string name = T::getTypeName();
    const auto hash = static_cast<std::uint64_t>(T::getHash());
    const auto pinned = kPinned.find(name);
    if (pinned == kPinned.end()) {
      ADD_FAILURE() << name << " has no pinned fingerprint: once it is final, add\n    {\"" << name
                    << "\", " << hex(hash) << "},\nto kPinned in " << __FILE__;
      return;
    }
    ++checked;
    EXPECT_EQ(hex(hash), hex(pinned->second))
        << "the fingerprint of " << name << " changed: never change a published type in "
        << "place: add a new one (e.g. " << name.substr(0, name.size() - 2)
        << "2_t) and keep the old one, so that recorded logs and deployed nodes still decode";
  });
  EXPECT_EQ(checked, static_cast<int>(kPinned.size()))
      << "a pinned type is no longer in the catalog: published types are never removed";
}

TEST(MsgsFingerprintTest, FingerprintsAreDistinct) {
  std::map<std::uint64_t, std::string> seen;
  skyobs::msgs::testing::for_each_type([&](auto t) {
    using T = decltype(t);
    const auto [it, inserted] =
        seen.emplace(static_cast<std::uint64_t>(T::getHash()), T::getTypeName());
    EXPECT_TRUE(inserted) << T::getTypeName() << " and " << it->second << " share a fingerprint";
  });
}

}  // namespace
