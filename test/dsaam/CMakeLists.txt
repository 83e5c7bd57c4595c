# SPDX-License-Identifier: MIT
skyobs_add_test(dsaam_test
  SOURCES node_test.cpp contract_test.cpp manual_node_test.cpp log_test.cpp envelope_test.cpp
          event_flow_test.cpp peer_runtime_test.cpp timing_test.cpp
  DEPS dsaam::dsaam GTest::gmock
  LABELS unit SANITIZED THREAD_SANITIZED)

skyobs_add_test(dsaam_determinism_test
  SOURCES determinism_test.cpp planets_test.cpp tap_test.cpp
  DEPS dsaam::apps GTest::gmock
  LABELS integration
  THREAD_SANITIZED)

# Real-time mode in one process (under ThreadSanitizer too: pacing adds a wall-clock wait to
# both executors), and through its commands.
skyobs_add_test(dsaam_realtime_test
  SOURCES realtime_test.cpp
  DEPS dsaam::apps GTest::gmock
  LABELS integration
  THREAD_SANITIZED)

skyobs_add_test(dsaam_realtime_cli_test
  SOURCES realtime_cli_test.cpp
  DEPS GTest::gmock
  LABELS integration)
target_compile_definitions(dsaam_realtime_cli_test PRIVATE SKYOBS_BIN="$<TARGET_FILE:skyobs>")
add_dependencies(dsaam_realtime_cli_test skyobs)

skyobs_add_test(dsaam_transports_test
  SOURCES transport_registry_test.cpp
  DEPS dsaam::transports GTest::gmock
  LABELS unit)

skyobs_add_test(dsaam_apps_test
  SOURCES topology_spec_test.cpp
  DEPS dsaam::apps GTest::gmock
  LABELS unit)
target_compile_definitions(dsaam_apps_test PRIVATE SKYOBS_BIN="$<TARGET_FILE:skyobs>")
add_dependencies(dsaam_apps_test skyobs)

skyobs_add_test(dsaam_lcm_fault_injector_test
  SOURCES lcm_fault_injector_test.cpp
  DEPS dsaam::lcm GTest::gmock
  LABELS unit SANITIZED)

skyobs_add_test(dsaam_lcm_udpm_receiver_test
  SOURCES lcm_udpm_receiver_test.cpp
  DEPS dsaam::lcm GTest::gmock
  LABELS unit lcm)

skyobs_add_test(dsaam_lcm_sink_test
  SOURCES lcm_sink_test.cpp
  DEPS dsaam::apps dsaam::lcm
  LABELS integration lcm)

skyobs_add_test(dsaam_lcm_test
  SOURCES lcm_test.cpp
  DEPS dsaam::apps dsaam::lcm GTest::gmock
  LABELS integration lcm
  TIMEOUT 600)
target_compile_definitions(dsaam_lcm_test PRIVATE SKYOBS_BIN="$<TARGET_FILE:skyobs>")
add_dependencies(dsaam_lcm_test skyobs)

# Several hosts: network namespaces the test creates (root needed; a loud skip otherwise).
add_test(NAME dsaam_lcm_multihost
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_lcm.sh $<TARGET_FILE:skyobs>)
set_tests_properties(dsaam_lcm_multihost PROPERTIES
  LABELS "integration;lcm;netns" SKIP_RETURN_CODE 77 TIMEOUT 300)


# Another project finds an installed DSAAM with find_package(dsaam).
add_test(NAME dsaam_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/find_package_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(dsaam_find_package PROPERTIES LABELS integration TIMEOUT 300)

# DSAAM over Cyclone DDS: one process per node (dds_node), digests against in-process runs.
if(SKYOBS_WITH_DDS AND TARGET dsaam::dds)
  skyobs_add_executable(dds_node SOURCES dds_node.cpp DEPS dsaam::apps dsaam::dds CLI11::CLI11)
  skyobs_add_test(dsaam_dds_test
    SOURCES dds_test.cpp
    DEPS dsaam::apps dsaam::dds dsaam_dds_types GTest::gmock
    LABELS integration dds
    TIMEOUT 300)
  target_compile_definitions(dsaam_dds_test PRIVATE DDS_NODE_BIN="$<TARGET_FILE:dds_node>"
                                                    SKYOBS_BIN="$<TARGET_FILE:skyobs>")
  add_dependencies(dsaam_dds_test dds_node skyobs)
  # Several hosts: network namespaces the test creates (root needed; a loud skip otherwise).
  add_test(NAME dsaam_dds_multihost
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multihost_dds.sh $<TARGET_FILE:skyobs>)
  set_tests_properties(dsaam_dds_multihost PROPERTIES
    LABELS "integration;dds;netns" SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# DSAAM over ROS 1: one process per node (`skyobs dsaam node ... --transport ros1`) against
# a roscore the test starts on a free port; digests against in-process runs. One ctest test
# for the whole executable, so that roscore starts (~3 s) and stops (~3 s) once.
if(TARGET dsaam::ros1)
  skyobs_add_executable(dsaam_ros1_test SOURCES ros1_test.cpp
    DEPS dsaam::apps dsaam::ros1 dsaam_ros1_roscpp skyobs_test_ros_master GTest::gmock GTest::gtest
         GTest::gtest_main Threads::Threads)
  target_compile_definitions(dsaam_ros1_test PRIVATE SKYOBS_BIN="$<TARGET_FILE:skyobs>")
  add_dependencies(dsaam_ros1_test skyobs)
  add_test(NAME dsaam_ros1_test COMMAND dsaam_ros1_test --gtest_brief=0
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(dsaam_ros1_test PROPERTIES LABELS "integration;ros" TIMEOUT 300)
endif()

skyobs_add_test(dsaam_lcm_event_test
  SOURCES lcm_event_test.cpp
  DEPS dsaam::dsaam dsaam::lcm
  LABELS integration lcm
  TIMEOUT 300)
