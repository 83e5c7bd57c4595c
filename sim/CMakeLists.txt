# SPDX-License-Identifier: MIT
# sim/: the world of the missions (DESIGN.md). One folder per component:
#   random   seeded, platform-independent random draws shared by the models
#   wind     analytic 4D cumulus wind field, NetCDF gridded fields, `skyobs windfield`
#   sensors  seeded GPS, airspeed, attitude and battery models
#   flight   truth dynamics: the Mako model of firmware/aircraft flown through the true wind
#   node     FlightSim (truth + sensors of one UAV) and its DSAAM wiring
add_subdirectory(config)   # YAML helpers the loaders share
add_subdirectory(random)
add_subdirectory(wind)
add_subdirectory(sensors)
add_subdirectory(flight)
add_subdirectory(node)
add_subdirectory(coverage)
add_subdirectory(ground)
add_subdirectory(gusts)
add_subdirectory(camera)
