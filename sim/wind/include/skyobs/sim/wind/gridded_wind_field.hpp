// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skyobs/sim/wind/wind_field.hpp"

namespace skyobs::sim {

/// The coordinates of a rectilinear 4D grid: each axis strictly increasing, at least 2
/// points, possibly non-uniform (LES grids stretch in z).
struct GridAxes {
  std::vector<double> x;     ///< [m] ENU east
  std::vector<double> y;     ///< [m] ENU north
  std::vector<double> z;     ///< [m] up
  std::vector<double> time;  ///< [s] simulation time

  /// Number of grid points, time * z * y * x.
  std::size_t size() const { return time.size() * z.size() * y.size() * x.size(); }
};

/// A wind field given on a rectilinear grid, interpolated quadrilinearly in (x, y, z, t).
///
/// Values are stored as in a NetCDF file with dimensions (time, z, y, x): the flat index of
/// grid point (it, iz, iy, ix) is ((it * nz + iz) * ny + iy) * nx + ix. Inside a cell the
/// interpolant is the product-linear blend of the 16 corner values,
///
///   f(x, y, z, t) = sum_{corners c} f_c prod_{d in x,y,z,t} (1 - |d - d_c| / h_d),
///
/// so it is exact on grid points, linear along every grid line, and exact everywhere for
/// any function of the form a(x) b(y) c(z) d(t) with a..d affine (and sums of such).
class GriddedWindField final : public WindField {
 public:
  /// @param source name used in error messages (the file name).
  /// @param u, v, w [m/s] values in (time, z, y, x) order, axes.size() each.
  /// @throws std::invalid_argument "<source>: ..." if an axis has fewer than 2 points, is
  ///         not strictly increasing or not finite, a value array has the wrong size, or a
  ///         value is NaN or infinite (naming the variable and grid index).
  GriddedWindField(std::string source, GridAxes axes, std::vector<double> u, std::vector<double> v,
                   std::vector<double> w);

  /// Quadrilinear interpolation.
  /// @throws std::out_of_range "<source>: point (x, y, z, t) = (...) is outside the field:
  ///         x = 5000 > x_max = 4000" (naming the first coordinate that is out).
  Eigen::Vector3d wind(const Eigen::Vector3d& p_W, double t) const override;

  /// True when (p_W, t) is inside the closed domain (boundaries included).
  bool contains(const Eigen::Vector3d& p_W, double t) const;

  const std::string& source() const { return source_; }
  const GridAxes& axes() const { return axes_; }
  const std::vector<double>& u() const { return u_; }
  const std::vector<double>& v() const { return v_; }
  const std::vector<double>& w() const { return w_; }

 private:
  std::string source_;
  GridAxes axes_;
  std::vector<double> u_, v_, w_;
};

/// Reads a NetCDF file (classic or NetCDF-4) holding variables `u`, `v`, `w` [m/s] with
/// dimensions exactly (time, z, y, x), in that order, and 1D coordinate variables `time` [s],
/// `z`, `y`, `x` [m] over the dimension of the same name. Any numeric type is read as double.
/// Values equal to the variable's `_FillValue` (or the NetCDF default fill, i.e. never
/// written) are rejected like NaN.
///
/// The whole field is loaded in memory (3 * 8 bytes per grid point); a file larger than
/// max_bytes is refused rather than exhausting memory (crop it, e.g. `ncks -d`).
///
/// The file is read in a child process (fork) under a CPU limit of cpu_seconds, so that a
/// corrupt file on which the NetCDF or HDF5 library loops or crashes is an error rather
/// than a hang or a crash of the caller (such files were found by mutating a NetCDF-4 field).
/// A classic file's header is checked against the file's bytes before the library reads it.
///
/// @throws std::runtime_error "<path>: ..." naming what is wrong: the file cannot be opened
///         or is not NetCDF, a variable is missing, a variable has the wrong dimensions
///         (listing the ones found), an axis is not strictly increasing, a value is NaN or
///         a fill value (naming variable and index), the field is too large, the library
///         crashed or passed the CPU limit reading it.
GriddedWindField load_netcdf_wind_field(const std::string& path,
                                        std::size_t max_bytes = std::size_t{4} << 30,
                                        double cpu_seconds = 120);

/// load_netcdf_wind_field() in this process, without the child (the fuzz target's way in:
/// libFuzzer sees the coverage of its own process only).
GriddedWindField load_netcdf_wind_field_in_process(const std::string& path, std::size_t max_bytes);

}  // namespace skyobs::sim
