// SPDX-License-Identifier: MIT
// `skyobs node NAME --mission FILE.yaml`: one node of a mission in a process of its own, over
// a transport of one node per process. The node meets the mission's other nodes, wherever
// and however they were started, at the transport's start barrier, which refuses a node of
// another mission file or build, saying which differs. It writes the events of
// the flows it emits to OUT/NAME.lcm (the mission's log is the merge of every node's part,
// in the canonical order) and its figures to OUT/NAME.json. A crop mission's nodes (camera,
// slam) are those of skyobs-node-crop, which this command runs for a crop mission file.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dsaam/identity.hpp"
#include "dsaam/pacing.hpp"
#include "dsaam/transport_cli.hpp"
#include "dsaam/transports.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/sim/missions/cloud_mission.hpp"
#include "skyobs/sim/missions/cloud_run.hpp"
#include "skyobs/util/atomic_file.hpp"
#include "skyobs/util/build_info.hpp"
#include "skyobs/util/process.hpp"
#include "vehicle_link.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace skyobs::mission;

namespace {

struct Options {
  std::string node, mission, transport, out = "out/nodes";
  double start_timeout_s = 30.0;
  std::string realtime = "off";
  bool live = false;     // the vehicles only, against skyobs station --live
  std::string lcm_url;   // live: the URL of the run and of the vehicles' live link
  std::string link_key;  // live: sign and verify the live link
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Which mission a file describes: a crop mission maps an `area`, the cloud mission flies in
// a `wind_field`; the mission's own reader then checks every key.
enum class MissionKind { kCloud, kCrop };

MissionKind mission_kind(const std::string& text, const std::string& path) {
  YAML::Node top;
  try {
    top = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path + ": not YAML: " + e.what());
  }
  if (!top.IsMap()) throw std::invalid_argument(path + ": not a mission file (not a mapping)");
  return top["area"] ? MissionKind::kCrop : MissionKind::kCloud;
}

int run_cloud_node(const Options& o, const std::string& text,
                   const dsaam::TransportConfig& transport) {
  const fs::path path(o.mission);
  const std::string dir = path.has_parent_path() ? path.parent_path().string() : ".";
  const CloudMissionConfig config = cloud_mission_config_from_yaml(text, o.mission, dir);
  CloudMission mission(config);
  if (o.live) mission.fly_live();
  const std::vector<std::string> names = mission.node_names();
  if (std::find(names.begin(), names.end(), o.node) == names.end()) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument(fmt::format(
        "the cloud mission of {} has no node '{}'{}; its "
        "nodes: {}",
        o.mission, o.node,
        o.live ? " flying live (the live ground station is `skyobs station --live`)" : "", list));
  }
  // A live firmware's station is its link (plain LCM on the run's URL), not a DSAAM node.
  std::unique_ptr<skyobs::node::VehicleLink> link;
  if (o.live && o.node.rfind("firmware", 0) == 0) {
    const int uav = std::stoi(o.node.substr(8));
    std::optional<skyobs::link::LinkKey> key;
    if (!o.link_key.empty()) key = skyobs::link::load_link_key(o.link_key);
    link = std::make_unique<skyobs::node::VehicleLink>(uav, o.lcm_url, key);
    mission.set_firmware_link(uav, &link->firmware_link());
  }
  dsaam::PeerOptions timing;
  timing.start_timeout_s = o.start_timeout_s;
  // A plan can take a second or two on a loaded machine, and a node waits for the planner.
  timing.peer_timeout_s = 30.0;
  if (o.realtime != "off") timing.pacing.factor = dsaam::parse_pacing_factor(o.realtime);
  // The configuration in its canonical form: another layout or comments of the same mission
  // are the same run, another seed or fleet is not.
  timing.identity.config = dsaam::hash_name(to_yaml(config));
  timing.identity.build = skyobs::util::build_id();
  timing.identity.build_text = skyobs::util::build_text();
  fs::create_directories(o.out);
  // Streamed as it goes: a run that loses a node still leaves the log of what it flew.
  const CloudRunOutput out = run_cloud_node(mission, o.node, transport, timing, {},
                                            (fs::path(o.out) / (o.node + ".stream.lcm")).string());
  const std::string part = (fs::path(o.out) / (o.node + ".lcm")).string();
  write_lcm_log(part, out.log);
  json figures = {{"node", o.node},
                  {"mission", o.mission},
                  {"topology_id", dsaam::topology_id(cloud_topology(mission))},
                  {"config_id", timing.identity.config},
                  {"build", timing.identity.build_text},
                  {"wall_s", out.wall_s},
                  {"gp_fit_s", out.ground_station.gp_fit_s},
                  {"planning_s", out.ground_station.planning_s},
                  {"messages", out.messages}};
  if (out.timing.factor > 0) {
    figures["realtime"] = json::parse(out.timing.to_json());
    std::cerr << out.timing.summary();
  }
  skyobs::util::write_file_atomically(fs::path(o.out) / (o.node + ".json"), figures.dump(1) + "\n");
  std::cout << fmt::format("node {}: {} messages in {:.1f} s -> {}\n", o.node, out.messages,
                           out.wall_s, part);
  if (link) std::cout << link->summary() << "\n";
  return 0;
}

int node_main(int argc, char** argv) {
  Options o;
  const dsaam::TransportRegistry& registry = dsaam::transports();
  const auto per_process = [](const dsaam::TransportEntry& e) { return e.per_process(); };
  const std::vector<std::string> names = registry.names(per_process);
  if (names.empty())
    throw std::runtime_error("this build has no transport of one node per process");
  o.transport = names.front();
  std::vector<std::unique_ptr<dsaam::TransportConfig>> configs;
  CLI::App app{"skyobs node: one node of a mission in a process of its own"};
  app.add_option("name", o.node, "the node (e.g. flight0, firmware0, mapper, planner)")->required();
  app.add_option("--mission", o.mission, "mission file (launch/missions/*.yaml)")->required();
  std::string choices;
  for (const std::string& n : names) choices += (choices.empty() ? "" : " | ") + n;
  app.add_option("--transport", o.transport, choices)
      ->check(dsaam::transport_names(names, "skyobs node runs over"))
      ->capture_default_str();
  // Every transport's options; the chosen one's configuration runs the node.
  for (const std::string& n : names) {
    configs.push_back(registry.at(n).configure());
    for (const dsaam::TransportOption& opt : configs.back()->options()) {
      if (!app.get_option_no_throw(opt.flag)) dsaam::add_transport_option(app, opt);
    }
  }
  app.add_option("--realtime", o.realtime,
                 "pace at FACTOR x wall time (1: real time, 0.5: half speed), as every other "
                 "node of the run; off: as fast as possible")
      ->capture_default_str();
  app.add_flag("--live", o.live,
               "the mission's vehicles only (flight<i>, firmware<i>), at real time over LCM, "
               "against `skyobs station --live`: firmware<i> speaks plain LCM to it on the "
               "--lcm-url of the run");
  app.add_option("--link-key", o.link_key,
                 "--live: sign and verify the firmware's live link with this key");
  app.add_option("--out", o.out, "where the node writes NAME.lcm and NAME.json")
      ->capture_default_str();
  app.add_option("--start-timeout", o.start_timeout_s, "[s] wait this long for every peer")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  // SIGINT, SIGTERM (a launcher stopping the run): end at once, saying why.
  skyobs::util::stop_with_reason("node " + o.node, o.out);

  const dsaam::TransportConfig* transport = nullptr;
  if (o.live) {
    if (app.count("--transport") && o.transport != "lcm")
      throw std::invalid_argument("--live runs over LCM, not --transport " + o.transport);
    o.transport = "lcm";
    if (o.realtime != "off" && dsaam::parse_pacing_factor(o.realtime) != 1.0)
      throw std::invalid_argument("--live runs at real time: --realtime 1, not " + o.realtime);
    o.realtime = "1";
    const CLI::Option* url = app.get_option_no_throw("--lcm-url");
    if (!url || url->count() == 0)
      throw std::invalid_argument("--live needs --lcm-url, the URL the live station listens on");
    o.lcm_url = url->as<std::string>();
    if (!o.link_key.empty()) skyobs::link::load_link_key(o.link_key);  // named before the run
  } else if (!o.link_key.empty()) {
    throw std::invalid_argument("--link-key signs the live link: give --live too");
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == o.transport) transport = configs[i].get();
  }
  if (!transport) throw std::invalid_argument("this build has no transport " + o.transport);
  const std::string text = read_text(o.mission);
  return run_cloud_node(o, text, *transport);
}

// A crop mission's nodes (camera, slam) are skyobs-node-crop's, with the crop run's options;
// this executable keeps to the cloud mission, which does not link the SLAM.
int maybe_crop(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string path;
    if (a == "--mission" && i + 1 < argc)
      path = argv[i + 1];
    else if (a.rfind("--mission=", 0) == 0)
      path = a.substr(10);
    else
      continue;
    std::ifstream in(path);
    if (!in) break;  // node_main names the file
    std::ostringstream s;
    s << in.rdbuf();
    if (mission_kind(s.str(), path) != MissionKind::kCrop) break;
    const std::string exe = skyobs::util::self_dir() + "/skyobs-node-crop";
    std::vector<char*> args(argv, argv + argc);
    args[0] = const_cast<char*>(exe.c_str());
    args.push_back(nullptr);
    execv(exe.c_str(), args.data());
    throw std::runtime_error(exe + ": cannot run it (" + std::strerror(errno) +
                             "); build it with the crop mission (skyobs-node-crop)");
  }
  return node_main(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("node", maybe_crop, argc, argv, 1);
}
