// SPDX-License-Identifier: MIT
// Writes seed inputs of every fuzz target into DIR/<target>: valid encodings the fuzzers
// start from, so that they begin past the first checks. tools/run-fuzzers merges what the
// fuzzing finds into test/fuzz/corpus.        fuzz_seeds DIR
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dsaam/apps/wire_types.hpp"
#include "dsaam/envelope.hpp"
#include "skyobs/error_model/edge_features.hpp"
#include "skyobs/error_model/error_model.hpp"
#include "skyobs/error_model/model_io.hpp"
#include "skyobs/error_model/synthetic_graphs.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/msgs/decode.hpp"
#if SKYOBS_FUZZ_SEEDS_NETCDF  // a build with the simulation
#include "skyobs/sim/wind/gridded_wind_field.hpp"
#include "skyobs/sim/wind/netcdf_export.hpp"
#endif

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

void put(const fs::path& dir, const std::string& name, const Bytes& b) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

Bytes prefixed(std::uint8_t first, Bytes b) {
  b.insert(b.begin(), first);
  return b;
}

Bytes file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

skyobs::control_plan_t plan() {
  skyobs::control_plan_t p{};
  p.utime = 5;
  p.slice_duration_us = 1000000;
  p.airspeed = 15;
  p.num_slices = 2;
  p.turn_radius = {100, -100};
  p.p_in = {20, 30};
  return p;
}

template <class T>
Bytes envelope(const T& payload, dsaam::Time t) {
  dsaam::Message m;
  m.t = t;
  m.next = t + 1;
  m.seq = static_cast<std::uint64_t>(t);
  m.payload = std::make_shared<T>(payload);
  Bytes d;
  dsaam::encode_data(dsaam::codec_for<T>(), m, 11, 22, d);
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path out(argv[1]);
  // Envelopes: the first byte picks the codec (envelope_fuzz.cpp).
  dsaam::planet_vec2_t v{};
  v.utime = 3;
  v.x = 1.5;
  put(out / "fuzz_envelope", "planet", prefixed(1, envelope(v, 3)));
  put(out / "fuzz_envelope", "plan", prefixed(2, envelope(plan(), 4)));
  skyobs::gp_model_t g{};
  put(out / "fuzz_envelope", "model", prefixed(3, envelope(g, 5)));
  // Catalog encodings: the first byte picks the type (msgs_decode_fuzz.cpp: 4 is
  // control_plan_t, 2 aircraft_state_t, 16 wind_sample_t).
  put(out / "fuzz_msgs_decode", "plan", prefixed(4, skyobs::msgs::encode(plan())));
  put(out / "fuzz_msgs_decode", "state",
      prefixed(2, skyobs::msgs::encode(skyobs::aircraft_state_t{})));
  put(out / "fuzz_msgs_decode", "sample",
      prefixed(16, skyobs::msgs::encode(skyobs::wind_sample_t{})));
  skyobs::mission_status_t s{};
  s.message = "stale: firmware1";
  put(out / "fuzz_msgs_decode", "status", prefixed(15, skyobs::msgs::encode(s)));
  // udpm datagrams, [sender][length, 2 bytes][datagram] (udpm_fuzz.cpp): LC02 on a/x.
  Bytes d = {0, 0, 0, 'L', 'C', '0', '2', 0, 0, 0, 1, 'a', '/', 'x', 0, 1, 2, 3};
  d[2] = static_cast<std::uint8_t>(d.size() - 3);
  put(out / "fuzz_udpm", "short", d);
  Bytes f = {1, 0, 0, 'L', 'C', '0', '3', 0, 0,   0,   2,   0, 0, 0, 4,
             0, 0, 0, 0,   0,   0,   0,   2, 'a', '/', 'x', 0, 9, 9};
  f[2] = static_cast<std::uint8_t>(f.size() - 3);
  put(out / "fuzz_udpm", "fragment", f);
  // A flow log of three events.
  {
    const fs::path tmp = out / "flow.lcm.tmp";
    skyobs::mission::write_lcm_log(tmp.string(), {{4, "planner/plan0", 4, envelope(plan(), 4)},
                                                  {5, "a/x", 5, envelope(v, 5)},
                                                  {6, "mapper/gp_model", 6, envelope(g, 6)}});
    put(out / "fuzz_flow_log", "three", file_bytes(tmp));
    fs::remove(tmp);
  }
  // An error-model graph (first byte 0) and model (1).
  {
    namespace em = skyobs::error_model;
    // A small graph of the error model's synthetic ones (three keyframes).
    em::SyntheticGraphConfig small;
    small.min_keyframes = small.max_keyframes = small.keyframes_per_leg = 3;
    const em::GraphSample sample = em::make_synthetic_graph(small, 1).sample;
    const fs::path graph = out / "graph.json.tmp";
    em::write_graph(graph.string(), sample, "seed");
    put(out / "fuzz_error_model", "graph", prefixed(0, file_bytes(graph)));
    fs::remove(graph);
    em::ErrorModelConfig c;
    c.f_hidden = {4};
    c.g_hidden = {3};
    const fs::path model = out / "model.json.tmp";
    em::write_model(model.string(), em::ErrorModel(c));
    put(out / "fuzz_error_model", "model", prefixed(1, file_bytes(model)));
    fs::remove(model);
  }
#if SKYOBS_FUZZ_SEEDS_NETCDF
  // A small wind field (3 x 2 x 2 x 2 points) in both NetCDF formats.
  {
    namespace sim = skyobs::sim;
    sim::GridAxes axes;
    axes.x = {-10.0, 0.0, 10.0};
    axes.y = {0.0, 5.0};
    axes.z = {800.0, 900.0};
    axes.time = {0.0, 60.0};
    std::vector<double> u(axes.size()), v(axes.size()), w(axes.size());
    for (std::size_t i = 0; i < u.size(); ++i) {
      u[i] = 0.5 * static_cast<double>(i);
      v[i] = -1.0;
      w[i] = static_cast<double>(i % 3);
    }
    const sim::GriddedWindField field("seed", axes, u, v, w);
    for (const auto& [name, format] : {std::pair{"netcdf4", sim::NetcdfFormat::kNetcdf4},
                                       std::pair{"classic", sim::NetcdfFormat::kClassic}}) {
      const fs::path nc = out / "field.nc.tmp";
      sim::export_netcdf(field, axes, nc.string(), "seed", format);
      put(out / "fuzz_netcdf", name, file_bytes(nc));
      fs::remove(nc);
    }
  }
#endif
  return 0;
}
