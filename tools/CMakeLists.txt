# SPDX-License-Identifier: MIT
# The `skyobs` command (build/tools/skyobs). Built-in commands link their module; other
# modules add build/tools/skyobs-NAME with skyobs_add_command(), which `skyobs NAME` runs.
skyobs_add_executable(skyobs SOURCES skyobs/main.cpp DEPS dsaam::apps)
get_property(commands GLOBAL PROPERTY SKYOBS_COMMANDS)
if(commands)
  add_dependencies(skyobs ${commands})
endif()
