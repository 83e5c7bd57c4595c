# SPDX-License-Identifier: MIT
skyobs_add_test(aircraft_model_test SOURCES aircraft_model_test.cpp aircraft_params_test.cpp
  DEPS skyobs::aircraft GTest::gmock LABELS unit SANITIZED)
skyobs_add_test(aircraft_command_test SOURCES aircraft_command_test.cpp
  DEPS skyobs::aircraft LABELS unit)
target_compile_definitions(aircraft_command_test PRIVATE
  SKYOBS_AIRCRAFT_EXE="$<TARGET_FILE:skyobs-aircraft>")
add_dependencies(aircraft_command_test skyobs-aircraft)
skyobs_add_test(wind_estimator_test SOURCES wind_estimator_test.cpp
  DEPS skyobs::wind_estimator skyobs::aircraft GTest::gmock LABELS unit SANITIZED)
skyobs_add_test(trajectory_executor_test SOURCES trajectory_executor_test.cpp
  DEPS skyobs::executor GTest::gmock LABELS unit SANITIZED)
skyobs_add_test(firmware_test SOURCES firmware_test.cpp
  DEPS skyobs::firmware GTest::gmock LABELS unit SANITIZED)
# Not SANITIZED: it replaces the global operator new, which ASan also intercepts.
skyobs_add_test(firmware_no_alloc_test SOURCES firmware_no_alloc_test.cpp allocation_counter.cpp
  DEPS skyobs::firmware LABELS unit)
skyobs_add_test(firmware_node_test SOURCES firmware_node_test.cpp
  DEPS skyobs::firmware_node LABELS integration)
skyobs_add_test(path_follower_test SOURCES path_follower_test.cpp
  DEPS skyobs::executor GTest::gmock LABELS unit SANITIZED)
# Not SANITIZED: it replaces the global operator new, which ASan also intercepts.
skyobs_add_test(path_following_no_alloc_test SOURCES path_following_no_alloc_test.cpp allocation_counter.cpp
  DEPS skyobs::executor LABELS unit)
skyobs_add_test(dubins_test SOURCES dubins_test.cpp
  DEPS skyobs::executor LABELS unit SANITIZED)
