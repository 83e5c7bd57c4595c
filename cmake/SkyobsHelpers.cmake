# SPDX-License-Identifier: MIT
# The helpers every folder uses: one way to declare a library, an executable, a test.

# Flags for project targets only (generated and third-party code is not held to -Werror).
function(skyobs_target_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  if(SKYOBS_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${SKYOBS_SANITIZE} -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${SKYOBS_SANITIZE})
    if(SKYOBS_NO_SANITIZE)
      target_compile_options(${target} PRIVATE -fno-sanitize=${SKYOBS_NO_SANITIZE})
    endif()
  endif()
endfunction()

# skyobs_add_library(NAME ALIAS ns::name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...]
#                    [INCLUDE dir])
function(skyobs_add_library name)
  cmake_parse_arguments(A "" "ALIAS;INCLUDE" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(A_SOURCES)
    add_library(${name} STATIC ${A_SOURCES})
    skyobs_target_flags(${name})
    set(scope PUBLIC)
  else()
    add_library(${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  if(A_INCLUDE)
    target_include_directories(${name} ${scope} $<BUILD_INTERFACE:${A_INCLUDE}>)
  endif()
  target_link_libraries(${name} ${scope} ${A_PUBLIC_DEPS})
  if(A_PRIVATE_DEPS)
    target_link_libraries(${name} PRIVATE ${A_PRIVATE_DEPS})
  endif()
  if(A_ALIAS)
    add_library(${A_ALIAS} ALIAS ${name})
  endif()
endfunction()

# skyobs_add_executable(NAME SOURCES ... DEPS ...)
function(skyobs_add_executable name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  skyobs_target_flags(${name})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
endfunction()

# skyobs_use_test_pch(TARGET)
# With SKYOBS_TEST_PCH, TARGET's sources are compiled with the tests' precompiled header:
# skyobs_test_pch's, built once per build (about 6 CPU s and 160 MB) and reused, where each
# test source would otherwise parse these headers again (1.5-2 CPU s each). The headers are
# included before the source's own, so a test source compiles without an include it needs
# only here: SKYOBS_TEST_PCH=OFF builds check that. GCC takes the header only if the source's
# flags agree with it: -fPIE, and the macros the headers test, so every test and the header
# are compiled with -pthread (some tests get it from glib's flags: _REENTRANT) and
# EIGEN_DONT_PARALLELIZE (the error model's; no target uses OpenMP, so Eigen is
# single-threaded everywhere anyway). A source whose macros still differ (a -D a user adds)
# reads the headers as text, with a warning. GCC also restores the optimisation options the
# header was built with into every source that uses it, whatever the source's own: so the
# header and every test share -fno-strict-aliasing, which the LCM types need (without it in
# the header the catalog's tests decoded fixed double arrays as zeros).
function(skyobs_use_test_pch target)
  if(NOT SKYOBS_TEST_PCH)
    return()
  endif()
  if(NOT TARGET skyobs_test_pch)
    add_executable(skyobs_test_pch EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/cmake/test_pch_host.cpp)
    skyobs_target_flags(skyobs_test_pch)
    target_compile_options(skyobs_test_pch PRIVATE -pthread -fno-strict-aliasing)
    target_compile_definitions(skyobs_test_pch PRIVATE EIGEN_DONT_PARALLELIZE)
    target_link_libraries(skyobs_test_pch PRIVATE GTest::gmock GTest::gtest Eigen3::Eigen
                                                   Threads::Threads)
    target_precompile_headers(skyobs_test_pch PRIVATE
      <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core>
      <algorithm> <chrono> <cmath> <cstdint> <cstdio> <filesystem> <fstream> <functional>
      <map> <memory> <random> <sstream> <stdexcept> <string> <vector>)
  endif()
  target_compile_options(${target} PRIVATE -pthread -fno-strict-aliasing -Wno-error=invalid-pch)
  target_compile_definitions(${target} PRIVATE EIGEN_DONT_PARALLELIZE)
  # The headers' include directories, for a source the header does not fit (read as text).
  target_link_libraries(${target} PRIVATE GTest::gmock Eigen3::Eigen)
  target_precompile_headers(${target} REUSE_FROM skyobs_test_pch)
endfunction()

# skyobs_add_test(NAME SOURCES ... DEPS ... [LABELS unit|integration|slow|spin ...]
#                 [TIMEOUT s] [SANITIZED] [THREAD_SANITIZED])
# One GoogleTest executable; its tests are registered one by one with ctest
# (gtest_discover_tests), labelled, so `ctest -L unit` selects them. SANITIZED adds the
# executable to the `skyobs_sanitized_tests` target (label `sanitized`) that `make test`
# also builds and runs with SKYOBS_SANITIZE=address,undefined; THREAD_SANITIZED to
# `skyobs_thread_sanitized_tests` (label `tsan`), which it runs with
# SKYOBS_SANITIZE=thread: the tests whose code runs on several threads.
function(skyobs_add_test name)
  cmake_parse_arguments(A "SANITIZED;THREAD_SANITIZED" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  if(A_SANITIZED)
    list(APPEND A_LABELS sanitized)
  endif()
  if(A_THREAD_SANITIZED)
    list(APPEND A_LABELS tsan)
  endif()
  add_executable(${name} ${A_SOURCES})
  skyobs_target_flags(${name})
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main Threads::Threads)
  skyobs_use_test_pch(${name})
  include(GoogleTest)
  gtest_discover_tests(${name}
    TEST_LIST ${name}_TESTS
    NO_PRETTY_VALUES  # test names without the parameter bytes (they hold pointers)
    PROPERTIES TIMEOUT ${A_TIMEOUT}
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    DISCOVERY_TIMEOUT 60)
  # Labels are set by a script ctest runs after the discovery script: a list passed through
  # gtest_discover_tests(PROPERTIES) loses its semicolons (its second label would be taken
  # for a property name).
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file}
       "if(DEFINED ${name}_TESTS)\n"
       "  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${A_LABELS}\")\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
  if(A_SANITIZED)
    if(NOT TARGET skyobs_sanitized_tests)
      add_custom_target(skyobs_sanitized_tests)
    endif()
    add_dependencies(skyobs_sanitized_tests ${name})
    set_property(GLOBAL APPEND PROPERTY SKYOBS_SANITIZED_TESTS ${name})
  endif()
  if(A_THREAD_SANITIZED)
    if(NOT TARGET skyobs_thread_sanitized_tests)
      add_custom_target(skyobs_thread_sanitized_tests)
    endif()
    add_dependencies(skyobs_thread_sanitized_tests ${name})
  endif()
endfunction()

# skyobs_add_command(NAME SOURCES ... DEPS ...)
# A subcommand of `skyobs` as its own executable, build/tools/skyobs-NAME: `skyobs NAME
# args...` runs it (git-style), so each module owns its command without a shared file.
function(skyobs_add_command name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  skyobs_add_executable(skyobs-${name} SOURCES ${A_SOURCES} DEPS ${A_DEPS})
  set_target_properties(skyobs-${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
endfunction()
