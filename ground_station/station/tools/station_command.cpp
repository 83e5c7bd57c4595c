// SPDX-License-Identifier: MIT
// `skyobs station --mission FILE.yaml --live --lcm-url URL [--uavs N] [--link-key FILE]
// [--out DIR]`: the cloud mission's ground station at wall time against live vehicles that
// speak plain LCM (skyobs/station/live_station.hpp). Every option is checked before anything
// starts; SIGINT or SIGTERM ends the run cleanly, its log and timing complete. See README.md.
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "skyobs/link/link_signing.hpp"
#include "skyobs/mission/cloud_config.hpp"
#include "skyobs/station/live_station.hpp"
#include "skyobs/util/process.hpp"

namespace {

int command_main(int argc, char** argv) {
  skyobs::station::LiveStationOptions o;
  std::string mission, key_path;
  bool live = false;
  int uavs = 0;
  CLI::App app{"skyobs station: the cloud mission's ground station, live against vehicles"};
  app.add_option("--mission", mission, "the cloud mission file (launch/missions/cloud.yaml)")
      ->required();
  app.add_flag("--live", live, "against live vehicles over plain LCM (the only mode)");
  app.add_option("--lcm-url", o.lcm_url,
                 "where the vehicles speak, e.g. udpm://239.255.76.67:7667?ttl=0")
      ->required();
  app.add_option("--uavs", uavs, "vehicles firmware0..N-1 (default: the mission's fleet)");
  app.add_option("--link-key", key_path,
                 "sign and verify every live message with this key (skyobs link-key FILE)");
  app.add_option("--out", o.out_dir, "where log.lcm, timing.json and mission.yaml go")
      ->capture_default_str();
  app.add_option("--duration", o.duration_s, "[s] end after this long (0: at SIGINT or SIGTERM)")
      ->capture_default_str();
  app.add_option("--stale-after", o.stale_after_s, "[s] a vehicle silent this long is stale")
      ->capture_default_str();
  app.add_option("--tolerance", o.tolerance_s,
                 "[s] how long after its stamp a vehicle's message is still taken (later: "
                 "dropped as late)")
      ->capture_default_str();
  app.add_option("--plan-lead", o.plan_lead_s,
                 "[s] each plan starts this long after its period: the plan latency budget")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (!live)
    throw std::invalid_argument(
        "the station runs against live vehicles only: give --live (a simulated mission is "
        "`skyobs cloud`)");
  o.config = skyobs::mission::load_cloud_mission_config(mission);
  if (app.count("--uavs")) {
    if (uavs < 1 || uavs > 16)
      throw std::invalid_argument(fmt::format("--uavs {}: expected 1..16", uavs));
    if (uavs != o.config.num_uavs) {
      o.config.num_uavs = uavs;
      o.config.headings_rad.clear();  // the simulated fleet's; the station flies none
    }
  }
  if (!key_path.empty()) o.key = skyobs::link::load_link_key(key_path);
  skyobs::station::LiveStation station(std::move(o));

  const skyobs::station::LiveStationResult r =
      station.run(skyobs::util::interrupt_flag(), std::cout);
  std::cout << fmt::format("station: {} fleet plans in {:.1f} s, stopped at t={:.1f} s -> {}, {}\n",
                           r.plans_sent, r.wall_s, 1e-6 * static_cast<double>(r.stop_us),
                           r.log_path, r.timing_path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return skyobs::util::guarded_main("station", command_main, argc, argv, 2);
}
