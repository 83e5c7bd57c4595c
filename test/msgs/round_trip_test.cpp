// SPDX-License-Identifier: MIT
// Every catalog type survives encode/decode bit for bit, with random contents, and the
// hand-written samples keep their values.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "msgs_gtest.hpp"
#include "msgs_test_support.hpp"
#include "skyobs/msgs/decode.hpp"

namespace {

using skyobs::msgs::SchemaIndex;
using skyobs::msgs::testing::AllTypes;
using skyobs::msgs::testing::RandomEncoder;
using skyobs::msgs::testing::record_fields;
using skyobs::msgs::testing::TypeNames;
namespace samples = skyobs::msgs::testing::samples;

constexpr int kTrials = 200;  // random messages per type

template <class T>
class MsgsRoundTripTest : public ::testing::Test {};
TYPED_TEST_SUITE(MsgsRoundTripTest, AllTypes, TypeNames);

// Random bytes laid out as T -> decode -> encode gives the same bytes, field by field.
TYPED_TEST(MsgsRoundTripTest, RandomContentsRoundTripBitExactly) {
  std::mt19937_64 rng(0x5eed'0000u + SchemaIndex<TypeParam>::value);
  RandomEncoder random(rng);
  for (int trial = 0; trial < kTrials; ++trial) {
    const std::vector<std::uint8_t> bytes = random.encode<TypeParam>();
    const auto decoded = skyobs::msgs::decode<TypeParam>(bytes);
    ASSERT_TRUE(decoded.ok()) << "trial " << trial << ": " << decoded.error();
    const std::vector<std::uint8_t> again = skyobs::msgs::encode(decoded.value());
    const auto [error_a, fields_a] = record_fields<TypeParam>(bytes);
    const auto [error_b, fields_b] = record_fields<TypeParam>(again);
    ASSERT_EQ(error_a, "");
    ASSERT_EQ(error_b, "");
    ASSERT_EQ(fields_a.size(), fields_b.size()) << "trial " << trial;
    for (std::size_t k = 0; k < fields_a.size(); ++k) {
      ASSERT_EQ(fields_a[k].path, fields_b[k].path) << "trial " << trial;
      ASSERT_EQ(fields_a[k].bytes, fields_b[k].bytes)
          << "trial " << trial << ": field " << fields_a[k].path << " changed";
    }
    ASSERT_EQ(again, bytes) << "trial " << trial;
  }
}

// The object round trip too: decode(encode(m)) re-encodes to encode(m), and decoding into a
// fresh object each time means no stale array elements (see decode.hpp).
TYPED_TEST(MsgsRoundTripTest, DecodedMessageReencodesIdentically) {
  std::mt19937_64 rng(0x0b1e'0000u + SchemaIndex<TypeParam>::value);
  RandomEncoder random(rng);
  for (int trial = 0; trial < 20; ++trial) {
    const auto first = skyobs::msgs::decode<TypeParam>(random.encode<TypeParam>());
    ASSERT_TRUE(first.ok()) << first.error();
    const std::vector<std::uint8_t> bytes = skyobs::msgs::encode(first.value());
    const auto second = skyobs::msgs::decode<TypeParam>(bytes);
    ASSERT_TRUE(second.ok()) << second.error();
    EXPECT_EQ(skyobs::msgs::encode(second.value()), bytes) << "trial " << trial;
  }
}

// A value-initialised message (all counts 0, empty strings: e.g. the empty GP) round-trips.
TYPED_TEST(MsgsRoundTripTest, EmptyMessageRoundTrips) {
  const TypeParam empty{};
  const std::vector<std::uint8_t> bytes = skyobs::msgs::encode(empty);
  EXPECT_EQ(bytes.size(), static_cast<std::size_t>(empty.getEncodedSize()));
  const auto decoded = skyobs::msgs::decode<TypeParam>(bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.error();
  EXPECT_EQ(skyobs::msgs::encode(decoded.value()), bytes);
}

// lcm_coretypes.h type-puns doubles through int64_t*: with strict aliasing, GCC 12 -O2
// inlines T::decode() into decode<T>() and reads the fixed double arrays of the fresh message
// as the zeros it was initialised with. skyobs::msgs builds its users with
// -fno-strict-aliasing (msgs/CMakeLists.txt); this fails if that flag is lost.
TEST(MsgsStrictAliasingTest, DecodeKeepsFixedDoubleArrays) {
  skyobs::wind_sample_t sent{};
  sent.utime = 1;
  sent.p_WB[0] = 1.5;
  sent.wind_W[2] = -2.0;
  sent.wind_var[1] = 0.25;
  const auto got = skyobs::msgs::decode<skyobs::wind_sample_t>(skyobs::msgs::encode(sent));
  ASSERT_TRUE(got.ok()) << got.error();
  EXPECT_EQ(got.value().utime, 1);
  EXPECT_EQ(got.value().p_WB[0], 1.5) << "built with strict aliasing? see msgs/CMakeLists.txt";
  EXPECT_EQ(got.value().wind_W[2], -2.0);
  EXPECT_EQ(got.value().wind_var[1], 0.25);
}

TEST(MsgsFieldRoundTripTest, ControlPlanKeepsSlicesAndStraightFlightAsInfinity) {
  const auto decoded =
      skyobs::msgs::decode<skyobs::control_plan_t>(skyobs::msgs::encode(samples::control_plan()));
  ASSERT_TRUE(decoded.ok()) << decoded.error();
  const skyobs::control_plan_t& m = decoded.value();
  EXPECT_EQ(m.plan_id, 12);
  EXPECT_EQ(m.start_utime, 120'500'000);
  EXPECT_EQ(m.slice_duration_us, 1'000'000);
  ASSERT_EQ(m.num_slices, 3);
  EXPECT_EQ(m.turn_radius, (std::vector<double>{50.0, samples::kInf, -35.0}));
  EXPECT_TRUE(std::isinf(m.turn_radius[1]) && m.turn_radius[1] > 0);
  EXPECT_EQ(m.p_in, (std::vector<double>{20.0, 35.5, 0.0}));
  EXPECT_EQ(m.utility_goal, -0.125);
}

TEST(MsgsFieldRoundTripTest, AircraftStateKeepsNestedCommand) {
  const auto decoded = skyobs::msgs::decode<skyobs::aircraft_state_t>(
      skyobs::msgs::encode(samples::aircraft_state()));
  ASSERT_TRUE(decoded.ok()) << decoded.error();
  const skyobs::aircraft_state_t& m = decoded.value();
  EXPECT_EQ(m.p_WB[1], -250.5);
  EXPECT_EQ(m.psi, 3.141592653589793);
  EXPECT_EQ(m.energy_j, 250000.0);
  EXPECT_EQ(m.command.utime, 60'000'000);
  EXPECT_EQ(m.command.plan_id, 6);
  EXPECT_EQ(m.command.turn_radius, samples::kInf);
  EXPECT_EQ(m.command.gamma_target, 0.0625);
}

TEST(MsgsFieldRoundTripTest, GpModelKeepsSamplesAndHyperparameters) {
  const auto decoded =
      skyobs::msgs::decode<skyobs::gp_model_t>(skyobs::msgs::encode(samples::gp_model()));
  ASSERT_TRUE(decoded.ok()) << decoded.error();
  const skyobs::gp_model_t& m = decoded.value();
  EXPECT_EQ(m.model_id, 60);
  EXPECT_EQ(m.hyperparameters[2].length_scale[1], 47.0);
  EXPECT_EQ(m.hyperparameters[2].sigma_f, 1.5);
  EXPECT_EQ(m.hyperparameters[1].log_marginal_likelihood, -101.0);
  ASSERT_EQ(m.samples.size(), 2u);
  EXPECT_EQ(m.samples[1].utime, 600'000'000);
  EXPECT_EQ(m.samples[1].uav_id, 1);
  EXPECT_EQ(m.samples[1].p_W[2], 1001.0);
  EXPECT_EQ(m.samples[1].wind_W[2], 3.0);
}

TEST(MsgsFieldRoundTripTest, CameraImageOfThesisSizeRoundTrips) {
  // thesis 3.5.1: 800 x 600 px; RGB8 is the largest encoding.
  skyobs::camera_image_t image = samples::camera_image();
  image.width = 800;
  image.height = 600;
  image.step = 3 * 800;
  image.num_bytes = image.step * image.height;
  image.data.resize(static_cast<std::size_t>(image.num_bytes));
  for (std::size_t k = 0; k < image.data.size(); ++k) {
    image.data[k] = static_cast<std::uint8_t>(k * 2654435761u >> 24);
  }
  const auto decoded = skyobs::msgs::decode<skyobs::camera_image_t>(skyobs::msgs::encode(image));
  ASSERT_TRUE(decoded.ok()) << decoded.error();
  const skyobs::camera_image_t& m = decoded.value();
  EXPECT_EQ(m.width, 800);
  EXPECT_EQ(m.height, 600);
  EXPECT_EQ(m.encoding, skyobs::camera_image_t::ENCODING_RGB8);
  EXPECT_EQ(m.data, image.data);
  EXPECT_EQ(m.cx, 399.5);
  EXPECT_EQ(m.q_WC[1], 1.0);
}

TEST(MsgsFieldRoundTripTest, MissionStatusKeepsUtf8MessageAndNaN) {
  const auto decoded = skyobs::msgs::decode<skyobs::mission_status_t>(
      skyobs::msgs::encode(samples::mission_status()));
  ASSERT_TRUE(decoded.ok()) << decoded.error();
  const skyobs::mission_status_t& m = decoded.value();
  EXPECT_EQ(m.message, samples::mission_status().message);
  EXPECT_EQ(m.phase, skyobs::mission_status_t::PHASE_MAPPING);
  EXPECT_EQ(m.energy_j, (std::vector<double>{200000.0, 190000.0, 210000.0}));
  EXPECT_TRUE(std::isnan(m.slam_position_rmse));
}

TEST(MsgsFieldRoundTripTest, ErrorModelPredictionKeepsPerMetricResistances) {
  const auto decoded = skyobs::msgs::decode<skyobs::error_model_prediction_t>(
      skyobs::msgs::encode(samples::error_model_prediction()));
  ASSERT_TRUE(decoded.ok()) << decoded.error();
  const skyobs::error_model_prediction_t& m = decoded.value();
  ASSERT_EQ(m.resistance.size(), 2u);
  EXPECT_EQ(m.resistance[1], (std::vector<double>{2.0, 0.25}));
  EXPECT_EQ(m.keyframe_l[1], 7);
  EXPECT_EQ(m.sigma[1], 4.25);
  EXPECT_TRUE(std::isnan(m.error_truth[1]));
}

}  // namespace
