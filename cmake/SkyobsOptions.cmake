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
message(STATUS "skyobs: ROS 1 ${SKYOBS_WITH_ROS}, DDS ${SKYOBS_WITH_DDS}, sanitizers '${SKYOBS_SANITIZE}'")
