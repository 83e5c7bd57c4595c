// SPDX-License-Identifier: MIT
// Real-time mode through the commands: bad pacing options are errors naming the option and
// its value; a paced run prints its timing and writes it as JSON.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "shell.hpp"

namespace {

using ::testing::HasSubstr;

const std::string kBin = SKYOBS_BIN;
using dsaam::test::sh;

TEST(RealtimeCliTest, BadPacingOptionsAreErrorsNamingTheOptionAndValue) {
  const std::string planets = kBin + " dsaam planets --stop 100 ";
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {"--realtime 0", "--realtime 0: expected a pacing factor > 0"},
           {"--realtime -2", "--realtime -2: expected a pacing factor > 0"},
           {"--realtime abc", "--realtime abc: not a number"},
           {"--realtime 1x", "--realtime 1x: not a number"},
           {"--realtime inf", "--realtime inf: expected a pacing factor > 0"},
           {"--realtime 1 --late-policy sometimes",
            "--late-policy 'sometimes': unknown late policy"},
           {"--realtime 1 --late-tolerance-us -5", "--late-tolerance-us -5: expected >= 0"},
       }) {
    const auto [rc, out] = sh(planets + args);
    EXPECT_NE(rc, 0) << args;
    EXPECT_THAT(out, HasSubstr(says)) << args;
  }
  const auto [rc, out] = sh(kBin + " dsaam run /nonexistent.yaml --realtime nan");
  EXPECT_NE(rc, 0);
  EXPECT_THAT(out, HasSubstr("--realtime nan"));
}

TEST(RealtimeCliTest, PacedPlanetsPrintTheirTimingAndWriteItAsJson) {
  const std::string json = ::testing::TempDir() + "/planets_timing.json";
  const auto [rc, out] = sh(kBin + " dsaam planets --realtime 40 --timing-json " + json);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_THAT(out, HasSubstr("final state digest: 79ad170bebe16502"));
  EXPECT_THAT(out, HasSubstr("timing: realtime factor 40"));
  EXPECT_THAT(out,
              ::testing::ContainsRegex("timing: emitted on_time=[0-9]+ late=[0-9]+ dropped=0"));
  EXPECT_THAT(out, HasSubstr("timing: start skew"));
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(text, HasSubstr("\"factor\": 40,"));
  EXPECT_THAT(text, HasSubstr("\"node\": \"yellow\""));
  EXPECT_THAT(text,
              HasSubstr("\"flow\": \"red/pos\", \"direction\": \"emit\", \"messages\": 25000,"));
}

}  // namespace
