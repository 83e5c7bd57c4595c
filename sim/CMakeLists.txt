# SPDX-License-Identifier: MIT
# sim/: the world of the missions, and the missions assembled (docs/architecture.md).
# The world models, one folder per component:
#   random   seeded, platform-independent random draws shared by the models
#   wind     analytic 4D cumulus wind field, NetCDF gridded fields, `skyobs windfield`
#   sensors  seeded GPS, airspeed, attitude and battery models
#   flight   truth dynamics: the Mako model of firmware/aircraft flown through the true wind
#   node     FlightSim (truth + sensors of one UAV) and its DSAAM wiring
#   ground   the crop field imaged by the crop mission's camera
#   camera   the down-looking camera rendering it
#   gusts    von Karman turbulence and the kinematic gusty flight along a path
# They never link the assembly (the build checks it).
add_subdirectory(random)
add_subdirectory(wind)
add_subdirectory(sensors)
add_subdirectory(flight)
add_subdirectory(node)
add_subdirectory(ground)
add_subdirectory(gusts)
add_subdirectory(camera)
# missions/: the SITL assembly, world + firmware + ground station in one DSAAM system.
if("ground_station" IN_LIST SKYOBS_PARTS AND "firmware" IN_LIST SKYOBS_PARTS)
  add_subdirectory(missions)
else()
  message(STATUS "skyobs: sim/missions off: the missions need firmware and ground_station")
endif()
