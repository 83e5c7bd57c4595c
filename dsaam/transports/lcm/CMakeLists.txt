# SPDX-License-Identifier: MIT
# DSAAM over LCM (one node per process, on one host or several).
file(GLOB DSAAM_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/types/*.lcm)
skyobs_lcm_library(dsaam_lcm_types ALIAS dsaam::lcm_types FILES ${DSAAM_LCM_TYPES})
set(DSAAM_LCM_PYTHON_DIR ${dsaam_lcm_types_PYTHON_DIR} CACHE INTERNAL "")
skyobs_add_library(dsaam_lcm ALIAS dsaam::lcm
  SOURCES src/fault_injector.cpp src/udpm_receiver.cpp src/channel_reader.cpp src/lcm_transport.cpp
          src/lcm_registration.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS dsaam::dsaam dsaam::lcm_types)
dsaam_add_transport(lcm dsaam::lcm)

# libFuzzer targets for the envelope decoder (DSAAM's core, the path every received
# datagram takes) and the udpm framing (clang only; run by hand, not in CI):
#   cmake -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DDSAAM_FUZZ=ON && cmake --build build-fuzz
#   build-fuzz/dsaam/transports/lcm/dsaam_wire_seed corpus   (valid datagrams to start from)
#   build-fuzz/dsaam/transports/lcm/dsaam_wire_fuzz -max_total_time=60 corpus
#   build-fuzz/dsaam/transports/lcm/dsaam_udpm_fuzz -max_total_time=60 (LC02/LC03 framing)
option(DSAAM_FUZZ "Build the libFuzzer targets of the LCM datagram decoders (clang)" OFF)
if(DSAAM_FUZZ)
  add_executable(dsaam_wire_fuzz fuzz/wire_fuzz.cpp)
  target_link_libraries(dsaam_wire_fuzz PRIVATE dsaam::dsaam)
  target_compile_options(dsaam_wire_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(dsaam_wire_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  # Coverage feedback from the decoders themselves, not only from the fuzz entry points.
  target_compile_options(dsaam PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  target_compile_options(dsaam_lcm PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  add_executable(dsaam_udpm_fuzz fuzz/udpm_fuzz.cpp)
  target_link_libraries(dsaam_udpm_fuzz PRIVATE dsaam::lcm)
  target_compile_options(dsaam_udpm_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(dsaam_udpm_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  add_executable(dsaam_wire_seed fuzz/wire_seed.cpp)
  target_link_libraries(dsaam_wire_seed PRIVATE dsaam::dsaam)
  target_link_options(dsaam_wire_seed PRIVATE -fsanitize=address,undefined)
endif()
