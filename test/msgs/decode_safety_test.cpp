// SPDX-License-Identifier: MIT
// Bad bytes never crash the decoder: truncation, trailing bytes, wrong fingerprints, bad
// counts, bad strings and booleans, random corruption are rejected with a message, or (for
// random corruption only) decode to a message that re-encodes to exactly those bytes. Under
// SKYOBS_SANITIZE=address,undefined this also shows that nothing is read out of bounds.
// encode<T>() refuses messages whose counts disagree with their vectors.
#include <climits>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "msgs_gtest.hpp"
#include "msgs_test_support.hpp"
#include "skyobs/msgs/decode.hpp"

namespace {

using skyobs::msgs::SchemaIndex;
using skyobs::msgs::testing::AllTypes;
using skyobs::msgs::testing::patch;
using skyobs::msgs::testing::RandomEncoder;
using skyobs::msgs::testing::record_fields;
using skyobs::msgs::testing::TypeNames;
namespace samples = skyobs::msgs::testing::samples;

// EXPECT_TRUE(contains(error, "...")) prints both strings when it fails.
::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "\"" << text << "\"\n  does not contain \"" << part << "\"";
}

template <class T>
std::string type_prefix() {
  return std::string("skyobs::msgs::decode<") + T::getTypeName() + ">: ";
}

template <class T>
class MsgsDecodeSafetyTest : public ::testing::Test {
 protected:
  std::vector<std::uint8_t> random_sample(std::mt19937_64& rng) {
    RandomEncoder random(rng);
    return random.template encode<T>();
  }
};
TYPED_TEST_SUITE(MsgsDecodeSafetyTest, AllTypes, TypeNames);

TYPED_TEST(MsgsDecodeSafetyTest, RejectsEveryTruncation) {
  std::mt19937_64 rng(0x7a11'0000u + SchemaIndex<TypeParam>::value);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<std::uint8_t> bytes = this->random_sample(rng);
    for (std::size_t len = 0; len < bytes.size(); ++len) {
      const std::vector<std::uint8_t> prefix(bytes.begin(), bytes.begin() + len);
      const auto decoded = skyobs::msgs::decode<TypeParam>(prefix);
      ASSERT_FALSE(decoded.ok()) << "prefix of " << len << " of " << bytes.size() << " bytes";
      ASSERT_TRUE(contains(decoded.error(), type_prefix<TypeParam>()));
    }
  }
  EXPECT_FALSE(skyobs::msgs::decode<TypeParam>(nullptr, 0).ok());
}

TYPED_TEST(MsgsDecodeSafetyTest, RejectsTrailingBytes) {
  std::mt19937_64 rng(0x7a12'0000u + SchemaIndex<TypeParam>::value);
  for (int extra = 1; extra <= 16; ++extra) {
    std::vector<std::uint8_t> bytes = this->random_sample(rng);
    bytes.insert(bytes.end(), static_cast<std::size_t>(extra), std::uint8_t{0});
    const auto decoded = skyobs::msgs::decode<TypeParam>(bytes);
    ASSERT_FALSE(decoded.ok());
    EXPECT_TRUE(contains(decoded.error(), std::to_string(extra) + " trailing bytes"));
  }
}

TYPED_TEST(MsgsDecodeSafetyTest, RejectsWrongFingerprint) {
  std::mt19937_64 rng(0x7a13'0000u + SchemaIndex<TypeParam>::value);
  const std::vector<std::uint8_t> bytes = this->random_sample(rng);
  for (int bit = 0; bit < 64; ++bit) {
    std::vector<std::uint8_t> wrong = bytes;
    wrong[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    const auto decoded = skyobs::msgs::decode<TypeParam>(wrong);
    ASSERT_FALSE(decoded.ok()) << "bit " << bit;
    EXPECT_TRUE(contains(decoded.error(), "fingerprint"));
  }
  // Every other type's bytes are rejected as well.
  skyobs::msgs::testing::for_each_type([&](auto other) {
    using Other = decltype(other);
    if (SchemaIndex<Other>::value == SchemaIndex<TypeParam>::value) {
      return;
    }
    const auto decoded = skyobs::msgs::decode<TypeParam>(skyobs::msgs::encode(Other{}));
    EXPECT_FALSE(decoded.ok()) << Other::getTypeName() << " decoded as "
                               << TypeParam::getTypeName();
  });
}

// Every count field, patched to a negative, huge or wrapping value, is rejected before
// anything is allocated, unless the arrays it sizes are empty anyway (num_metrics when
// num_pairs is 0): then the bytes are a valid message and must re-encode exactly. Off by one
// likewise. 0x40000000 and 0x20000000 are the counts for which lcm_coretypes.h's
// `int total_size = sizeof(T) * n` wraps to 0 (4- and 8-byte elements).
TYPED_TEST(MsgsDecodeSafetyTest, RejectsNegativeAndOverlongCounts) {
  std::mt19937_64 rng(0x7a14'0000u + SchemaIndex<TypeParam>::value);
  const std::vector<std::int64_t> negative = {-1, INT32_MIN};
  const std::vector<std::int64_t> huge = {INT32_MAX, 0x40000000, 0x20000000, 0x10000001, 1 << 20};
  int counts_seen = 0;
  int huge_rejected = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<std::uint8_t> bytes = this->random_sample(rng);
    const auto [error, fields] = record_fields<TypeParam>(bytes);
    ASSERT_EQ(error, "");
    for (const auto& f : fields) {
      if (!f.field->is_count) {
        continue;
      }
      ++counts_seen;
      const std::int64_t original =
          skyobs::msgs::detail::read_integer(bytes.data() + f.offset, f.field->size);
      for (const std::int64_t value : negative) {
        std::vector<std::uint8_t> patched = bytes;
        patch(patched, f.offset, value, f.field->size);
        const auto decoded = skyobs::msgs::decode<TypeParam>(patched);
        ASSERT_FALSE(decoded.ok()) << f.path << " = " << value;
        EXPECT_TRUE(contains(decoded.error(), std::string(f.field->name) + " = " +
                                                  std::to_string(value) + " is not a count"));
      }
      std::vector<std::int64_t> others = huge;
      others.push_back(original - 1);
      others.push_back(original + 1);
      for (const std::int64_t value : others) {
        std::vector<std::uint8_t> patched = bytes;
        patch(patched, f.offset, value, f.field->size);
        const auto decoded = skyobs::msgs::decode<TypeParam>(patched);
        if (decoded.ok()) {
          EXPECT_EQ(skyobs::msgs::encode(decoded.value()), patched) << f.path << " = " << value;
        } else {
          huge_rejected += value >= (1 << 20) ? 1 : 0;
          EXPECT_TRUE(contains(decoded.error(), type_prefix<TypeParam>()));
        }
      }
    }
  }
  std::int32_t count_fields = 0;
  const auto& s = skyobs::msgs::testing::schema_of(SchemaIndex<TypeParam>::value);
  for (std::int32_t k = 0; k < s.num_fields; ++k) {
    count_fields += skyobs::msgs::testing::field_of(s, k).is_count ? 1 : 0;
  }
  if (count_fields > 0) {
    EXPECT_GT(counts_seen, 0) << "no count field was patched";
    // Most huge counts size a non-empty array and must have been refused.
    EXPECT_GT(huge_rejected, counts_seen * static_cast<int>(huge.size()) / 2);
  }
}

// Random byte corruption: rejected, or accepted only if the bytes are a canonical message.
TYPED_TEST(MsgsDecodeSafetyTest, SurvivesRandomCorruption) {
  std::mt19937_64 rng(0x7a15'0000u + SchemaIndex<TypeParam>::value);
  int accepted = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> bytes = this->random_sample(rng);
    const int flips = std::uniform_int_distribution<int>(1, 4)(rng);
    for (int k = 0; k < flips; ++k) {
      // Leave the fingerprint alone half the time, so the walk gets past it.
      const std::size_t lo = trial % 2 == 0 ? 8 : 0;
      const std::size_t at = std::uniform_int_distribution<std::size_t>(lo, bytes.size() - 1)(rng);
      bytes[at] = static_cast<std::uint8_t>(rng());
    }
    const auto decoded = skyobs::msgs::decode<TypeParam>(bytes);
    if (decoded.ok()) {
      ++accepted;
      ASSERT_EQ(skyobs::msgs::encode(decoded.value()), bytes) << "trial " << trial;
    } else {
      ASSERT_TRUE(contains(decoded.error(), type_prefix<TypeParam>()));
    }
  }
  this->RecordProperty("accepted", accepted);
}

// Why decode.hpp exists: LCM's own decoder throws out of decode() on a negative count
// instead of returning < 0. (It does worse with huge counts, see decode.hpp: not run here.)
TEST(MsgsRawLcmDecodeTest, NegativeArrayCountThrowsInsteadOfFailing) {
  std::vector<std::uint8_t> bytes = skyobs::msgs::encode(samples::control_plan());
  const std::size_t num_slices_at = 8 + 8 + 4 + 8 + 8 + 8 + 8;  // after airspeed
  ASSERT_EQ(skyobs::msgs::detail::read_integer(bytes.data() + num_slices_at, 4), 3);
  patch(bytes, num_slices_at, -1, 4);
  skyobs::control_plan_t raw{};
  EXPECT_THROW(raw.decode(bytes.data(), 0, static_cast<int>(bytes.size())), std::length_error);
  const auto decoded = skyobs::msgs::decode<skyobs::control_plan_t>(bytes);
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.error(),
            "skyobs::msgs::decode<control_plan_t>: field turn_radius: num_slices = -1 is not a "
            "count in [0, 2^31)");
}

TEST(MsgsRawLcmDecodeTest, ZeroStringLengthThrowsInsteadOfFailing) {
  std::vector<std::uint8_t> bytes = skyobs::msgs::encode(skyobs::mission_status_t{});
  const std::size_t length_at = bytes.size() - 5;  // empty message: length 1, then NUL
  ASSERT_EQ(skyobs::msgs::detail::read_integer(bytes.data() + length_at, 4), 1);
  patch(bytes, length_at, 0, 4);
  skyobs::mission_status_t raw{};
  EXPECT_THROW(raw.decode(bytes.data(), 0, static_cast<int>(bytes.size())), std::length_error);
  const auto decoded = skyobs::msgs::decode<skyobs::mission_status_t>(bytes);
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(contains(decoded.error(), "field message: string has length 0"));
}

TEST(MsgsDecodeErrorTest, NamesTheArrayThatIsCut) {
  const std::vector<std::uint8_t> bytes = skyobs::msgs::encode(samples::gp_model());
  // 20 bytes short: the two 60-byte samples no longer fit; refused before either is read.
  const std::vector<std::uint8_t> cut(bytes.begin(), bytes.end() - 20);
  const auto decoded = skyobs::msgs::decode<skyobs::gp_model_t>(cut);
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.error(),
            "skyobs::msgs::decode<gp_model_t>: field samples: [num_samples = 2] = 2 elements of "
            "at least 60 bytes do not fit in the 100 bytes left at offset " +
                std::to_string(bytes.size() - 120));
}

TEST(MsgsDecodeErrorTest, RejectsBooleanOtherThanZeroOrOne) {
  std::vector<std::uint8_t> bytes = skyobs::msgs::encode(skyobs::aircraft_sensors_t{});
  bytes[8 + 8 + 4] = 7;  // gps_fix
  const auto decoded = skyobs::msgs::decode<skyobs::aircraft_sensors_t>(bytes);
  ASSERT_FALSE(decoded.ok());
  EXPECT_TRUE(contains(decoded.error(), "field gps_fix: boolean is 7, not 0 or 1"));
}

TEST(MsgsDecodeErrorTest, RejectsBadStrings) {
  skyobs::mission_status_t m{};
  m.message = "abc";
  const std::vector<std::uint8_t> good = skyobs::msgs::encode(m);
  const std::size_t text_at = good.size() - 4;  // "abc\0"
  const struct {
    std::size_t at;
    std::uint8_t byte;
    const char* expected;
  } cases[] = {
      {text_at + 1, 0x00, "contains a NUL byte at index 1"},
      {text_at + 1, 0xC3, "is not valid UTF-8 at byte 1"},  // lead byte, then 'c'
      {text_at + 0, 0xED, "is not valid UTF-8 at byte 0"},
      {text_at + 3, 'd', "is not NUL-terminated"},
  };
  for (const auto& c : cases) {
    std::vector<std::uint8_t> bytes = good;
    bytes[c.at] = c.byte;
    const auto decoded = skyobs::msgs::decode<skyobs::mission_status_t>(bytes);
    ASSERT_FALSE(decoded.ok()) << c.expected;
    EXPECT_TRUE(contains(decoded.error(), std::string("field message: string ") + c.expected));
  }
}

TEST(MsgsDecodeErrorTest, ValueOfFailedDecodeThrows) {
  const auto decoded = skyobs::msgs::decode<skyobs::wind_sample_t>(nullptr, 0);
  ASSERT_FALSE(decoded.ok());
  EXPECT_THROW(decoded.value(), std::logic_error);
}

TEST(MsgsEncodeTest, RejectsCountThatDisagreesWithItsVector) {
  skyobs::control_plan_t plan = samples::control_plan();
  plan.num_slices = 4;  // LCM's encoder would read turn_radius[3], past the end
  try {
    skyobs::msgs::encode(plan);
    FAIL() << "encode accepted num_slices = 4 with 3 slices";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "skyobs::msgs::encode<control_plan_t>: turn_radius: has 3 elements but "
                 "num_slices is 4");
  }
  plan.num_slices = -1;
  EXPECT_THROW(skyobs::msgs::encode(plan), std::invalid_argument);
}

TEST(MsgsEncodeTest, NamesTheNestedElementThatDisagrees) {
  skyobs::error_model_prediction_t m = samples::error_model_prediction();
  m.resistance[1].pop_back();
  EXPECT_EQ(skyobs::msgs::check(m), "resistance[1]: has 1 elements but num_metrics is 2");

  skyobs::covisibility_graph_t graph{};
  graph.num_keyframes = 1;
  graph.keyframes.resize(1);
  graph.num_edges = 2;
  graph.edges.resize(1);
  EXPECT_EQ(skyobs::msgs::check(graph), "edges: has 1 elements but num_edges is 2");
}

TEST(MsgsEncodeTest, RejectsStringsAndBooleansLcmCannotCarry) {
  skyobs::mission_status_t status{};
  status.message = std::string("a\0b", 3);  // LCM's encoder stops at the NUL
  EXPECT_EQ(skyobs::msgs::check(status), "message: contains a NUL byte at index 1");
  status.message = "\xff";
  EXPECT_EQ(skyobs::msgs::check(status), "message: is not valid UTF-8 at byte 0");

  skyobs::aircraft_sensors_t sensors{};
  sensors.gps_fix = 2;
  EXPECT_EQ(skyobs::msgs::check(sensors), "gps_fix: boolean is 2, not 0 or 1");
}

}  // namespace
