# SPDX-License-Identifier: MIT
# sim/missions: the SITL assembly, one folder per mission. Each is the composition root of
# its mission: the world models, the firmware and the ground station wired into one DSAAM
# system, the recorder, the truth-based report, and the mission's commands. Nothing but the
# assembly (and tests) links both the world and the station.
add_subdirectory(cloud)  # skyobs::cloud_mission; `skyobs cloud`, `skyobs batch`
add_subdirectory(crop)   # skyobs::crop_mission; `skyobs crop`, `skyobs errmodel dataset`
add_subdirectory(node)   # `skyobs node NAME --mission FILE`: one node, one process
