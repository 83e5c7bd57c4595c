# SPDX-License-Identifier: MIT
# DSAAM's own programs: the generic topology runner, the planets benchmark (thesis
# appendix 2.A) and the topology generator, as a library, the `skyobs dsaam` command
# (build/tools/skyobs-dsaam) and a standalone `dsaam` executable.
# Payload types, LCM so that lcm-spy and lcm-logger decode the flows of these workloads.
file(GLOB DSAAM_APPS_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/types/*.lcm)
skyobs_lcm_library(dsaam_apps_types ALIAS dsaam::apps_types FILES ${DSAAM_APPS_TYPES})
set(DSAAM_APPS_PYTHON_DIR ${dsaam_apps_types_PYTHON_DIR} CACHE INTERNAL "")
skyobs_add_library(dsaam_apps ALIAS dsaam::apps
  SOURCES src/topology_spec.cpp src/synthetic.cpp src/planets.cpp src/cli.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS dsaam::dsaam dsaam::apps_types
  PRIVATE_DEPS dsaam::transports yaml-cpp CLI11::CLI11)
skyobs_add_executable(dsaam_cli SOURCES src/dsaam_main.cpp DEPS dsaam::apps)
set_target_properties(dsaam_cli PROPERTIES OUTPUT_NAME dsaam)
skyobs_add_command(dsaam SOURCES src/dsaam_main.cpp DEPS dsaam::apps)
