# SPDX-License-Identifier: MIT
# Fuzz targets of the decoders of untrusted input: datagrams, logs, mission files, model
# files. Each is a libFuzzer binary in the fuzz build (`make fuzz`, clang, SKYOBS_FUZZ=ON)
# and, in every build, a test replaying its corpus (corpus/NAME, label fuzz, sanitized).
skyobs_add_fuzz_target(fuzz_envelope SOURCES envelope_fuzz.cpp DEPS dsaam::dsaam dsaam::apps skyobs::msgs)
skyobs_add_fuzz_target(fuzz_udpm SOURCES udpm_fuzz.cpp DEPS dsaam::lcm)
skyobs_add_fuzz_target(fuzz_msgs_decode SOURCES msgs_decode_fuzz.cpp DEPS skyobs::msgs)
skyobs_add_fuzz_target(fuzz_flow_log SOURCES flow_log_fuzz.cpp DEPS skyobs::mission)
skyobs_add_fuzz_target(fuzz_mission_file SOURCES mission_file_fuzz.cpp DEPS skyobs::mission)
skyobs_add_fuzz_target(fuzz_error_model SOURCES error_model_fuzz.cpp DEPS skyobs::error_model)
if(TARGET skyobs::sim_wind)  # the wind-field reader is the simulation's (sim/wind)
  skyobs_add_fuzz_target(fuzz_netcdf SOURCES netcdf_fuzz.cpp DEPS skyobs::sim_wind)
endif()

# Writes the seed inputs of every target (valid datagrams, logs, mission files, model
# files, wind fields) into DIR/NAME, to start a corpus from: fuzz_seeds DIR (tools/run-fuzzers).
skyobs_add_executable(fuzz_seeds SOURCES fuzz_seeds.cpp
  DEPS dsaam::dsaam dsaam::apps skyobs::msgs skyobs::mission skyobs::error_model)
if(TARGET skyobs::sim_wind)
  target_link_libraries(fuzz_seeds PRIVATE skyobs::sim_wind)
  target_compile_definitions(fuzz_seeds PRIVATE SKYOBS_FUZZ_SEEDS_NETCDF=1)
endif()
