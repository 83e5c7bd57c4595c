// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/gridded_wind_field.hpp"

#include <netcdf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "child_process.hpp"
#include "netcdf_classic_header.hpp"

namespace skyobs::sim {
namespace {

constexpr std::array<const char*, 4> kAxisNames{"time", "z", "y", "x"};  // NetCDF dim order

void check_axis(const std::string& source, const char* name, const std::vector<double>& a) {
  if (a.size() < 2) {
    throw std::invalid_argument(
        fmt::format("{}: axis '{}' has {} point(s), expected at least 2", source, name, a.size()));
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i])) {
      throw std::invalid_argument(
          fmt::format("{}: axis '{}' value [{}] = {} is not finite", source, name, i, a[i]));
    }
    if (i > 0 && !(a[i] > a[i - 1])) {
      throw std::invalid_argument(
          fmt::format("{}: axis '{}' is not strictly increasing: [{}] = {} after [{}] = {}", source,
                      name, i, a[i], i - 1, a[i - 1]));
    }
  }
}

// Cell index i (a[i] <= value <= a[i + 1]) and the weight of a[i + 1], for value in range.
struct Bracket {
  std::size_t i;
  double frac;
};

Bracket bracket(const std::vector<double>& a, double value) {
  // First element > value, then step back to the cell's lower corner; the last point
  // belongs to the last cell.
  auto it = std::upper_bound(a.begin(), a.end(), value);
  std::size_t i = static_cast<std::size_t>(it - a.begin());
  i = std::min(std::max<std::size_t>(i, 1), a.size() - 1) - 1;
  return {i, (value - a[i]) / (a[i + 1] - a[i])};
}

// ---- NetCDF reading ----

// Every read is bounded by the caller's memory limit before anything is allocated for it.
// A classic file's header is checked against its bytes before libnetcdf reads it
// (netcdf_classic_header.hpp), and libnetcdf refuses at open a classic header whose
// variables do not fit in the file (a forged dimension length); NetCDF-4 data may be
// compressed, so there the memory limit alone bounds what a dimension length can cost.
class NcFile {
 public:
  NcFile(const std::string& path, std::size_t max_bytes) : path_(path), max_bytes_(max_bytes) {
    if (const std::string error = classic_header_error(path); !error.empty()) {
      throw std::runtime_error(fmt::format("{}: cannot open as NetCDF: {}", path, error));
    }
    const int status = nc_open(path.c_str(), NC_NOWRITE, &id_);
    if (status != NC_NOERR) {
      throw std::runtime_error(
          fmt::format("{}: cannot open as NetCDF: {}", path, nc_strerror(status)));
    }
  }
  ~NcFile() { nc_close(id_); }
  NcFile(const NcFile&) = delete;
  NcFile& operator=(const NcFile&) = delete;

  int id() const { return id_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(fmt::format("{}: {}", path_, what));
  }
  void check(int status, const std::string& doing) const {
    if (status != NC_NOERR) fail(fmt::format("{}: {}", doing, nc_strerror(status)));
  }

  int variable(const char* name) const {
    int var = -1;
    if (nc_inq_varid(id_, name, &var) != NC_NOERR) {
      fail(fmt::format("missing variable '{}'", name));
    }
    return var;
  }

  // The names of the dimensions of a variable, in order.
  std::vector<std::string> dims(int var) const {
    int ndims = 0;
    check(nc_inq_varndims(id_, var, &ndims), "reading dimensions");
    std::vector<int> ids(static_cast<std::size_t>(ndims));
    check(nc_inq_vardimid(id_, var, ids.data()), "reading dimensions");
    std::vector<std::string> names;
    for (const int d : ids) {
      char name[NC_MAX_NAME + 1] = {};
      check(nc_inq_dimname(id_, d, name), "reading dimension names");
      names.emplace_back(name);
    }
    return names;
  }

  // Type check: numeric only (char and string cannot be wind).
  void check_numeric(int var, const char* name) const {
    nc_type type = NC_NAT;
    check(nc_inq_vartype(id_, var, &type), fmt::format("reading type of '{}'", name));
    if (type == NC_CHAR || type == NC_STRING || type >= NC_FIRSTUSERTYPEID) {
      fail(fmt::format("variable '{}' is not numeric", name));
    }
  }

  // The fill value of a variable: its _FillValue attribute, else NetCDF's default for its
  // type (what nc_get_var returns for data never written).
  double fill_value(int var) const {
    double fill = 0.0;
    if (nc_get_att_double(id_, var, "_FillValue", &fill) == NC_NOERR) return fill;
    nc_type type = NC_NAT;
    check(nc_inq_vartype(id_, var, &type), "reading type");
    switch (type) {
      case NC_FLOAT:
        return NC_FILL_FLOAT;
      case NC_DOUBLE:
        return NC_FILL_DOUBLE;
      case NC_BYTE:
        return NC_FILL_BYTE;
      case NC_SHORT:
        return NC_FILL_SHORT;
      case NC_INT:
        return NC_FILL_INT;
      case NC_UBYTE:
        return NC_FILL_UBYTE;
      case NC_USHORT:
        return NC_FILL_USHORT;
      case NC_UINT:
        return NC_FILL_UINT;
      default:
        return std::nan("");  // 64-bit ints: no exact double; NaN matches nothing
    }
  }

  // Refuses `count` values of variable `name` that the memory limit cannot hold.
  void check_fits(const char* name, std::size_t count) const {
    if (count > max_bytes_ / sizeof(double)) {
      fail(fmt::format("variable '{}' has {} values, more than the memory limit of {} bytes holds",
                       name, count, max_bytes_));
    }
  }

  std::vector<double> read_axis(const char* name) const {
    const int var = variable(name);
    check_numeric(var, name);
    const std::vector<std::string> d = dims(var);
    if (d.size() != 1 || d[0] != name) {
      fail(fmt::format("coordinate variable '{}' has dimensions ({}), expected ({})", name,
                       fmt::join(d, ", "), name));
    }
    int dim = -1;
    check(nc_inq_dimid(id_, name, &dim), fmt::format("reading dimension '{}'", name));
    std::size_t len = 0;
    check(nc_inq_dimlen(id_, dim, &len), fmt::format("reading length of '{}'", name));
    check_fits(name, len);
    std::vector<double> a(len);
    if (len > 0) check(nc_get_var_double(id_, var, a.data()), fmt::format("reading '{}'", name));
    return a;
  }

  std::vector<double> read_values(const char* name, std::size_t expected_size) const {
    const int var = variable(name);
    check_numeric(var, name);
    const std::vector<std::string> d = dims(var);
    if (d.size() != 4 || d[0] != kAxisNames[0] || d[1] != kAxisNames[1] || d[2] != kAxisNames[2] ||
        d[3] != kAxisNames[3]) {
      fail(fmt::format("variable '{}' has dimensions ({}), expected (time, z, y, x)", name,
                       fmt::join(d, ", ")));
    }
    check_fits(name, expected_size);
    std::vector<double> values(expected_size);
    check(nc_get_var_double(id_, var, values.data()), fmt::format("reading '{}'", name));
    const double fill = fill_value(var);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (values[i] == fill) {
        fail(fmt::format("variable '{}' has the fill value {} (missing data) at flat index {}",
                         name, fill, i));
      }
    }
    return values;
  }

 private:
  std::string path_;
  std::size_t max_bytes_;
  int id_ = -1;
};

// "(time, z, y, x) = (it, iz, iy, ix)" of a flat index.
std::string grid_index(const GridAxes& a, std::size_t flat) {
  const std::size_t ix = flat % a.x.size();
  flat /= a.x.size();
  const std::size_t iy = flat % a.y.size();
  flat /= a.y.size();
  const std::size_t iz = flat % a.z.size();
  const std::size_t it = flat / a.z.size();
  return fmt::format("(time, z, y, x) index ({}, {}, {}, {}) = ({} s, {} m, {} m, {} m)", it, iz,
                     iy, ix, a.time[it], a.z[iz], a.y[iy], a.x[ix]);
}

}  // namespace

GriddedWindField::GriddedWindField(std::string source, GridAxes axes, std::vector<double> u,
                                   std::vector<double> v, std::vector<double> w)
    : source_(std::move(source)),
      axes_(std::move(axes)),
      u_(std::move(u)),
      v_(std::move(v)),
      w_(std::move(w)) {
  check_axis(source_, "x", axes_.x);
  check_axis(source_, "y", axes_.y);
  check_axis(source_, "z", axes_.z);
  check_axis(source_, "time", axes_.time);
  const std::size_t n = axes_.size();
  const std::array<std::pair<const char*, const std::vector<double>*>, 3> vars{
      {{"u", &u_}, {"v", &v_}, {"w", &w_}}};
  for (const auto& [name, values] : vars) {
    if (values->size() != n) {
      throw std::invalid_argument(
          fmt::format("{}: variable '{}' has {} values, expected {} (time {} x z {} x y {} x x {})",
                      source_, name, values->size(), n, axes_.time.size(), axes_.z.size(),
                      axes_.y.size(), axes_.x.size()));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite((*values)[i])) {
        throw std::invalid_argument(fmt::format("{}: variable '{}' is {} at {}", source_, name,
                                                (*values)[i], grid_index(axes_, i)));
      }
    }
  }
}

bool GriddedWindField::contains(const Eigen::Vector3d& p_W, double t) const {
  auto in = [](const std::vector<double>& a, double value) {
    return value >= a.front() && value <= a.back();
  };
  return in(axes_.x, p_W.x()) && in(axes_.y, p_W.y()) && in(axes_.z, p_W.z()) && in(axes_.time, t);
}

Eigen::Vector3d GriddedWindField::wind(const Eigen::Vector3d& p_W, double t) const {
  const std::array<std::pair<const char*, double>, 4> coords{
      {{"x", p_W.x()}, {"y", p_W.y()}, {"z", p_W.z()}, {"time", t}}};
  const std::array<const std::vector<double>*, 4> axis{&axes_.x, &axes_.y, &axes_.z, &axes_.time};
  std::array<Bracket, 4> b{};
  for (std::size_t d = 0; d < 4; ++d) {
    const auto& [name, value] = coords[d];
    const std::vector<double>& a = *axis[d];
    if (!(value >= a.front() && value <= a.back())) {  // NaN is out too
      const char* unit = d == 3 ? "s" : "m";
      throw std::out_of_range(fmt::format(
          "{}: point (x, y, z, t) = ({}, {}, {}, {}) is outside the field: {} = {} {} is not in "
          "[{}, {}]",
          source_, p_W.x(), p_W.y(), p_W.z(), t, name, value, unit, a.front(), a.back()));
    }
    b[d] = bracket(a, value);
  }
  const std::size_t nx = axes_.x.size();
  const std::size_t ny = axes_.y.size();
  const std::size_t nz = axes_.z.size();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int corner = 0; corner < 16; ++corner) {
    double weight = 1.0;
    std::array<std::size_t, 4> idx{};
    for (std::size_t d = 0; d < 4; ++d) {
      const bool upper = (corner >> d) & 1;
      idx[d] = b[d].i + (upper ? 1 : 0);
      weight *= upper ? b[d].frac : 1.0 - b[d].frac;
    }
    if (weight == 0.0) continue;  // also keeps exact grid values exact
    const std::size_t flat = ((idx[3] * nz + idx[2]) * ny + idx[1]) * nx + idx[0];
    sum += weight * Eigen::Vector3d(u_[flat], v_[flat], w_[flat]);
  }
  return sum;
}

GriddedWindField load_netcdf_wind_field_in_process(const std::string& path, std::size_t max_bytes) {
  NcFile file(path, max_bytes);
  GridAxes axes;
  axes.x = file.read_axis("x");
  axes.y = file.read_axis("y");
  axes.z = file.read_axis("z");
  axes.time = file.read_axis("time");
  // Axis checks first: a clear message for a bad axis beats a size error on u.
  try {
    check_axis(path, "x", axes.x);
    check_axis(path, "y", axes.y);
    check_axis(path, "z", axes.z);
    check_axis(path, "time", axes.time);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  const std::size_t n = axes.size();
  if (n > max_bytes / (3 * sizeof(double))) {
    file.fail(fmt::format(
        "field of {} grid points needs {} MiB in memory, more than the limit of {} MiB; crop it", n,
        3 * sizeof(double) * n >> 20, max_bytes >> 20));
  }
  std::vector<double> u = file.read_values("u", n);
  std::vector<double> v = file.read_values("v", n);
  std::vector<double> w = file.read_values("w", n);
  try {
    return GriddedWindField(path, std::move(axes), std::move(u), std::move(v), std::move(w));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

namespace {

// The field between the reading child and its parent: the four axis lengths, then the axes
// and u, v, w as doubles in host order (the same machine writes and reads them).
std::string serialize(const GriddedWindField& f) {
  const GridAxes& a = f.axes();
  std::string out;
  auto put = [&out](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  for (const std::vector<double>* axis : {&a.x, &a.y, &a.z, &a.time}) {
    const std::uint64_t n = axis->size();
    put(&n, sizeof n);
  }
  for (const std::vector<double>* v : {&a.x, &a.y, &a.z, &a.time, &f.u(), &f.v(), &f.w()})
    put(v->data(), v->size() * sizeof(double));
  return out;
}

GriddedWindField deserialize(const std::string& path, const std::string& bytes) {
  std::size_t at = 0;
  auto take = [&](void* p, std::size_t n) {
    if (bytes.size() - at < n)
      throw std::runtime_error(path + ": the reading process's answer is cut short");
    std::memcpy(p, bytes.data() + at, n);
    at += n;
  };
  std::array<std::uint64_t, 4> len{};
  for (std::uint64_t& n : len) take(&n, sizeof n);
  // The lengths must account for the doubles that follow (checked without overflow).
  const std::uint64_t left = (bytes.size() - at) / sizeof(double);
  std::uint64_t points = 1, axes_total = 0;
  for (const std::uint64_t n : len) {
    if (n == 0 || n > left || points > left / n)
      throw std::runtime_error(path + ": the reading process's answer does not add up");
    points *= n;
    axes_total += n;
  }
  if (points > (left - std::min(left, axes_total)) / 3)
    throw std::runtime_error(path + ": the reading process's answer does not add up");
  auto doubles = [&](std::uint64_t n) {
    std::vector<double> v(static_cast<std::size_t>(n));
    take(v.data(), v.size() * sizeof(double));
    return v;
  };
  GridAxes axes;
  axes.x = doubles(len[0]);
  axes.y = doubles(len[1]);
  axes.z = doubles(len[2]);
  axes.time = doubles(len[3]);
  const std::uint64_t n = len[0] * len[1] * len[2] * len[3];
  std::vector<double> u = doubles(n), v = doubles(n), w = doubles(n);
  if (at != bytes.size())
    throw std::runtime_error(path + ": the reading process's answer does not add up");
  return GriddedWindField(path, std::move(axes), std::move(u), std::move(v), std::move(w));
}

}  // namespace

GriddedWindField load_netcdf_wind_field(const std::string& path, std::size_t max_bytes,
                                        double cpu_seconds) {
  const std::string bytes =
      run_in_child([&] { return serialize(load_netcdf_wind_field_in_process(path, max_bytes)); },
                   path + ": cannot read as NetCDF: the NetCDF library, reading it,", cpu_seconds,
                   2 * cpu_seconds + 30, max_bytes + 4 * sizeof(std::uint64_t));
  return deserialize(path, bytes);
}

}  // namespace skyobs::sim
