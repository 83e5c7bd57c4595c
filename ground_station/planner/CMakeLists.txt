# SPDX-License-Identifier: MIT
# skyobs::planner: the fleet trajectory optimiser of thesis 1.3 (random search + constrained
# SPSA over energy, information and goal utilities). Transport-free; knows the wind and the
# information only through planner::WindModel / InformationModel.
skyobs_add_library(skyobs_planner ALIAS skyobs::planner
  SOURCES
    src/feasible_set.cpp
    src/fleet_utility.cpp
    src/spsa.cpp
    src/planner.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS Eigen3::Eigen skyobs::aircraft)

# skyobs::planner_gp: WindModel and InformationModel over the mapper's GPs (skyobs::gp).
skyobs_add_library(skyobs_planner_gp ALIAS skyobs::planner_gp
  SOURCES src/gp_models.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::planner skyobs::gp)

# `skyobs plan bench`: plans a representative instance repeatedly and prints the timing.
skyobs_add_command(plan SOURCES tools/plan_command.cpp
  DEPS skyobs::planner_gp CLI11::CLI11 fmt::fmt)

# skyobs::fleet_planner: gs/planner without its transport, on the LCM messages (gp_model_t,
# aircraft_state_t in; control_plan_t out).
skyobs_add_library(skyobs_fleet_planner ALIAS skyobs::fleet_planner
  SOURCES src/fleet_planner.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::planner_gp skyobs::msgs)

# skyobs::planner_node: wire_planner(), gs/planner's DSAAM flows.
skyobs_add_library(skyobs_planner_node ALIAS skyobs::planner_node
  SOURCES src/planner_node.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::fleet_planner dsaam::dsaam)
