# SPDX-License-Identifier: MIT
# skyobs_add_fuzz_target(NAME SOURCES ... DEPS ...)
# A fuzz target: SOURCES define LLVMFuzzerTestOneInput. With SKYOBS_FUZZ=ON (clang, the
# fuzz build `make fuzz` configures) NAME is a libFuzzer binary, built by the target
# `fuzz`; in every other build NAME_corpus is a test replaying test/fuzz/corpus/NAME
# through it (labels unit and fuzz, and in the sanitizer suite).
option(SKYOBS_FUZZ "Build the libFuzzer binaries of the fuzz targets (clang only)" OFF)
if(SKYOBS_FUZZ AND NOT TARGET fuzz)
  add_custom_target(fuzz)
endif()

function(skyobs_add_fuzz_target name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  if(SKYOBS_FUZZ)
    add_executable(${name} ${A_SOURCES})
    skyobs_target_flags(${name})
    target_link_libraries(${name} PRIVATE ${A_DEPS})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz ${name})
  else()
    skyobs_add_test(${name}_corpus
      SOURCES ${A_SOURCES} ${PROJECT_SOURCE_DIR}/test/fuzz/corpus_replay_test.cpp
      DEPS ${A_DEPS}
      LABELS unit fuzz
      SANITIZED)
    # The test's suite from the target's name: fuzz_flow_log -> FuzzFlowLogCorpusTest.
    string(REPLACE "_" ";" words ${name})
    set(suite "")
    foreach(w ${words})
      string(SUBSTRING ${w} 0 1 first)
      string(TOUPPER ${first} first)
      string(SUBSTRING ${w} 1 -1 rest)
      string(APPEND suite ${first}${rest})
    endforeach()
    target_compile_definitions(${name}_corpus PRIVATE
      SKYOBS_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/test/fuzz/corpus/${name}"
      SKYOBS_FUZZ_SUITE=${suite}CorpusTest)
  endif()
endfunction()
