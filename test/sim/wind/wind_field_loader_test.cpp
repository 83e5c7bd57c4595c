// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/wind_field_loader.hpp"

#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "skyobs/sim/wind/cumulus_wind_field.hpp"
#include "skyobs/sim/wind/gridded_wind_field.hpp"
#include "skyobs/sim/wind/netcdf_export.hpp"
#include "test_files.hpp"

namespace skyobs::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string load_error(const std::string& path) {
  try {
    load_wind_field(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(WindFieldLoaderTest, AnalyticField) {
  const std::string path = test::scratch_path("mission.yaml");
  test::write_text(path, "wind_field:\n  seed: 5\n  mean_wind: [1, 2]\n");
  const auto field = load_wind_field(path);
  CumulusConfig c;
  c.seed = 5;
  c.mean_wind = Eigen::Vector2d(1, 2);
  const CumulusWindField expected(c);
  const Eigen::Vector3d p(10, 20, 900);
  EXPECT_EQ(field->wind(p, 30), expected.wind(p, 30));
}

TEST(WindFieldLoaderTest, NetcdfSectionIsRelativeToTheYamlFolder) {
  const std::string nc = test::scratch_path("les.nc");
  CumulusConfig c;
  const CumulusWindField analytic(c);
  export_netcdf(analytic, parse_grid_spec("0:100:50,0:100:50,800:900:50,0:10:10"), nc, "");
  const std::string path = test::scratch_path("mission.yaml");
  test::write_text(path, "wind_field: {netcdf: les.nc}\n");
  const auto field = load_wind_field(path);
  ASSERT_NE(dynamic_cast<const GriddedWindField*>(field.get()), nullptr);
  const Eigen::Vector3d p(50, 100, 850);
  EXPECT_EQ(field->wind(p, 10), analytic.wind(p, 10));

  const std::vector<Eigen::Vector3d> samples =
      sample_wind(*field, {SpaceTimePoint(50, 100, 850, 10), SpaceTimePoint(0, 0, 800, 0)});
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0], analytic.wind(p, 10));
  EXPECT_EQ(samples[1], analytic.wind(Eigen::Vector3d(0, 0, 800), 0));
}

TEST(WindFieldLoaderTest, ShippedExampleIsValidAndSpellsOutTheDefaults) {
  const auto field = load_wind_field(SKYOBS_SIM_WIND_CONFIG_DIR "/cumulus_example.yaml");
  const auto* cumulus = dynamic_cast<const CumulusWindField*>(field.get());
  ASSERT_NE(cumulus, nullptr);
  CumulusConfig defaults;
  defaults.seed = 1;
  const CumulusWindField expected(defaults);
  // Same thermals and same turbulence as the built-in defaults.
  EXPECT_EQ(to_yaml(cumulus->config()), to_yaml(defaults));
  const Eigen::Vector3d p(120, -40, 880);
  EXPECT_EQ(field->wind(p, 60), expected.wind(p, 60));
}

TEST(WindFieldLoaderTest, ErrorsNameTheFileAndKey) {
  const std::string path = test::scratch_path("mission.yaml");
  test::write_text(path, "planner: {}\n");
  EXPECT_THAT(load_error(path), HasSubstr(path + ": wind_field: missing key (the analytic "
                                                 "cumulus's keys, or netcdf: FILE)"));
  // A wind-field file holds the field alone: a key beside it would be read by nothing.
  test::write_text(path, "other_section: {a: 1}\nwind_field: {seed: 5}\n");
  EXPECT_THAT(load_error(path),
              HasSubstr(path + ": other_section: unknown key (known: wind_field)"));
  test::write_text(path, "wind_field: {netcdf: les.nc, seed: 3}\n");
  EXPECT_THAT(load_error(path), HasSubstr(path + ": wind_field.seed: unknown key (known: netcdf)"));
  test::write_text(path, "wind_field: {netcdf: [a.nc]}\n");
  EXPECT_THAT(load_error(path), HasSubstr(path + ": wind_field.netcdf: malformed value '[a.nc]', "
                                                 "expected a string"));
  test::write_text(path, "wind_field: {netcdf: missing.nc}\n");
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path + ": wind_field.netcdf: "),
                                      HasSubstr("missing.nc"), HasSubstr("cannot open")));
  test::write_text(path, "wind_field: {seed: 3, sigma: 1}\n");
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("wind_field.sigma: unknown key")));
  test::write_text(path, "wind_field: [unclosed\n");
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("not valid YAML")));
  EXPECT_THAT(load_error("/nonexistent.yaml"), HasSubstr("/nonexistent.yaml: cannot read"));
}

}  // namespace
}  // namespace skyobs::sim
