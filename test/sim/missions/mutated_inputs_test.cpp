// SPDX-License-Identifier: MIT
// Mutated inputs: seeded mutations of every shipped mission file, of a wind-field file and
// of an error-model graph (lines deleted, duplicated, swapped, re-indented, truncated; a
// number replaced by an extreme or a word; a key misspelt; a byte flipped), and of a wind
// field in both NetCDF formats (bytes replaced, a header count made extreme, bytes zeroed,
// the file truncated). Each mutant is
// read by the loader users run; it either loads or is refused with an error naming its
// file, never a crash, a hang, another exception or an error that does not say where.
// SKYOBS_MUTATIONS per file (default 100; `make test-campaign` runs 1000).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skyobs/error_model/edge_features.hpp"
#include "skyobs/error_model/model_io.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/sim/missions/cloud_mission.hpp"
#include "skyobs/sim/missions/crop_mission_file.hpp"
#include "skyobs/sim/wind/cumulus_wind_field.hpp"
#include "skyobs/sim/wind/gridded_wind_field.hpp"
#include "skyobs/sim/wind/netcdf_export.hpp"
#include "skyobs/sim/wind/wind_field_loader.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// One seeded mutation of `text`.
std::string mutate(const std::string& text, std::mt19937_64& rng) {
  auto pick = [&rng](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng() % n); };
  std::vector<std::string> lines = split_lines(text);
  if (lines.empty()) return text;
  const std::size_t k = pick(lines.size());
  static const char* kValues[] = {"-1", "0",  "1e308",      "-1e308", ".nan",   ".inf", "abc",
                                  "[]", "{}", "2147483648", "-0.0",   "1e-320", "\"\"", "~"};
  switch (pick(9)) {
    case 0:  // delete a line
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(k));
      break;
    case 1:  // duplicate a line (a duplicate key)
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(k), lines[k]);
      break;
    case 2:  // swap two lines
      std::swap(lines[k], lines[pick(lines.size())]);
      break;
    case 3: {  // re-indent: up to two leading spaces off, and maybe two on
      const std::string indent = pick(2) ? "  " : "";
      const std::size_t lead = lines[k].find_first_not_of(' ');
      lines[k] =
          indent + lines[k].substr(lead == std::string::npos ? 0 : std::min<std::size_t>(2, lead));
      break;
    }
    case 4: {  // a value replaced
      const std::size_t colon = lines[k].find(':');
      if (colon != std::string::npos)
        lines[k] = lines[k].substr(0, colon + 1) + " " + kValues[pick(std::size(kValues))];
      break;
    }
    case 5: {  // a number in a flow list or anywhere replaced
      const std::size_t d = lines[k].find_first_of("0123456789");
      if (d != std::string::npos)
        lines[k] =
            lines[k].substr(0, d) + kValues[pick(std::size(kValues))] +
            lines[k].substr(lines[k].find_first_not_of("0123456789.eE-", d) == std::string::npos
                                ? lines[k].size()
                                : lines[k].find_first_not_of("0123456789.eE-", d));
      break;
    }
    case 6: {  // a key misspelt
      const std::size_t colon = lines[k].find(':');
      if (colon != std::string::npos && colon > 0) lines[k].insert(colon, "x");
      break;
    }
    case 7: {  // truncated
      std::string joined;
      for (const std::string& l : lines) joined += l + "\n";
      return joined.substr(0, pick(joined.size()));
    }
    default: {  // a byte flipped
      std::string joined;
      for (const std::string& l : lines) joined += l + "\n";
      joined[pick(joined.size())] ^= static_cast<char>(1u << pick(8));
      return joined;
    }
  }
  std::string joined;
  for (const std::string& l : lines) joined += l + "\n";
  return joined;
}

struct Outcomes {
  int loaded = 0, refused = 0;
  std::vector<std::string> other;  // what must not happen
};

// One seeded mutation of the bytes of a binary file: bytes replaced, a 4-byte big-endian
// count in its first kilobyte (where a NetCDF header is) set to an extreme, a run of bytes
// zeroed, or the file truncated.
std::string mutate_bytes(const std::string& bytes, std::mt19937_64& rng) {
  auto pick = [&rng](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng() % n); };
  std::string b = bytes;
  switch (pick(4)) {
    case 0:
      for (std::size_t k = 1 + pick(8); k > 0; --k)
        b[pick(b.size())] = static_cast<char>(pick(256));
      break;
    case 1: {
      static const std::uint32_t kCounts[] = {0, 1, 0x7fffffffu, 0xffffffffu, 0x10000u};
      const std::uint32_t c = kCounts[pick(std::size(kCounts))];
      const std::size_t at = pick(std::min<std::size_t>(b.size(), 1024) / 4) * 4;
      for (int i = 0; i < 4 && at + static_cast<std::size_t>(i) < b.size(); ++i)
        b[at + static_cast<std::size_t>(i)] = static_cast<char>(c >> (24 - 8 * i));
      break;
    }
    case 2: {
      const std::size_t at = pick(b.size());
      const std::size_t n = std::min(b.size() - at, 1 + pick(64));
      std::fill_n(b.begin() + static_cast<std::ptrdiff_t>(at), n, '\0');
      break;
    }
    default:
      b.resize(pick(b.size()));
  }
  return b;
}

// Each of n mutants of `original` (made by `mutator`) through `load`, written beside the
// original's name in `dir` (relative paths in it resolve as the original's do when `dir` is
// its folder).
template <class Load>
Outcomes campaign(const std::string& original, const fs::path& dir, const std::string& stem, int n,
                  std::uint64_t seed, Load load,
                  std::string (*mutator)(const std::string&, std::mt19937_64&) = mutate,
                  const std::string& extension = ".yaml") {
  Outcomes o;
  std::mt19937_64 rng(seed);
  for (int m = 0; m < n; ++m) {
    const std::string text = mutator(original, rng);
    const fs::path path = dir / (stem + "_mutant" + std::to_string(m) + extension);
    std::ofstream(path, std::ios::binary) << text;
    const std::size_t others = o.other.size();
    // A refusal is an invalid_argument or a runtime_error whose text names the file.
    auto refused = [&](const std::exception& e) {
      const std::string what = e.what();
      if (what.find(path.filename().string()) != std::string::npos)
        ++o.refused;
      else
        o.other.push_back(path.string() + ": error without the file: " + what);
    };
    try {
      load(path.string());
      ++o.loaded;
    } catch (const std::invalid_argument& e) {
      refused(e);
    } catch (const std::runtime_error& e) {
      refused(e);
    } catch (const std::exception& e) {
      o.other.push_back(path.string() + ": " + typeid(e).name() + ": " + e.what());
    }
    if (o.other.size() == others) fs::remove(path);  // keep the mutants that went wrong
  }
  return o;
}

int mutations() {
  const char* n = std::getenv("SKYOBS_MUTATIONS");
  return n ? std::atoi(n) : 100;
}

void report(const std::string& what, int n, const Outcomes& o) {
  std::printf("%-28s %5d mutants: %5d load, %5d refused naming the file, %zu other\n", what.c_str(),
              n, o.loaded, o.refused, o.other.size());
  for (const std::string& s : o.other) ADD_FAILURE() << s;
  EXPECT_EQ(o.loaded + o.refused, n);
}

const fs::path kLaunch = SKYOBS_LAUNCH_DIR;

TEST(MutatedInputsTest, ShippedMissionFilesLoadOrNameTheirFile) {
  const int n = mutations();
  const fs::path dir = fs::temp_directory_path() / "skyobs_mutated_inputs";
  fs::create_directories(dir);
  std::uint64_t seed = 1;
  for (const auto& e : fs::directory_iterator(kLaunch / "missions")) {
    if (e.path().extension() != ".yaml") continue;
    const std::string name = e.path().filename().string();
    const std::string text = slurp(e.path());
    const bool crop = name.rfind("crop_", 0) == 0;
    const Outcomes o = campaign(text, dir, e.path().stem().string(), n, seed++,
                                [crop, &e](const std::string& path) {
                                  if (crop) {
                                    (void)skyobs::mission::load_crop_mission_file(path);
                                  } else {
                                    // The file's NetCDF, if any, where the original finds it.
                                    const auto c = skyobs::mission::cloud_mission_config_from_yaml(
                                        slurp(path), path, e.path().parent_path().string());
                                    skyobs::mission::CloudMission mission(c);
                                  }
                                });
    report(name, n, o);
  }
}

TEST(MutatedInputsTest, WindFieldAndErrorModelGraphLoadOrNameTheirFile) {
  const int n = mutations();
  const fs::path dir = fs::temp_directory_path() / "skyobs_mutated_inputs";
  fs::create_directories(dir);
  const fs::path wind = fs::path(SKYOBS_SOURCE_DIR) / "sim/wind/config/cumulus_example.yaml";
  report("cumulus_example.yaml", n,
         campaign(slurp(wind), dir, "cumulus", n, 101,
                  [](const std::string& path) { (void)skyobs::sim::load_wind_field(path); }));
  // A wind field exported in both NetCDF formats (7 x 5 x 4 x 3 points of the cumulus).
  const skyobs::sim::CumulusWindField cumulus(skyobs::sim::CumulusConfig{});
  const skyobs::sim::GridAxes axes =
      skyobs::sim::parse_grid_spec("-300:300:100,-200:200:100,700:1000:100,0:60:30");
  for (const auto& [name, format] : {std::pair{"netcdf4", skyobs::sim::NetcdfFormat::kNetcdf4},
                                     std::pair{"classic", skyobs::sim::NetcdfFormat::kClassic}}) {
    const fs::path nc = dir / (std::string("field_") + name + ".nc");
    skyobs::sim::export_netcdf(cumulus, axes, nc.string(), "mutated", format);
    report(nc.filename().string(), n,
           campaign(
               slurp(nc), dir, nc.stem().string(), n,
               format == skyobs::sim::NetcdfFormat::kClassic ? 303 : 304,
               [](const std::string& path) {
                 // 2 s of CPU for the reading child: the field reads in milliseconds.
                 const skyobs::sim::GriddedWindField f =
                     skyobs::sim::load_netcdf_wind_field(path, std::size_t{1} << 30, 2.0);
                 const skyobs::sim::GridAxes& a = f.axes();
                 (void)f.wind(Eigen::Vector3d(a.x.front(), a.y.back(), a.z.front()), a.time.back());
               },
               mutate_bytes, ".nc"));
  }
  namespace em = skyobs::error_model;
  // A small graph of the error model's synthetic ones (three keyframes).
  em::SyntheticGraphConfig small;
  small.min_keyframes = small.max_keyframes = small.keyframes_per_leg = 3;
  const em::GraphSample sample = em::make_synthetic_graph(small, 1).sample;
  const fs::path graph = dir / "graph.json";
  em::write_graph(graph.string(), sample, "mutated");
  report("graph.json", n, campaign(slurp(graph), dir, "graph", n, 202, [](const std::string& path) {
           const em::NamedSample s = em::read_graph(path);
           em::validate(s.sample, em::EdgeFeatures::kSize);
         }));
}

}  // namespace
