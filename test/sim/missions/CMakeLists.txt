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
