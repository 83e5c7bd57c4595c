// SPDX-License-Identifier: MIT
// `skyobs windfield`: write the analytic cumulus on a grid as NetCDF, or sample any wind
// field (analytic or NetCDF) at points read from CSV.
//
//   skyobs windfield export --config FILE.yaml --out FIELD.nc --grid
//   X0:X1:DX,Y0:Y1:DY,Z0:Z1:DZ,T0:T1:DT [--format netcdf4|classic]
//   skyobs windfield sample (--field FIELD.nc | --config
//   FILE.yaml) --points POINTS.csv
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "skyobs/sim/wind/cumulus_wind_field.hpp"
#include "skyobs/sim/wind/gridded_wind_field.hpp"
#include "skyobs/sim/wind/netcdf_export.hpp"
#include "skyobs/sim/wind/wind_field_loader.hpp"

namespace {

using skyobs::sim::SpaceTimePoint;

std::string trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

double parse_cell(const std::string& cell, const std::string& where) {
  const std::string text = trim(cell);
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size()) {
    throw std::invalid_argument(fmt::format("{}: '{}' is not a number", where, text));
  }
  return value;
}

// CSV x,y,z,t: an optional header line "x,y,z,t", blank lines and '#' comments skipped.
std::vector<SpaceTimePoint> read_points(std::istream& in, const std::string& name) {
  std::vector<SpaceTimePoint> points;
  std::string line;
  int line_number = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(text);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
    if (first && cells == std::vector<std::string>{"x", "y", "z", "t"}) {
      first = false;
      continue;
    }
    first = false;
    const std::string where = fmt::format("{}:{}", name, line_number);
    if (cells.size() != 4) {
      throw std::invalid_argument(
          fmt::format("{}: expected 4 values x,y,z,t, got {}", where, cells.size()));
    }
    SpaceTimePoint p;
    for (int i = 0; i < 4; ++i) p[i] = parse_cell(cells[static_cast<std::size_t>(i)], where);
    points.push_back(p);
  }
  return points;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run_export(const std::string& config, const std::string& out, const std::string& grid,
               skyobs::sim::NetcdfFormat format) {
  const skyobs::sim::GridAxes axes = skyobs::sim::parse_grid_spec(grid);
  const std::unique_ptr<skyobs::sim::WindField> field = skyobs::sim::load_wind_field(config);
  std::string description =
      fmt::format("skyobs windfield export --config {} --grid {}\n", config, grid);
  if (const auto* cumulus = dynamic_cast<const skyobs::sim::CumulusWindField*>(field.get())) {
    description += skyobs::sim::to_yaml(cumulus->config());
  } else {
    description += read_text(config);
  }
  skyobs::sim::export_netcdf(*field, axes, out, description, format);
  std::cerr << fmt::format("wrote {}: {} x {} x {} x {} (x, y, z, time) points\n", out,
                           axes.x.size(), axes.y.size(), axes.z.size(), axes.time.size());
  return 0;
}

int run_sample(const std::string& field_path, const std::string& config,
               const std::string& points_path) {
  std::unique_ptr<skyobs::sim::WindField> field;
  if (!field_path.empty()) {
    field = std::make_unique<skyobs::sim::GriddedWindField>(
        skyobs::sim::load_netcdf_wind_field(field_path));
  } else {
    field = skyobs::sim::load_wind_field(config);
  }
  std::vector<SpaceTimePoint> points;
  if (points_path == "-") {
    points = read_points(std::cin, "<stdin>");
  } else {
    std::ifstream in(points_path);
    if (!in) throw std::invalid_argument(fmt::format("{}: cannot read the file", points_path));
    points = read_points(in, points_path);
  }
  std::string out = "x,y,z,t,u,v,w\n";
  for (const SpaceTimePoint& p : points) {
    const Eigen::Vector3d w = field->wind(p.head<3>(), p[3]);
    out += fmt::format("{},{},{},{},{},{},{}\n", p[0], p[1], p[2], p[3], w[0], w[1], w[2]);
  }
  std::cout << out;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skyobs windfield: the true wind of the cloud mission (analytic cumulus or NetCDF)"};
  app.require_subcommand(1);

  std::string config, out, grid, field, points;
  CLI::App* exp =
      app.add_subcommand("export", "write the wind field of a config on a grid, as NetCDF");
  exp->add_option("--config", config,
                  "wind-field file: its one key wind_field: (sim/wind/config/cumulus_example.yaml)")
      ->required();
  exp->add_option("--out", out, "NetCDF file to write")->required();
  exp->add_option("--grid", grid, "X0:X1:DX,Y0:Y1:DY,Z0:Z1:DZ,T0:T1:DT  [m, m, m, s]")->required();
  std::string format = "netcdf4";
  exp->add_option("--format", format, "netcdf4 (HDF5, the default) or classic (64-bit offsets)")
      ->check(CLI::IsMember({"netcdf4", "classic"}));

  CLI::App* sample =
      app.add_subcommand("sample", "print CSV x,y,z,t,u,v,w for the points of a CSV x,y,z,t file");
  CLI::Option* field_opt = sample->add_option("--field", field, "NetCDF wind field");
  CLI::Option* config_opt = sample->add_option(
      "--config", config,
      "wind-field file: its one key wind_field: (sim/wind/config/cumulus_example.yaml)");
  field_opt->excludes(config_opt);
  sample->add_option("--points", points, "CSV x,y,z,t (header optional; - for stdin)")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (app.got_subcommand(exp)) {
      return run_export(config, out, grid,
                        format == "classic" ? skyobs::sim::NetcdfFormat::kClassic
                                            : skyobs::sim::NetcdfFormat::kNetcdf4);
    }
    if (field.empty() && config.empty()) {
      throw std::invalid_argument("sample: give --field FIELD.nc or --config FILE.yaml");
    }
    return run_sample(field, config, points);
  } catch (const std::exception& e) {
    std::cerr << "skyobs windfield: error: " << e.what() << "\n";
    return 1;
  }
}
