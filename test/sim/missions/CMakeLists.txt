# SPDX-License-Identifier: MIT
# The assembled missions (sim/missions): end to end, and their commands as users run them.
add_subdirectory(cloud)
add_subdirectory(crop)

# `skyobs node`: a mission's nodes started by hand, one process each, merged by
# `skyobs cloud --parts`; its errors.
add_test(NAME mission_node_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/node/node_command_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR}/cloud/cloud_small.yaml
                 ${PROJECT_SOURCE_DIR}/launch/missions/crop_boustrophedon.yaml)
set_tests_properties(mission_node_cli PROPERTIES LABELS "integration;lcm" TIMEOUT 300)

# The cloud mission over two hosts (network namespaces the test creates) at factor 1 for
# 30 s of simulation (root needed; a loud skip otherwise).
add_test(NAME mission_cloud_multihost
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/node/multihost_cloud.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR}/cloud/cloud_small.yaml)
set_tests_properties(mission_cloud_multihost PROPERTIES
  LABELS "integration;lcm;netns" SKIP_RETURN_CODE 77 TIMEOUT 300)

# The live ground station against three firmware processes flying as vehicles and the world,
# on three hosts (network namespaces the test creates) for 60 s of wall time, signed (root
# needed; a loud skip otherwise).
skyobs_add_executable(live_flown_check SOURCES node/live_flown_check.cpp
  DEPS skyobs::mission skyobs::msgs dsaam::dsaam)
add_test(NAME mission_live_multihost
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/node/multihost_live.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR}/node/live_small.yaml $<TARGET_FILE:live_flown_check>)
set_tests_properties(mission_live_multihost PROPERTIES
  LABELS "integration;lcm;netns" SKIP_RETURN_CODE 77 TIMEOUT 300)

# Seeded mutations of every shipped mission file, a wind-field file and an error-model
# graph: each loads or is refused naming its file. 100 per file here, 1000 in the campaign
# label (`make test-campaign`).
skyobs_add_test(mission_mutated_inputs_test
  SOURCES mutated_inputs_test.cpp
  DEPS skyobs::cloud_mission skyobs::crop_mission skyobs::error_model skyobs::sim_wind
  LABELS unit
  TIMEOUT 600)
target_compile_definitions(mission_mutated_inputs_test PRIVATE
  SKYOBS_LAUNCH_DIR="${PROJECT_SOURCE_DIR}/launch" SKYOBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME mission_mutated_inputs_campaign COMMAND mission_mutated_inputs_test)
set_tests_properties(mission_mutated_inputs_campaign PROPERTIES
  LABELS "campaign;slow" TIMEOUT 3600 ENVIRONMENT "SKYOBS_MUTATIONS=1000")
