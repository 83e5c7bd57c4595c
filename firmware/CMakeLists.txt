# SPDX-License-Identifier: MIT
# firmware/: the onboard modules of the cloud mission (thesis 1.4.1.2, appendices 1.A-1.B).
# One library per component; each is a plain algorithm class that takes time and inputs as
# arguments. Only node/ knows DSAAM (docs/architecture.md: libraries never depend on a transport).
#   aircraft        skyobs::aircraft        Mako model, closed-form propagation, limits; `skyobs aircraft`
#   wind_estimator  skyobs::wind_estimator  wind triangle + Kalman filter, ideal mode
#   executor        skyobs::executor        open-loop (R, P_in) plans, refusal rules, safe loiter;
#                                          Dubins paths and the L1 path follower
#   node            skyobs::firmware        Firmware: the step path of one UAV, transport-free
#                   skyobs::firmware_node   wire_firmware(): its DSAAM flows
add_subdirectory(aircraft)
add_subdirectory(wind_estimator)
add_subdirectory(executor)
add_subdirectory(node)
