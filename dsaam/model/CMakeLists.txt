# SPDX-License-Identifier: MIT
# Promela model of the DSAAM node semantics, checked by SPIN from ctest (see README.md).
# Included from dsaam/CMakeLists.txt with add_subdirectory(model); each check generates,
# compiles and runs its verifier in ${CMAKE_CURRENT_BINARY_DIR}/<check>/.

option(DSAAM_SPIN_CHECKS "Register the SPIN model checks of the DSAAM semantics with ctest" ON)
if(NOT DSAAM_SPIN_CHECKS OR (DEFINED SKYOBS_BUILD_TESTS AND NOT SKYOBS_BUILD_TESTS))
  return()
endif()

find_program(SPIN_EXECUTABLE spin)
find_package(Python3 COMPONENTS Interpreter)
if(NOT SPIN_EXECUTABLE OR NOT Python3_Interpreter_FOUND)
  message(STATUS "dsaam: spin or python3 not found; SPIN model checks not registered")
  return()
endif()
# pan.c is plain C; use the project's C compiler if C is enabled, else whatever cc is.
if(CMAKE_C_COMPILER)
  set(_dsaam_pan_cc ${CMAKE_C_COMPILER})
else()
  find_program(_dsaam_pan_cc NAMES cc gcc clang REQUIRED)
endif()

get_filename_component(DSAAM_SPIN_TOPOLOGIES ${CMAKE_CURRENT_SOURCE_DIR}/../../test/dsaam/spin
                       ABSOLUTE)
set(_dsaam_gen ${CMAKE_CURRENT_SOURCE_DIR}/gen_model.py)
set(_dsaam_runner ${DSAAM_SPIN_TOPOLOGIES}/run_spin_check.py)

# dsaam_spin_check(<name> <topology> [QUEUE q] [STOP t] [SAFETY verdict] [NP verdict] [FAIR]
#                  [DEFINES d...])
# Verdicts: pass | deadlock | assert[:text] (safety), pass | cycle (np); see run_spin_check.py.
function(dsaam_spin_check name topology)
  cmake_parse_arguments(A "FAIR" "QUEUE;STOP;SAFETY;NP" "DEFINES" ${ARGN})
  set(args --name ${name} --topology ${DSAAM_SPIN_TOPOLOGIES}/${topology}.topo --gen ${_dsaam_gen}
           --workdir ${CMAKE_CURRENT_BINARY_DIR}/${name} --spin ${SPIN_EXECUTABLE}
           --cc ${_dsaam_pan_cc} --python ${Python3_EXECUTABLE} --cflag=-DCOLLAPSE)
  if(A_QUEUE)
    list(APPEND args --queue ${A_QUEUE})
  endif()
  if(A_STOP)
    list(APPEND args --stop ${A_STOP})
  endif()
  if(A_SAFETY)
    list(APPEND args --safety ${A_SAFETY})
  endif()
  if(A_NP)
    list(APPEND args --np ${A_NP})
  endif()
  if(A_FAIR)
    list(APPEND args --fair)
  endif()
  foreach(d IN LISTS A_DEFINES)
    list(APPEND args --define ${d})
  endforeach()
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} ${_dsaam_runner} ${args}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS "spin;unit" TIMEOUT 120)
endfunction()

# The checks asked for: blocking semantics, safety (no invalid end state, DSAAM rule
# asserts) and non-progress cycles.
dsaam_spin_check(spin_two_node_loop two_node_loop QUEUE 1 STOP 8 SAFETY pass NP pass)
dsaam_spin_check(spin_two_node_loop_q2 two_node_loop QUEUE 2 STOP 8 SAFETY pass NP pass)
dsaam_spin_check(spin_three_node three_node QUEUE 1 STOP 24 SAFETY pass NP pass)
dsaam_spin_check(spin_three_node_var_periods_obs three_node_var QUEUE 1 STOP 16 SAFETY pass
                 NP pass)
dsaam_spin_check(spin_planets_q1 planets QUEUE 1 STOP 24 SAFETY pass NP pass)
# Deeper buffers: safety only (the -l run of the blocking model cannot fail, see README,
# and would take ~10 s and ~0.5 GB here).
dsaam_spin_check(spin_planets_q2 planets QUEUE 2 STOP 24 SAFETY pass)
dsaam_spin_check(spin_mixed_obs_ok mixed_obs QUEUE 1 STOP 8 SAFETY pass NP pass)
dsaam_spin_check(spin_obs_cycle_deadlocks obs_cycle QUEUE 1 STOP 8 SAFETY deadlock)

# An observation circuit deadlocks exactly when its nodes are due to emit at the same
# timestamp: later than t = 0 with offset starts, never with disjoint timestamps.
dsaam_spin_check(spin_obs_cycle_late_deadlocks obs_cycle_late QUEUE 1 STOP 12 SAFETY deadlock)
dsaam_spin_check(spin_obs_cycle_offset_ok obs_cycle_offset QUEUE 1 STOP 12 SAFETY pass NP pass)

# Controls showing the checks are not vacuous. With blocking Co/Em no non-progress cycle
# can exist, so the -l runs above cannot fail; a polling node turns the observation
# deadlock into a livelock that pan -l -f must find, while a well-formed loop still passes.
dsaam_spin_check(spin_polling_two_node_loop_ok two_node_loop QUEUE 1 STOP 8 SAFETY pass NP pass
                 FAIR DEFINES POLLING)
dsaam_spin_check(spin_polling_obs_cycle_livelocks obs_cycle QUEUE 1 STOP 8 SAFETY pass NP cycle
                 FAIR DEFINES POLLING)
# A node emitting one tick early (fig. 2.8: b sends t=2 before consuming a's t=1) must
# break rule 2.
dsaam_spin_check(spin_fig28_early_emit_breaks_rule2 two_node_loop QUEUE 2 STOP 8
                 SAFETY assert:rule2 DEFINES MUTANT_LOOKAHEAD=1 NO_BE_ASSERT)

# Event flows (thesis 2.6.2): a SLAM-like source emitting on any subset of its callbacks, in
# a loop closed by a prediction flow; a chain of event flows whose middle node must pass on
# its sink's request. Circuits of event flows, and of event and observation flows, deadlock
# (the validator rejects both); a source granting beyond its time must break the grant rule.
dsaam_spin_check(spin_event_loop_ok event_loop QUEUE 1 STOP 8 SAFETY pass NP pass)
dsaam_spin_check(spin_event_chain_ok event_chain QUEUE 1 STOP 6 SAFETY pass)
dsaam_spin_check(spin_event_cycle_deadlocks event_cycle QUEUE 1 STOP 6 SAFETY deadlock)
dsaam_spin_check(spin_event_obs_cycle_deadlocks event_obs_cycle QUEUE 1 STOP 6 SAFETY deadlock)
dsaam_spin_check(spin_event_grant_beyond_time_breaks_grant event_loop QUEUE 1 STOP 8
                 SAFETY assert:grant DEFINES MUTANT_GRANT=1)
