# SPDX-License-Identifier: MIT
# skyobs::cloud_mission (sim/missions/cloud): the cloud mission end to end, its report and
# replay; the commands' checks (skyobs cloud, replay, batch).
skyobs_add_test(mission_cloud_test
  SOURCES cloud_mission_test.cpp
  DEPS skyobs::cloud_mission skyobs::station_replay
  LABELS integration
  TIMEOUT 600
  THREAD_SANITIZED)
target_compile_definitions(mission_cloud_test PRIVATE
  SKYOBS_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The thesis' comparison of a batch's scenarios (skyobs batch's summary and batch.json).
skyobs_add_test(mission_cloud_batch_test
  SOURCES batch_comparison_test.cpp
  DEPS skyobs::cloud_batch GTest::gmock
  LABELS unit)

# The commands as users run them: same bytes in process, over LCM (one process per node)
# and three missions at once; replay; bad configs; batch resume.
add_test(NAME mission_cloud_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cloud_cli_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(mission_cloud_cli PROPERTIES LABELS "integration;lcm" TIMEOUT 900)

# The default mission's golden bytes (golden/cloud_default.json) for this build's
# instruction set; a level without recorded digests is a loud skip.
string(JOIN " " golden_x86_flags ${SKYOBS_X86_FLAGS})
add_test(NAME mission_cloud_golden
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR} "${golden_x86_flags}")
set_tests_properties(mission_cloud_golden PROPERTIES
  LABELS "integration" SKIP_RETURN_CODE 77 TIMEOUT 600)

# `skyobs cloud --transport dds`: the same bytes over Cyclone DDS (built when DDS is found).
if(TARGET dsaam::dds)
  add_test(NAME mission_cloud_dds
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cloud_dds_test.sh ${CMAKE_BINARY_DIR}/tools
                   ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(mission_cloud_dds PROPERTIES LABELS "integration;dds" TIMEOUT 600)
endif()

# The kill campaign: kill -9 of a node the seed picks, at a time it picks, over LCM and DDS;
# 3 trials per transport here, 10 in the campaign label (`make test-campaign`).
set(kill_transports lcm)
if(TARGET dsaam::dds)
  list(APPEND kill_transports dds)
endif()
add_test(NAME mission_cloud_kill
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cloud_kill_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR} 3 ${kill_transports})
set_tests_properties(mission_cloud_kill PROPERTIES LABELS "integration;lcm" TIMEOUT 300)
add_test(NAME mission_cloud_kill_campaign
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cloud_kill_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR} 10 ${kill_transports})
set_tests_properties(mission_cloud_kill_campaign PROPERTIES LABELS "campaign;slow" TIMEOUT 900)

# A full disk: --out on a small tmpfs (a mount namespace of the test's own; root needed, a
# loud skip otherwise): a clear error, nothing half-written left.
add_test(NAME mission_cloud_disk_full
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cloud_disk_full_test.sh ${CMAKE_BINARY_DIR}/tools
                 ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(mission_cloud_disk_full PROPERTIES
  LABELS "integration" SKIP_RETURN_CODE 77 TIMEOUT 300)
