// SPDX-License-Identifier: MIT
// `skyobs replay LOG --out DIR`: feeds the onboard flows of a recorded cloud mission to a
// fresh ground station under DSAAM time and compares its models and plans with the
// recorded ones; exits 1 at the first difference, naming it. See README.md.
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/mission/flow_log.hpp"
#include "skyobs/station/replay.hpp"
#include "skyobs/util/process.hpp"

namespace fs = std::filesystem;
using namespace skyobs::mission;
using skyobs::station::replay_ground_station;
using skyobs::station::ReplayResult;

namespace {

int command_main(int argc, char** argv) {
  std::string log_path, out = "out/replay", config_path;
  CLI::App app{
      "skyobs replay: a recorded cloud mission's onboard flows through a fresh ground station"};
  app.add_option("LOG", log_path, "log.lcm of a skyobs cloud run")->required();
  app.add_option("--config", config_path,
                 "mission file (default: mission.yaml beside LOG, which skyobs cloud writes)");
  app.add_option("--out", out, "output folder (replay.json, replay.lcm)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (config_path.empty()) {
    config_path = (fs::path(log_path).parent_path() / "mission.yaml").string();
  }
  const CloudMissionConfig config = load_cloud_mission_config(config_path);
  const std::vector<LogEvent> log = read_lcm_log(log_path);
  const ReplayResult r = replay_ground_station(config, log);
  fs::create_directories(out);
  write_lcm_log((fs::path(out) / "replay.lcm").string(), r.log);
  const nlohmann::json j = {{"log", log_path},
                            {"config", config_path},
                            {"identical", r.identical},
                            {"models_compared", r.models_compared},
                            {"plans_compared", r.plans_compared},
                            {"first_difference", r.first_difference}};
  std::ofstream(fs::path(out) / "replay.json") << j.dump(1) << "\n";
  if (!r.identical) {
    std::cout << "replay: DIFFERENT after " << r.models_compared << " models and "
              << r.plans_compared << " plans: " << r.first_difference << "\n";
    return 1;
  }
  std::cout << "replay: identical: " << r.models_compared << " models and " << r.plans_compared
            << " plans reproduced bit for bit\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("replay", command_main, argc, argv, 2);
}
