# SPDX-License-Identifier: MIT
# skyobs::planner (ground_station/planner): feasible set, utilities, SPSA, planner scenarios,
# and the adapters over the GP.
skyobs_add_test(planner_test
  SOURCES
    feasible_set_test.cpp
    fleet_utility_test.cpp
    spsa_test.cpp
    planner_test.cpp
    gp_models_test.cpp
  DEPS skyobs::planner_gp
  LABELS unit
  SANITIZED)

# `skyobs plan bench` end to end (one plan): runs and ends with its figure.
skyobs_add_test(plan_command_test
  SOURCES plan_command_test.cpp
  LABELS unit)
add_dependencies(plan_command_test skyobs-plan)
target_compile_definitions(plan_command_test PRIVATE
  SKYOBS_PLAN_COMMAND="$<TARGET_FILE:skyobs-plan>")

# gs/planner on its messages (skyobs::fleet_planner).
skyobs_add_test(fleet_planner_test
  SOURCES fleet_planner_test.cpp
  DEPS skyobs::fleet_planner
  LABELS unit
  SANITIZED)

# gs/planner's DSAAM wiring in a small system with a fake mapper, UAVs and firmware sink.
skyobs_add_test(planner_node_test
  SOURCES planner_node_test.cpp
  DEPS skyobs::planner_node
  LABELS unit
  SANITIZED THREAD_SANITIZED)
