// SPDX-License-Identifier: MIT
// The crop mission's nodes for `skyobs node NAME --mission CROP.yaml` (which runs this
// executable, skyobs-node-crop, for a crop mission file): `camera` renders the flight's
// images, `slam` maps them and writes the mission's outputs, each in a process of its own
// over a transport of one node per process. They meet at the start barrier, which refuses a
// node of another mission file, options or build. The camera writes OUT/camera.json; the
// SLAM writes the outputs of `skyobs crop` to OUT and OUT/slam.json.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "crop_cli.hpp"
#include "dsaam/transport_cli.hpp"
#include "dsaam/transports.hpp"
#include "skyobs/sim/missions/crop_mission.hpp"
#include "skyobs/util/atomic_file.hpp"
#include "skyobs/util/build_info.hpp"
#include "skyobs/util/process.hpp"

namespace fs = std::filesystem;
using namespace skyobs;  // NOLINT: a tool's main

namespace {

int node_main(int argc, char** argv) {
  std::string node, config, out = "out/nodes", transport;
  double start_timeout_s = 30.0;
  mission::CropRunFlags run;
  const dsaam::TransportRegistry& registry = dsaam::transports();
  const std::vector<std::string> names =
      registry.names([](const dsaam::TransportEntry& e) { return e.per_process(); });
  if (names.empty())
    throw std::runtime_error("this build has no transport of one node per process");
  transport = names.front();
  std::vector<std::unique_ptr<dsaam::TransportConfig>> configs;
  CLI::App app{"skyobs node (crop mission): the camera or the SLAM in a process of its own"};
  app.add_option("name", node, "camera | slam")->required();
  app.add_option("--mission", config, "crop mission file (launch/missions/crop_*.yaml)")
      ->required();
  std::string choices;
  for (const std::string& n : names) choices += (choices.empty() ? "" : " | ") + n;
  app.add_option("--transport", transport, choices)
      ->check(dsaam::transport_names(names, "skyobs node runs over"))
      ->capture_default_str();
  // The run's own flags first: a transport's option of the same name (the fault injector's
  // --seed) gives way to the mission's.
  run.add_to(app);
  for (const std::string& n : names) {
    configs.push_back(registry.at(n).configure());
    for (const dsaam::TransportOption& opt : configs.back()->options())
      if (!app.get_option_no_throw(opt.flag)) dsaam::add_transport_option(app, opt);
  }
  app.add_option("--out", out, "camera: OUT/camera.json; slam: the mission's outputs")
      ->capture_default_str();
  app.add_option("--start-timeout", start_timeout_s, "[s] wait this long for the other node")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  mission::CropMissionOptions m;
  m.config_path = config;
  run.apply(&m);
  m.node = node;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == transport) m.transport = configs[i].get();
  m.validate();  // a node the mission has not is named before the file is flown
  m.peer.start_timeout_s = start_timeout_s;
  m.peer.peer_timeout_s = 30.0;  // a snapshot's Hessian baseline takes seconds
  m.peer.identity = mission::crop_run_identity(m);
  m.peer.identity.build = util::build_id();
  m.peer.identity.build_text = util::build_text();
  fs::create_directories(out);
  if (node == "slam") {
    m.out_dir = out;
    fs::remove_all(fs::path(out) / "snapshots");  // an earlier run's would read as this one's
  }
  const mission::CropRunResult result = mission::run_crop_mission(m);
  if (result.realtime.factor > 0) std::cerr << result.realtime.summary();
  nlohmann::json figures = result.timing;
  figures["node"] = node;
  figures["mission"] = config;
  figures["config_id"] = m.peer.identity.config;
  figures["build"] = m.peer.identity.build_text;
  if (node == "slam") {
    mission::write_crop_outputs(out, result);
    std::cout << mission::crop_summary(result);
  }
  util::write_file_atomically(fs::path(out) / (node + ".json"), figures.dump(1) + "\n");
  std::cout << fmt::format("node {}: {} messages -> {}\n", node,
                           figures.value("images", figures.value("messages", 0)), out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("node", node_main, argc, argv, 1);
}
