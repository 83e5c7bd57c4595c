# SPDX-License-Identifier: MIT
# Optional parts: on when their packages are found, off (with a message) otherwise, so a
# machine without ROS or Cyclone DDS still gets a clean build of everything else.
if(SKYOBS_WITH_ROS)
  # Debian's catkin runs its Python scripts with PYTHON_EXECUTABLE; a python3 earlier on PATH
  # (pyenv, conda) lacks catkin_pkg and makes find_package(roscpp) a fatal error.
  if(NOT PYTHON_EXECUTABLE)
    find_program(SKYOBS_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
    if(SKYOBS_SYSTEM_PYTHON3)
      set(PYTHON_EXECUTABLE ${SKYOBS_SYSTEM_PYTHON3} CACHE FILEPATH "Python of Debian's catkin")
    endif()
  endif()
  execute_process(COMMAND ${PYTHON_EXECUTABLE} -c "import catkin_pkg"
                  RESULT_VARIABLE _skyobs_py_rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT _skyobs_py_rc EQUAL 0)
    message(STATUS "skyobs: '${PYTHON_EXECUTABLE}' cannot import catkin_pkg; the ROS bridge "
                   "and transport are off")
    set(SKYOBS_WITH_ROS OFF)  # a normal variable: installing ROS turns it back on
  else()
    find_package(roscpp QUIET)
    if(NOT roscpp_FOUND)
      message(STATUS "skyobs: ROS 1 not found; the ROS bridge and transport are off")
      set(SKYOBS_WITH_ROS OFF)  # a normal variable: installing ROS turns it back on
    elseif(NOT TARGET ROS::roscpp)
      # Debian's ROS 1 ships catkin-style configs (<pkg>_INCLUDE_DIRS, <pkg>_LIBRARIES): roscpp's
      # as one imported target, for the DSAAM transport and the rviz bridge alike. Its headers
      # are system headers, not held to -Werror.
      add_library(ROS::roscpp INTERFACE IMPORTED GLOBAL)
      set_target_properties(ROS::roscpp PROPERTIES
        INTERFACE_INCLUDE_DIRECTORIES "${roscpp_INCLUDE_DIRS}"
        INTERFACE_LINK_LIBRARIES "${roscpp_LIBRARIES}")
    endif()
  endif()
endif()
if(SKYOBS_WITH_DDS)
  find_package(CycloneDDS QUIET)
  find_program(SKYOBS_IDLC idlc)
  if(NOT CycloneDDS_FOUND OR NOT SKYOBS_IDLC)
    message(STATUS "skyobs: Cyclone DDS (cyclonedds-dev) or idlc (cyclonedds-tools) not found; "
                   "the DDS transport is off")
    set(SKYOBS_WITH_DDS OFF)  # a normal variable: installing the packages turns it back on
  endif()
endif()

# Instruction set. The GP likelihood and the planner are dense linear algebra (Eigen), 1.7x
# faster with AVX2 + FMA than with the x86-64 baseline's SSE2 (`skyobs gp bench`, n = 600).
# Determinism: one build gives the same bits on every machine that runs it. The compiler
# may not contract a*b + c into an FMA on its own (-ffp-contract=off): contraction would
# depend on inlining, so one expression could round differently at two call sites; Eigen's
# kernels use FMA explicitly and keep their speed. Builds of different levels differ in the
# last bits (those kernels) from the first planning step on, so the default is one level,
# x86-64-v3, whatever machine builds: two machines' default builds fly the same bytes. A
# machine that cannot run it stops here and is told of the portable level (x86-64), whose
# builds agree with each other, not with the default's; "auto" takes the building
# machine's best of the two.
set(SKYOBS_X86_FLAGS "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(_skyobs_level "${SKYOBS_X86_LEVEL}")
  if(_skyobs_level MATCHES "^(auto|x86-64-v3)$" AND NOT CMAKE_CROSSCOMPILING)
    include(CheckCXXSourceRuns)
    set(CMAKE_REQUIRED_QUIET ON)
    check_cxx_source_runs([=[
      int main() {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
               __builtin_cpu_supports("bmi2") ? 0 : 1;
      }]=] SKYOBS_HOST_RUNS_X86_64_V3)
    unset(CMAKE_REQUIRED_QUIET)
    if(_skyobs_level STREQUAL "auto")
      if(SKYOBS_HOST_RUNS_X86_64_V3)
        set(_skyobs_level "x86-64-v3")
      else()
        set(_skyobs_level "x86-64")
      endif()
    elseif(NOT SKYOBS_HOST_RUNS_X86_64_V3)
      message(FATAL_ERROR
        "skyobs: this machine cannot run x86-64-v3 code (AVX2, FMA, BMI2), the instruction "
        "set of skyobs' default build, which gives the same bytes on every machine that runs "
        "it. Configure with -DSKYOBS_X86_LEVEL=x86-64 (make CMAKE_FLAGS=-DSKYOBS_X86_LEVEL=x86-64) "
        "for the portable build: its results agree with other portable builds, not with the "
        "default's.")
    endif()
  endif()
  if(NOT _skyobs_level MATCHES "^x86-64(-v[234])?$")
    message(FATAL_ERROR "SKYOBS_X86_LEVEL '${SKYOBS_X86_LEVEL}': expected auto, x86-64, "
                        "x86-64-v2, x86-64-v3 or x86-64-v4")
  endif()
  set(SKYOBS_X86_FLAGS -march=${_skyobs_level} -ffp-contract=off)
  add_compile_options(${SKYOBS_X86_FLAGS})  # every target, so Eigen's kernels agree (ODR)
endif()
string(REPLACE ";" " " _skyobs_x86_flags_text "${SKYOBS_X86_FLAGS}")
message(STATUS "skyobs: ROS 1 ${SKYOBS_WITH_ROS}, DDS ${SKYOBS_WITH_DDS}, sanitizers "
               "'${SKYOBS_SANITIZE}', instruction set '${_skyobs_x86_flags_text}'")
