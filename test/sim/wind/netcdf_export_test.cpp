// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/netcdf_export.hpp"

#include <netcdf.h>

#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "skyobs/sim/wind/cumulus_wind_field.hpp"
#include "skyobs/sim/wind/gridded_wind_field.hpp"
#include "test_files.hpp"

namespace skyobs::sim {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string spec_error(const std::string& spec) {
  try {
    parse_grid_spec(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(GridSpecTest, ParsesInclusiveAxes) {
  const GridAxes a = parse_grid_spec("-100:100:50,0:25:10,800:1000:100,0:1:0.25");
  EXPECT_THAT(a.x, ElementsAre(-100, -50, 0, 50, 100));
  EXPECT_THAT(a.y, ElementsAre(0, 10, 20));  // 25 is not on the 10 m grid
  EXPECT_THAT(a.z, ElementsAre(800, 900, 1000));
  EXPECT_THAT(a.time, ElementsAre(0, 0.25, 0.5, 0.75, 1.0));
  // 0.1 steps: floating-point division must not lose the last point.
  EXPECT_EQ(parse_grid_spec("0:1:0.1,0:1:1,0:1:1,0:1:1").x.size(), 11u);
}

TEST(GridSpecTest, ErrorsNameTheAxisAndWhatIsWrong) {
  EXPECT_THAT(spec_error("0:1:1,0:1:1,0:1:1"), HasSubstr("expected 4 axes"));
  EXPECT_THAT(spec_error("0:1:1,0:1,0:1:1,0:1:1"),
              AllOf(HasSubstr("grid axis y '0:1'"), HasSubstr("START:END:STEP")));
  EXPECT_THAT(spec_error("0:1:1,0:1:1,0:1:1,0:abc:1"),
              AllOf(HasSubstr("grid axis t"), HasSubstr("'abc' is not a finite number")));
  EXPECT_THAT(spec_error("0:1:0,0:1:1,0:1:1,0:1:1"),
              AllOf(HasSubstr("grid axis x"), HasSubstr("STEP must be > 0")));
  EXPECT_THAT(spec_error("0:1:1,0:1:1,5:1:1,0:1:1"),
              AllOf(HasSubstr("grid axis z"), HasSubstr("END must be greater")));
  EXPECT_THAT(spec_error("0:1:1,0:1:1,0:1:2,0:1:1"),
              AllOf(HasSubstr("grid axis z"), HasSubstr("at least 2 points")));
  EXPECT_THAT(spec_error("0:10000:0.01,0:10000:1,0:1:1,0:1:1"), HasSubstr("points"));
}

TEST(NetcdfExportTest, ReadBackGivesTheSameFieldOnTheGrid) {
  CumulusConfig c;
  c.seed = 77;
  c.mean_wind = Eigen::Vector2d(1.5, 0.5);
  const CumulusWindField analytic(c);
  const GridAxes axes = parse_grid_spec("-300:300:50,-300:300:60,700:1300:100,0:20:10");
  const std::string path = test::scratch_path("cumulus.nc");
  export_netcdf(analytic, axes, path, to_yaml(c));

  const GriddedWindField gridded = load_netcdf_wind_field(path);
  EXPECT_EQ(gridded.axes().x, axes.x);
  EXPECT_EQ(gridded.axes().time, axes.time);
  for (const double t : axes.time)
    for (const double z : axes.z)
      for (const double y : axes.y)
        for (const double x : axes.x) {
          const Eigen::Vector3d p(x, y, z);
          EXPECT_EQ(gridded.wind(p, t), analytic.wind(p, t)) << p.transpose() << " t=" << t;
        }

  // The config that made the field is in the file.
  int id = 0;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &id), NC_NOERR);
  std::size_t len = 0;
  ASSERT_EQ(nc_inq_attlen(id, NC_GLOBAL, "skyobs_source", &len), NC_NOERR);
  std::string text(len, '\0');
  ASSERT_EQ(nc_get_att_text(id, NC_GLOBAL, "skyobs_source", text.data()), NC_NOERR);
  char units[16] = {};
  int w_var = 0;
  ASSERT_EQ(nc_inq_varid(id, "w", &w_var), NC_NOERR);
  ASSERT_EQ(nc_get_att_text(id, w_var, "units", units), NC_NOERR);
  nc_close(id);
  EXPECT_THAT(text, HasSubstr("seed: 77"));
  EXPECT_STREQ(units, "m/s");
}

TEST(NetcdfExportTest, FineGridInterpolatesTheAnalyticFieldClosely) {
  CumulusConfig c;
  c.seed = 2;
  c.turbulence.sigma = 0.0;  // the smooth part: 10 m cells resolve it
  const CumulusWindField analytic(c);
  const GridAxes axes = parse_grid_spec("-50:50:10,-50:50:10,900:960:10,0:10:5");
  const std::string path = test::scratch_path("fine.nc");
  export_netcdf(analytic, axes, path, "test");
  const GriddedWindField gridded = load_netcdf_wind_field(path);
  for (const Eigen::Vector4d& q :
       {Eigen::Vector4d(3, -7, 913, 2.5), Eigen::Vector4d(-41, 22, 955, 9)}) {
    const Eigen::Vector3d p = q.head<3>();
    EXPECT_NEAR((gridded.wind(p, q[3]) - analytic.wind(p, q[3])).norm(), 0.0, 0.01);
  }
}

// The classic format holds the same field, bit for bit.
TEST(NetcdfExportTest, ClassicFormatReadsBackAsNetcdf4Does) {
  CumulusConfig c;
  c.seed = 3;
  const CumulusWindField analytic(c);
  const GridAxes axes = parse_grid_spec("-50:50:25,-50:50:25,900:960:20,0:10:5");
  const std::string nc4 = test::scratch_path("field4.nc");
  const std::string classic = test::scratch_path("classic.nc");
  export_netcdf(analytic, axes, nc4, "test");
  export_netcdf(analytic, axes, classic, "test", NetcdfFormat::kClassic);
  EXPECT_EQ(test::read_text(classic).substr(0, 4), std::string("CDF\2", 4));
  EXPECT_EQ(test::read_text(nc4).substr(1, 3), "HDF");
  const GriddedWindField a = load_netcdf_wind_field(nc4);
  const GriddedWindField b = load_netcdf_wind_field(classic);
  EXPECT_EQ(a.axes().x, b.axes().x);
  EXPECT_EQ(a.axes().time, b.axes().time);
  EXPECT_EQ(a.u(), b.u());
  EXPECT_EQ(a.v(), b.v());
  EXPECT_EQ(a.w(), b.w());
}

TEST(NetcdfExportTest, UnwritablePathIsAnErrorNamingIt) {
  CumulusConfig c;
  const CumulusWindField analytic(c);
  try {
    export_netcdf(analytic, parse_grid_spec("0:1:1,0:1:1,0:1:1,0:1:1"), "/nonexistent/dir/f.nc",
                  "");
    FAIL() << "wrote into a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/f.nc"));
  }
}

TEST(NetcdfExportTest, AFailedExportLeavesNoFile) {
  // A gridded field sampled beyond its domain throws half-way through the export.
  GridAxes small = parse_grid_spec("0:10:10,0:10:10,0:10:10,0:1:1");
  const std::vector<double> zeros(small.size(), 0.0);
  const GriddedWindField field("small.nc", small, zeros, zeros, zeros);
  const std::string path = test::scratch_path("partial.nc");
  EXPECT_THROW(export_netcdf(field, parse_grid_spec("0:10:10,0:10:10,0:10:10,0:2:1"), path, ""),
               std::out_of_range);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace skyobs::sim
