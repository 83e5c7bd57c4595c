# SPDX-License-Identifier: MIT
skyobs_add_test(sim_gusts_test
  SOURCES von_karman_gusts_test.cpp gusty_path_flight_test.cpp
  DEPS skyobs::sim_gusts skyobs::sim_coverage
  LABELS unit SANITIZED)

# The closed loop: firmware path follower flying coverage paths through the gusts; flies the
# whole crop_boustrophedon mission twice (about 1 s, a few under the sanitizers).
skyobs_add_test(sim_guided_flight_test
  SOURCES guided_path_flight_test.cpp
  DEPS skyobs::sim_gusts skyobs::sim_coverage skyobs::sim_random yaml-cpp
  LABELS integration SANITIZED)
target_compile_definitions(sim_guided_flight_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")

# The five launch missions flown whole (about 3 s; not sanitized: sim_guided_flight_test runs
# the same code under the sanitizers).
skyobs_add_test(sim_guided_missions_test
  SOURCES guided_missions_test.cpp
  DEPS skyobs::sim_gusts skyobs::sim_coverage skyobs::sim_random yaml-cpp
  LABELS integration)
target_compile_definitions(sim_guided_missions_test PRIVATE SKYOBS_LAUNCH_DIR="${SKYOBS_LAUNCH_DIR}")
