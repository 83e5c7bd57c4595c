# SPDX-License-Identifier: MIT
# The parts' dependency rule, checked at configure time (docs/architecture.md, "Parts").
#
# A target belongs to the part of the folder that declares it: the first folder of its path
# under the project (dsaam, msgs, common, firmware, ground_station, sim, tools, test), except
# that sim/missions/* is the assembly. A part may link only the parts listed for it below;
# a target of no part (a package found on the system) is not checked. Tests may link
# anything: they make inputs with the world models to check the station.
#
# What the rule keeps true: the ground station, the firmware and DSAAM build and ship
# without the simulation, DSAAM without anything of skyobs, and the world models never
# depend on how the missions are assembled.
set(SKYOBS_LAYERS_dsaam dsaam)
set(SKYOBS_LAYERS_msgs msgs)
set(SKYOBS_LAYERS_common common)
set(SKYOBS_LAYERS_firmware dsaam msgs common firmware)
set(SKYOBS_LAYERS_ground_station dsaam msgs common firmware ground_station)
set(SKYOBS_LAYERS_sim dsaam msgs common firmware sim)
set(SKYOBS_LAYERS_assembly dsaam msgs common firmware ground_station sim assembly)
set(SKYOBS_LAYERS_tools dsaam msgs common)
set(SKYOBS_LAYERS_launch "")

# The part of a folder of the project ("" outside the parts, e.g. the build tree).
function(skyobs_part_of dir out)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${dir})
  set(part "")
  if(rel MATCHES "^sim/missions(/|$)")
    set(part assembly)
  elseif(rel MATCHES "^([A-Za-z_]+)")
    set(part ${CMAKE_MATCH_1})
  endif()
  if(NOT DEFINED SKYOBS_LAYERS_${part} AND NOT part STREQUAL "test")
    set(part "")
  endif()
  set(${out} ${part} PARENT_SCOPE)
endfunction()

# Appends the targets declared in `dir` and the folders below it to `out`.
function(skyobs_targets_below dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    skyobs_targets_below(${sub} below)
    list(APPEND targets ${below})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

# Fails the configuration, naming both targets and both parts, for every link of a project
# target to a target of a part its own part may not link.
function(skyobs_check_layering)
  skyobs_targets_below(${PROJECT_SOURCE_DIR} targets)
  set(errors "")
  foreach(t ${targets})
    get_target_property(dir ${t} SOURCE_DIR)
    skyobs_part_of(${dir} part)
    if(part STREQUAL "" OR part STREQUAL "test")
      continue()
    endif()
    get_target_property(type ${t} TYPE)
    set(deps "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${t} LINK_LIBRARIES)
      if(direct)
        list(APPEND deps ${direct})
      endif()
    endif()
    get_target_property(iface ${t} INTERFACE_LINK_LIBRARIES)
    if(iface)
      list(APPEND deps ${iface})
    endif()
    list(REMOVE_DUPLICATES deps)
    foreach(d ${deps})
      # $<LINK_ONLY:x> is how CMake records a static library's private link to x.
      if(d MATCHES "^\\$<LINK_ONLY:([^>]+)>$")
        set(d ${CMAKE_MATCH_1})
      endif()
      if(NOT TARGET ${d})
        continue()
      endif()
      get_target_property(real ${d} ALIASED_TARGET)
      if(NOT real)
        set(real ${d})
      endif()
      get_target_property(imported ${real} IMPORTED)
      if(imported)
        continue()  # a package found on the system
      endif()
      get_target_property(ddir ${real} SOURCE_DIR)
      skyobs_part_of(${ddir} dpart)
      if(dpart STREQUAL "" OR dpart IN_LIST SKYOBS_LAYERS_${part})
        continue()
      endif()
      string(REPLACE ";" ", " allowed "${SKYOBS_LAYERS_${part}}")
      string(APPEND errors "\n  ${t} (${part}) links ${d} (${dpart}): ${part} may link only: ${allowed}")
    endforeach()
  endforeach()
  if(errors)
    message(FATAL_ERROR "skyobs: links across the parts' rule (cmake/SkyobsLayering.cmake):${errors}")
  endif()
endfunction()
