# SPDX-License-Identifier: MIT
# The helpers every folder uses: one way to declare a library, an executable, a test.

# Flags for project targets only (generated and third-party code is not held to -Werror).
function(skyobs_target_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  if(SKYOBS_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${SKYOBS_SANITIZE} -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${SKYOBS_SANITIZE})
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

# skyobs_add_test(NAME SOURCES ... DEPS ... [LABELS unit|integration|slow|spin ...]
#                 [TIMEOUT s] [SANITIZED])
# One GoogleTest executable; its tests are registered one by one with ctest
# (gtest_discover_tests), labelled, so `ctest -L unit` selects them. SANITIZED adds the
# executable to the `skyobs_sanitized_tests` target that `make test` also builds and runs
# with SKYOBS_SANITIZE=address,undefined.
function(skyobs_add_test name)
  cmake_parse_arguments(A "SANITIZED" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  if(A_SANITIZED)
    list(APPEND A_LABELS sanitized)
  endif()
  add_executable(${name} ${A_SOURCES})
  skyobs_target_flags(${name})
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main Threads::Threads)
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
endfunction()

# skyobs_add_command(NAME SOURCES ... DEPS ...)
# A subcommand of `skyobs` as its own executable, build/tools/skyobs-NAME: `skyobs NAME
# args...` runs it (git-style), so each module owns its command without a shared file.
function(skyobs_add_command name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  skyobs_add_executable(skyobs-${name} SOURCES ${A_SOURCES} DEPS ${A_DEPS})
  set_target_properties(skyobs-${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
endfunction()
