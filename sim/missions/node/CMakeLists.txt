# SPDX-License-Identifier: MIT
# sim/missions/node: `skyobs node NAME --mission FILE.yaml`, one node of a mission in a
# process of its own, started by hand on any host or by the mission's command.
skyobs_add_command(node SOURCES tools/node_command.cpp tools/vehicle_link.cpp
  DEPS skyobs::cloud_mission dsaam::transports skyobs::util skyobs::build_info CLI11::CLI11 fmt::fmt
       nlohmann_json::nlohmann_json yaml-cpp skyobs::link skyobs::msgs skyobs::station skyobs::firmware_node
       PkgConfig::LCM)
# `skyobs cloud --transport lcm|dds` starts one `skyobs node` per node.
add_dependencies(skyobs-cloud skyobs-node)
