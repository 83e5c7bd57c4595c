// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/gridded_wind_field.hpp"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "skyobs/sim/random/rng.hpp"
#include "test_files.hpp"

namespace skyobs::sim {
namespace {

using test::scratch_path;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kMultilinearTolerance = 1e-10;  // [m/s] round-off of a 16-term blend

// Non-uniform axes, z stretched like an LES grid.
GridAxes test_axes() {
  GridAxes a;
  a.x = {-100.0, -40.0, 0.0, 10.0, 75.0};
  a.y = {0.0, 20.0, 30.0, 90.0};
  a.z = {500.0, 510.0, 530.0, 570.0, 650.0};
  a.time = {0.0, 1.0, 3.0};
  return a;
}

// Multilinear functions of (x, y, z, t): quadrilinear interpolation reproduces them exactly.
Eigen::Vector3d multilinear(double x, double y, double z, double t) {
  return {1.0 + 0.01 * x - 0.02 * y + 0.001 * x * z * 1e-2 + 0.5 * t,
          -2.0 + 0.003 * x * y * t + 0.01 * z,
          0.1 * (1.0 + 0.01 * x) * (2.0 - 0.01 * y) * (0.001 * z) * (1.0 + t)};
}

struct Values {
  std::vector<double> u, v, w;
};

Values sample(const GridAxes& a, Eigen::Vector3d (*f)(double, double, double, double)) {
  Values out;
  for (const double t : a.time)
    for (const double z : a.z)
      for (const double y : a.y)
        for (const double x : a.x) {
          const Eigen::Vector3d w = f(x, y, z, t);
          out.u.push_back(w.x());
          out.v.push_back(w.y());
          out.w.push_back(w.z());
        }
  return out;
}

GriddedWindField multilinear_field() {
  const GridAxes a = test_axes();
  Values v = sample(a, multilinear);
  return GriddedWindField("test.nc", a, v.u, v.v, v.w);
}

TEST(GriddedWindFieldTest, ExactOnGridPoints) {
  const GriddedWindField f = multilinear_field();
  const GridAxes& a = f.axes();
  std::size_t flat = 0;
  for (const double t : a.time)
    for (const double z : a.z)
      for (const double y : a.y)
        for (const double x : a.x) {
          const Eigen::Vector3d w = f.wind(Eigen::Vector3d(x, y, z), t);
          EXPECT_EQ(w.x(), f.u()[flat]);  // bit for bit
          EXPECT_EQ(w.y(), f.v()[flat]);
          EXPECT_EQ(w.z(), f.w()[flat]);
          ++flat;
        }
}

TEST(GriddedWindFieldTest, ExactForMultilinearFunctionsAnywhereInside) {
  const GriddedWindField f = multilinear_field();
  Rng rng(17);
  for (int i = 0; i < 2000; ++i) {
    const double x = rng.uniform(-100, 75), y = rng.uniform(0, 90), z = rng.uniform(500, 650),
                 t = rng.uniform(0, 3);
    EXPECT_NEAR((f.wind(Eigen::Vector3d(x, y, z), t) - multilinear(x, y, z, t)).norm(), 0.0,
                kMultilinearTolerance);
  }
}

TEST(GriddedWindFieldTest, LinearBetweenGridPointsAlongEachAxis) {
  // A field that is 1 at one interior grid point and 0 elsewhere: a hat function.
  const GridAxes a = test_axes();
  std::vector<double> u(a.size(), 0.0);
  const std::size_t it = 1, iz = 2, iy = 1, ix = 2;  // (1 s, 530 m, 20 m, 0 m)
  u[((it * a.z.size() + iz) * a.y.size() + iy) * a.x.size() + ix] = 1.0;
  const GriddedWindField f("hat.nc", a, u, std::vector<double>(a.size(), 0.0),
                           std::vector<double>(a.size(), 0.0));
  for (const double s : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    // Towards each neighbour the value falls linearly from 1 to 0.
    EXPECT_NEAR(f.wind(Eigen::Vector3d(0.0 + s * 10.0, 20, 530), 1.0).x(), 1.0 - s, 1e-15);
    EXPECT_NEAR(f.wind(Eigen::Vector3d(0.0 - s * 40.0, 20, 530), 1.0).x(), 1.0 - s, 1e-15);
    EXPECT_NEAR(f.wind(Eigen::Vector3d(0, 20 + s * 10.0, 530), 1.0).x(), 1.0 - s, 1e-15);
    EXPECT_NEAR(f.wind(Eigen::Vector3d(0, 20, 530 + s * 40.0), 1.0).x(), 1.0 - s, 1e-15);
    EXPECT_NEAR(f.wind(Eigen::Vector3d(0, 20, 530), 1.0 + s * 2.0).x(), 1.0 - s, 1e-15);
    EXPECT_NEAR(f.wind(Eigen::Vector3d(0, 20, 530), 1.0 - s).x(), 1.0 - s, 1e-15);
  }
  // Product of the hats in the diagonal direction.
  EXPECT_NEAR(f.wind(Eigen::Vector3d(5, 25, 550), 2.0).x(), 0.5 * 0.5 * 0.5 * 0.5, 1e-15);
}

TEST(GriddedWindFieldTest, DomainIsClosedAndOutsideIsAClearError) {
  const GriddedWindField f = multilinear_field();
  EXPECT_TRUE(f.contains(Eigen::Vector3d(75, 90, 650), 3.0));
  EXPECT_NO_THROW(f.wind(Eigen::Vector3d(75, 90, 650), 3.0));
  EXPECT_NO_THROW(f.wind(Eigen::Vector3d(-100, 0, 500), 0.0));
  EXPECT_FALSE(f.contains(Eigen::Vector3d(75.001, 90, 650), 3.0));
  try {
    f.wind(Eigen::Vector3d(0, 0, 651), 1.0);
    FAIL() << "no error outside the domain";
  } catch (const std::out_of_range& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("test.nc"), HasSubstr("outside the field"),
                                HasSubstr("z = 651 m"), HasSubstr("[500, 650]")));
  }
  try {
    f.wind(Eigen::Vector3d(0, 0, 600), 3.5);
    FAIL() << "no error after the last time";
  } catch (const std::out_of_range& e) {
    EXPECT_THAT(e.what(), HasSubstr("time = 3.5 s is not in [0, 3]"));
  }
  EXPECT_THROW(f.wind(Eigen::Vector3d(std::nan(""), 0, 600), 1.0), std::out_of_range);
}

TEST(GriddedWindFieldTest, ConstructorRejectsBadAxesSizesAndValues) {
  const GridAxes good = test_axes();
  const Values v = sample(good, multilinear);
  auto error = [&](GridAxes a, Values vals) -> std::string {
    try {
      GriddedWindField("bad.nc", std::move(a), vals.u, vals.v, vals.w);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "<no error>";
  };
  GridAxes a = good;
  a.z[2] = a.z[1];
  EXPECT_THAT(error(a, v), AllOf(HasSubstr("bad.nc"), HasSubstr("axis 'z' is not strictly")));
  a = good;
  a.time = {0.0};
  EXPECT_THAT(error(a, v), HasSubstr("axis 'time' has 1 point(s), expected at least 2"));
  Values short_v = v;
  short_v.v.pop_back();
  EXPECT_THAT(error(good, short_v), HasSubstr("variable 'v' has 299 values, expected 300"));
  Values nan_v = v;
  nan_v.w[7] = std::nan("");
  EXPECT_THAT(error(good, nan_v),
              AllOf(HasSubstr("variable 'w' is nan"), HasSubstr("index (0, 0, 1, 2)")));
}

// ---- NetCDF files, well and badly formed, written with the NetCDF API ----

struct NcSpec {
  std::vector<std::string> u_dims{"time", "z", "y", "x"};
  bool write_w = true;
  bool write_x_coordinate = true;
  bool as_float = false;
  double nan_at = -1;  // flat index of a NaN in v, or -1
  bool leave_u_unwritten = false;
  bool decreasing_y = false;
  int format = NC_NETCDF4;  // or NC_64BIT_OFFSET: classic, data uncompressed in the file
};

void nc(int status) {
  if (status != NC_NOERR)
    throw std::runtime_error(std::string("test writer: ") + nc_strerror(status));
}

void write_file(const std::string& path, const NcSpec& spec) {
  const GridAxes a = test_axes();
  Values vals = sample(a, multilinear);
  if (spec.nan_at >= 0) vals.v[static_cast<std::size_t>(spec.nan_at)] = std::nan("");
  int id = 0;
  nc(nc_create(path.c_str(), spec.format | NC_CLOBBER, &id));
  std::vector<double> y = a.y;
  if (spec.decreasing_y) std::reverse(y.begin(), y.end());
  const std::vector<std::pair<std::string, std::vector<double>>> axes{
      {"time", a.time}, {"z", a.z}, {"y", y}, {"x", a.x}};
  std::map<std::string, int> dim;
  std::vector<std::pair<int, const std::vector<double>*>> coordinate_vars;
  for (const auto& [name, values] : axes) {
    nc(nc_def_dim(id, name.c_str(), values.size(), &dim[name]));
    if (name == "x" && !spec.write_x_coordinate) continue;
    int var = 0;
    nc(nc_def_var(id, name.c_str(), NC_DOUBLE, 1, &dim[name], &var));
    coordinate_vars.emplace_back(var, &values);
  }
  const nc_type type = spec.as_float ? NC_FLOAT : NC_DOUBLE;
  std::vector<std::pair<int, const std::vector<double>*>> data_vars;
  for (const auto& [name, values] : std::vector<std::pair<std::string, const std::vector<double>*>>{
           {"u", &vals.u}, {"v", &vals.v}, {"w", &vals.w}}) {
    if (name == "w" && !spec.write_w) continue;
    std::vector<int> dims;
    for (const std::string& d :
         name == "u" ? spec.u_dims : std::vector<std::string>{"time", "z", "y", "x"}) {
      dims.push_back(dim.at(d));
    }
    int var = 0;
    nc(nc_def_var(id, name.c_str(), type, static_cast<int>(dims.size()), dims.data(), &var));
    if (name == "u" && spec.leave_u_unwritten) continue;
    if (name == "u" && spec.u_dims.size() != 4) continue;
    data_vars.emplace_back(var, values);
  }
  nc(nc_enddef(id));
  for (const auto& [var, values] : coordinate_vars) nc(nc_put_var_double(id, var, values->data()));
  for (const auto& [var, values] : data_vars) nc(nc_put_var_double(id, var, values->data()));
  nc(nc_close(id));
}

std::string load_error(const std::string& path) {
  try {
    load_netcdf_wind_field(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(NetcdfWindFieldTest, ReadsAWellFormedFile) {
  const std::string path = scratch_path("good.nc");
  write_file(path, NcSpec{});
  const GriddedWindField f = load_netcdf_wind_field(path);
  const GriddedWindField expected = multilinear_field();
  EXPECT_EQ(f.source(), path);
  EXPECT_EQ(f.axes().z, expected.axes().z);
  EXPECT_EQ(f.u(), expected.u());
  EXPECT_EQ(f.v(), expected.v());
  EXPECT_EQ(f.w(), expected.w());
}

TEST(NetcdfWindFieldTest, ReadsFloatVariables) {
  const std::string path = scratch_path("float.nc");
  NcSpec spec;
  spec.as_float = true;
  write_file(path, spec);
  const GriddedWindField f = load_netcdf_wind_field(path);
  const GriddedWindField expected = multilinear_field();
  for (std::size_t i = 0; i < f.u().size(); ++i) {
    EXPECT_EQ(f.u()[i], static_cast<double>(static_cast<float>(expected.u()[i])));
  }
}

TEST(NetcdfWindFieldTest, MissingFileOrNotNetcdf) {
  EXPECT_THAT(load_error("/nonexistent/field.nc"),
              AllOf(HasSubstr("/nonexistent/field.nc"), HasSubstr("cannot open as NetCDF")));
  const std::string path = scratch_path("text.nc");
  test::write_text(path, "this is not netcdf\n");
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("cannot open as NetCDF")));
}

TEST(NetcdfWindFieldTest, MissingVariable) {
  const std::string path = scratch_path("no_w.nc");
  NcSpec spec;
  spec.write_w = false;
  write_file(path, spec);
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("missing variable 'w'")));
}

TEST(NetcdfWindFieldTest, MissingCoordinateVariable) {
  const std::string path = scratch_path("no_x.nc");
  NcSpec spec;
  spec.write_x_coordinate = false;
  write_file(path, spec);
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("missing variable 'x'")));
}

TEST(NetcdfWindFieldTest, WrongDimensions) {
  const std::string path = scratch_path("xyz_order.nc");
  NcSpec spec;
  spec.u_dims = {"time", "x", "y", "z"};
  write_file(path, spec);
  EXPECT_THAT(load_error(path),
              AllOf(HasSubstr(path), HasSubstr("variable 'u' has dimensions (time, x, y, z)"),
                    HasSubstr("expected (time, z, y, x)")));
  const std::string path3 = scratch_path("three_dims.nc");
  spec.u_dims = {"z", "y", "x"};
  write_file(path3, spec);
  EXPECT_THAT(load_error(path3), HasSubstr("variable 'u' has dimensions (z, y, x)"));
}

TEST(NetcdfWindFieldTest, NanInData) {
  const std::string path = scratch_path("nan.nc");
  NcSpec spec;
  spec.nan_at = 123;
  write_file(path, spec);
  // 123 = ((1 * 5 + 1) * 4 + 0) * 5 + 3: time 1, z 1, y 0, x 3.
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("variable 'v' is nan"),
                                      HasSubstr("index (1, 1, 0, 3) = (1 s, 510 m, 0 m, 10 m)")));
}

TEST(NetcdfWindFieldTest, UnwrittenDataIsAFillValueError) {
  const std::string path = scratch_path("unwritten.nc");
  NcSpec spec;
  spec.leave_u_unwritten = true;
  write_file(path, spec);
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("variable 'u' has the fill value"),
                                      HasSubstr("index 0")));
}

TEST(NetcdfWindFieldTest, CoordinateNotStrictlyIncreasing) {
  const std::string path = scratch_path("decreasing.nc");
  NcSpec spec;
  spec.decreasing_y = true;
  write_file(path, spec);
  EXPECT_THAT(load_error(path),
              AllOf(HasSubstr(path), HasSubstr("axis 'y' is not strictly increasing")));
}

TEST(NetcdfWindFieldTest, ReadsAClassicFile) {
  const std::string path = scratch_path("classic.nc");
  NcSpec spec;
  spec.format = NC_64BIT_OFFSET;
  write_file(path, spec);
  const GriddedWindField f = load_netcdf_wind_field(path);
  EXPECT_EQ(f.u(), multilinear_field().u());
  EXPECT_EQ(f.w(), multilinear_field().w());
}

// A well-formed classic file at `path` whose 12 header bytes `field` (a name's length, the
// name padded to 4 bytes, then a 4-byte count) have their count replaced by `count`. `at`
// is where `field` starts (npos: not found, nothing written), `size` the file's bytes.
struct ForgedHeader {
  std::size_t at, size;
};
ForgedHeader forge_classic_header(const std::string& path, const std::string& field,
                                  const std::string& count) {
  NcSpec spec;
  spec.format = NC_64BIT_OFFSET;
  write_file(path, spec);
  std::string bytes = test::read_text(path);
  const std::size_t at = bytes.find(field);
  if (at != std::string::npos) {
    bytes.replace(at + 8, 4, count);
    test::write_text(path, bytes);
  }
  return {at, bytes.size()};
}

// A classic file whose header claims an x dimension of 8 000 000 points (the bytes are a
// well-formed file's but for that length): refused, naming the file, before anything is
// allocated for the axis (NetCDF checks at open that the variables fit in the file).
TEST(NetcdfWindFieldTest, AForgedDimensionLengthIsRefusedBeforeAnyAllocation) {
  // In the header's dimension list: name length 1, "x" padded to 4 bytes, length 5.
  const std::string path = scratch_path("forged_dim.nc");
  const ForgedHeader f =
      forge_classic_header(path, std::string("\0\0\0\1x\0\0\0\0\0\0\5", 12),
                           std::string("\x00\x7a\x12\x00", 4));  // 8 000 000, big-endian
  ASSERT_NE(f.at, std::string::npos);
  EXPECT_THAT(load_error(path), AllOf(HasSubstr(path), HasSubstr("cannot open as NetCDF")));
}

// A classic file whose header gives variable u 2^31 - 1 dimensions: refused before libnetcdf
// reads the header (it would allocate for that many first), naming file, byte and count.
TEST(NetcdfWindFieldTest, AForgedCountInAClassicHeaderIsRefusedBeforeNetcdfReadsIt) {
  // In the variable list: name length 1, "u" padded to 4 bytes, 4 dimensions.
  const std::string path = scratch_path("forged_ndims.nc");
  const ForgedHeader f = forge_classic_header(path, std::string("\0\0\0\1u\0\0\0\0\0\0\4", 12),
                                              std::string("\x7f\xff\xff\xff", 4));
  ASSERT_NE(f.at, std::string::npos);
  EXPECT_THAT(load_error(path),
              AllOf(HasSubstr(path),
                    HasSubstr("cannot open as NetCDF: classic NetCDF header at byte " +
                              std::to_string(f.at + 12)),
                    HasSubstr("2147483647 dimension ids of a variable cannot fit in the " +
                              std::to_string(f.size - f.at - 12) + " bytes left")));
}

// A variable longer than the memory limit is refused before it is read, naming it: a
// NetCDF-4 dimension may be long while its compressed data are small.
TEST(NetcdfWindFieldTest, AnAxisBeyondTheMemoryLimitIsRefusedBeforeItIsRead) {
  const std::string path = scratch_path("axis_limit.nc");
  write_file(path, NcSpec{});
  try {
    load_netcdf_wind_field(path, 32);  // 4 doubles; x, read first, has 5
    FAIL() << "no limit on an axis";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(
        e.what(),
        AllOf(
            HasSubstr(path),
            HasSubstr("variable 'x' has 5 values, more than the memory limit of 32 bytes holds")));
  }
}

TEST(NetcdfWindFieldTest, TooLargeIsRefused) {
  const std::string path = scratch_path("big.nc");
  write_file(path, NcSpec{});
  try {
    load_netcdf_wind_field(path, 1000);
    FAIL() << "no size limit";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(path), HasSubstr("300 grid points")));
  }
}

}  // namespace
}  // namespace skyobs::sim
