// SPDX-License-Identifier: MIT
#include "skyobs/sim/wind/netcdf_export.hpp"

#include <netcdf.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <fmt/format.h>

namespace skyobs::sim {
namespace {

constexpr std::size_t kMaxGridPoints = 100'000'000;  // [-] refuse grids beyond this

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(sep, start);
    parts.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

double parse_number(const std::string& text, const std::string& where) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
    throw std::invalid_argument(fmt::format("{}: '{}' is not a finite number", where, text));
  }
  return value;
}

std::vector<double> parse_axis(const std::string& part, const char* name) {
  const std::string where = fmt::format("grid axis {} '{}'", name, part);
  const std::vector<std::string> fields = split(part, ':');
  if (fields.size() != 3) {
    throw std::invalid_argument(fmt::format("{}: expected START:END:STEP", where));
  }
  const double start = parse_number(fields[0], where);
  const double end = parse_number(fields[1], where);
  const double step = parse_number(fields[2], where);
  if (!(step > 0.0)) throw std::invalid_argument(fmt::format("{}: STEP must be > 0", where));
  if (!(end > start)) {
    throw std::invalid_argument(fmt::format("{}: END must be greater than START", where));
  }
  const double steps = (end - start) / step;
  if (steps + 1.0 > static_cast<double>(kMaxGridPoints)) {
    throw std::invalid_argument(fmt::format("{}: too many points", where));
  }
  const auto n = static_cast<std::size_t>(std::floor(steps + 1e-9)) + 1;
  if (n < 2) {
    throw std::invalid_argument(fmt::format(
        "{}: STEP {} > END - START {}: at least 2 points are needed", where, step, end - start));
  }
  std::vector<double> axis(n);
  for (std::size_t i = 0; i < n; ++i) axis[i] = start + static_cast<double>(i) * step;
  return axis;
}

class NcWriter {
 public:
  NcWriter(const std::string& path, NetcdfFormat format) : path_(path) {
    const int mode = format == NetcdfFormat::kClassic ? NC_64BIT_OFFSET : NC_NETCDF4;
    check(nc_create(path.c_str(), mode | NC_CLOBBER, &id_), "cannot create");
  }
  ~NcWriter() {
    if (open_) nc_close(id_);
  }
  NcWriter(const NcWriter&) = delete;
  NcWriter& operator=(const NcWriter&) = delete;

  int id() const { return id_; }
  void check(int status, const std::string& doing) const {
    if (status != NC_NOERR) {
      throw std::runtime_error(fmt::format("{}: {}: {}", path_, doing, nc_strerror(status)));
    }
  }
  void text_attribute(int var, const char* name, const std::string& value) {
    check(nc_put_att_text(id_, var, name, value.size(), value.c_str()),
          fmt::format("writing attribute {}", name));
  }
  void close() {
    open_ = false;
    check(nc_close(id_), "closing");
  }

 private:
  std::string path_;
  int id_ = -1;
  bool open_ = true;
};

}  // namespace

GridAxes parse_grid_spec(const std::string& spec) {
  const std::vector<std::string> parts = split(spec, ',');
  if (parts.size() != 4) {
    throw std::invalid_argument(
        fmt::format("grid '{}': expected 4 axes X0:X1:DX,Y0:Y1:DY,Z0:Z1:DZ,T0:T1:DT, got {}", spec,
                    parts.size()));
  }
  GridAxes axes;
  axes.x = parse_axis(parts[0], "x");
  axes.y = parse_axis(parts[1], "y");
  axes.z = parse_axis(parts[2], "z");
  axes.time = parse_axis(parts[3], "t");
  if (axes.size() > kMaxGridPoints) {
    throw std::invalid_argument(fmt::format("grid '{}': {} points, more than the limit of {}", spec,
                                            axes.size(), kMaxGridPoints));
  }
  return axes;
}

namespace {

void write_netcdf(const WindField& field, const GridAxes& axes, const std::string& path,
                  const std::string& description, NetcdfFormat format) {
  NcWriter nc(path, format);
  const std::array<std::pair<const char*, const std::vector<double>*>, 4> coords{
      {{"time", &axes.time}, {"z", &axes.z}, {"y", &axes.y}, {"x", &axes.x}}};
  const std::array<const char*, 4> units{"s", "m", "m", "m"};
  const std::array<const char*, 4> long_names{"simulation time", "height (up)", "northing (ENU y)",
                                              "easting (ENU x)"};
  std::array<int, 4> dims{};
  std::array<int, 4> coord_vars{};
  for (std::size_t d = 0; d < 4; ++d) {
    nc.check(nc_def_dim(nc.id(), coords[d].first, coords[d].second->size(), &dims[d]),
             fmt::format("defining dimension {}", coords[d].first));
    nc.check(nc_def_var(nc.id(), coords[d].first, NC_DOUBLE, 1, &dims[d], &coord_vars[d]),
             fmt::format("defining variable {}", coords[d].first));
    nc.text_attribute(coord_vars[d], "units", units[d]);
    nc.text_attribute(coord_vars[d], "long_name", long_names[d]);
  }
  const std::array<const char*, 3> names{"u", "v", "w"};
  const std::array<const char*, 3> wind_names{"eastward wind", "northward wind", "upward wind"};
  std::array<int, 3> vars{};
  for (std::size_t c = 0; c < 3; ++c) {
    nc.check(nc_def_var(nc.id(), names[c], NC_DOUBLE, 4, dims.data(), &vars[c]),
             fmt::format("defining variable {}", names[c]));
    // One chunk per (time, z) slab: reads of a slice touch few chunks (NetCDF-4 only; the
    // classic formats store each variable contiguously).
    const std::array<std::size_t, 4> chunk{1, 1, axes.y.size(), axes.x.size()};
    if (format == NetcdfFormat::kNetcdf4) {
      nc.check(nc_def_var_chunking(nc.id(), vars[c], NC_CHUNKED, chunk.data()),
               fmt::format("chunking variable {}", names[c]));
    }
    nc.text_attribute(vars[c], "units", "m/s");
    nc.text_attribute(vars[c], "long_name", wind_names[c]);
  }
  nc.text_attribute(NC_GLOBAL, "Conventions", "skyobs wind field: ENU, (time, z, y, x)");
  nc.text_attribute(NC_GLOBAL, "skyobs_source", description);
  nc.check(nc_enddef(nc.id()), "ending definitions");
  for (std::size_t d = 0; d < 4; ++d) {
    nc.check(nc_put_var_double(nc.id(), coord_vars[d], coords[d].second->data()),
             fmt::format("writing {}", coords[d].first));
  }

  const std::size_t slice = axes.z.size() * axes.y.size() * axes.x.size();
  std::array<std::vector<double>, 3> values;
  for (auto& v : values) v.resize(slice);
  for (std::size_t it = 0; it < axes.time.size(); ++it) {
    std::size_t flat = 0;
    for (const double z : axes.z) {
      for (const double y : axes.y) {
        for (const double x : axes.x) {
          const Eigen::Vector3d wind = field.wind(Eigen::Vector3d(x, y, z), axes.time[it]);
          for (std::size_t c = 0; c < 3; ++c) values[c][flat] = wind[static_cast<int>(c)];
          ++flat;
        }
      }
    }
    const std::array<std::size_t, 4> start{it, 0, 0, 0};
    const std::array<std::size_t, 4> count{1, axes.z.size(), axes.y.size(), axes.x.size()};
    for (std::size_t c = 0; c < 3; ++c) {
      nc.check(nc_put_vara_double(nc.id(), vars[c], start.data(), count.data(), values[c].data()),
               fmt::format("writing {} at time index {}", names[c], it));
    }
  }
  nc.close();
}

}  // namespace

void export_netcdf(const WindField& field, const GridAxes& axes, const std::string& path,
                   const std::string& description, NetcdfFormat format) {
  try {
    write_netcdf(field, axes, path, description, format);
  } catch (...) {
    std::remove(path.c_str());  // no half-written field left behind
    throw;
  }
}

}  // namespace skyobs::sim
