# SPDX-License-Identifier: MIT
# The LCM catalog (msgs/): round trips, decode safety, pinned fingerprints, catalog rules,
# and the Python bindings reading what the C++ encoder writes.
skyobs_add_test(msgs_test
  SOURCES catalog_test.cpp decode_safety_test.cpp fingerprint_test.cpp round_trip_test.cpp
  DEPS skyobs::msgs
  LABELS unit
  SANITIZED)
# The test lists msgs/*.lcm itself, so a new file fails it even before CMake re-runs.
target_compile_definitions(msgs_test PRIVATE SKYOBS_MSGS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/msgs")

# Python: decode with the generated modules what msgs_sample_writer encodes in C++, check
# the fields and re-encode to the same bytes. The modules need only the standard library.
skyobs_add_executable(msgs_sample_writer SOURCES sample_writer.cpp DEPS skyobs::msgs)
if(PYTHON_EXECUTABLE AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE ${PYTHON_EXECUTABLE})
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME msgs_python_roundtrip
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python_roundtrip.py
          $<TARGET_FILE:msgs_sample_writer> ${CMAKE_CURRENT_BINARY_DIR}/python_samples)
set_tests_properties(msgs_python_roundtrip PROPERTIES
  LABELS unit
  TIMEOUT 60
  ENVIRONMENT "PYTHONPATH=${SKYOBS_MSGS_PYTHON_DIR}")

# DSAAM's codec of the catalog types: bounded by the bytes, in the envelope and over LCM
# (its own binary: it counts allocations with a global operator new).
skyobs_add_test(msgs_dsaam_codec_test
  SOURCES dsaam_codec_test.cpp
  DEPS skyobs::msgs dsaam::lcm
  LABELS unit
  SANITIZED)
# The LCM test peer of DSAAM's own tests (test/dsaam/scripted_peer.hpp, test_ports.hpp).
target_include_directories(msgs_dsaam_codec_test PRIVATE ${PROJECT_SOURCE_DIR}/test/dsaam)
# GCC 12 takes the replaced global operator delete's free() for a mismatch with new.
target_compile_options(msgs_dsaam_codec_test PRIVATE -Wno-mismatched-new-delete)
