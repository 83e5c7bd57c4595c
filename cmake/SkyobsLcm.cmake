# SPDX-License-Identifier: MIT
# LCM bindings generated at build time. Debian's LCM ships lcm-gen and lcm.pc but not
# LCM's CMake macros (lcm_wrap_types / lcm_add_library), so this is the equivalent:
#
#   skyobs_lcm_library(NAME ALIAS ns::name FILES a_t.lcm b_t.lcm ...)
#
# Each .lcm file holds one struct named after the file (docs/conventions.md); the package is read
# from its `package` line. C++ headers land in <binary>/lcmgen/cpp/<package>/<type>.hpp
# (include as <package/type.hpp>), Python modules in <binary>/lcmgen/python/<package>/.
# NAME is an INTERFACE library carrying the include path and LCM itself; the variable
# NAME_PYTHON_DIR says where the Python modules are.
function(skyobs_lcm_library name)
  cmake_parse_arguments(A "" "ALIAS" "FILES" ${ARGN})
  set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmgen/cpp)
  set(py_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmgen/python)
  set(cpp_out)
  set(py_out)
  set(packages)
  set(abs_files)
  foreach(f ${A_FILES})
    get_filename_component(abs ${f} ABSOLUTE)
    get_filename_component(type ${f} NAME_WE)
    file(STRINGS ${abs} pkg_line REGEX "^[ \t]*package[ \t]+[A-Za-z0-9_]+[ \t]*;")
    if(NOT pkg_line)
      message(FATAL_ERROR "${abs}: no 'package NAME;' line (skyobs types always name their package)")
    endif()
    string(REGEX REPLACE "^[ \t]*package[ \t]+([A-Za-z0-9_]+).*" "\\1" pkg "${pkg_line}")
    file(STRINGS ${abs} struct_lines REGEX "^[ \t]*struct[ \t]+")
    list(LENGTH struct_lines n_structs)
    if(NOT n_structs EQUAL 1 OR NOT struct_lines MATCHES "struct[ \t]+${type}[ \t{]*")
      message(FATAL_ERROR "${abs}: must define exactly one struct named ${type}")
    endif()
    list(APPEND packages ${pkg})
    list(APPEND cpp_out ${cpp_dir}/${pkg}/${type}.hpp)
    list(APPEND py_out ${py_dir}/${pkg}/${type}.py)
    list(APPEND abs_files ${abs})
  endforeach()
  # One lcm-gen run for the whole set: lcm-gen rewrites each package's __init__.py, so
  # separate runs per file would race in a parallel build.
  add_custom_command(
    OUTPUT ${cpp_out} ${py_out}
    COMMAND ${LCM_GEN} --cpp --cpp-hpath ${cpp_dir} --python --ppath ${py_dir} ${abs_files}
    DEPENDS ${abs_files}
    COMMENT "lcm-gen ${name}"
    VERBATIM)
  add_custom_target(${name}_gen ALL DEPENDS ${cpp_out} ${py_out})
  add_library(${name} INTERFACE)
  add_dependencies(${name} ${name}_gen)
  # SYSTEM: generated code is not held to the project's -Werror flags.
  target_include_directories(${name} SYSTEM INTERFACE $<BUILD_INTERFACE:${cpp_dir}>)
  target_link_libraries(${name} INTERFACE PkgConfig::LCM)
  # lcm_coretypes.h (LCM 1.3.1) reads and writes double and float fields through int64_t*
  # and int32_t* casts, which breaks C++'s strict-aliasing rule: GCC 12 at -O2 then decodes
  # the fixed-size double arrays of a local message as zeros (test/msgs:
  # MsgsStrictAliasingTest). Every target that includes generated headers is built without
  # that optimisation.
  target_compile_options(${name} INTERFACE -fno-strict-aliasing)
  if(A_ALIAS)
    add_library(${A_ALIAS} ALIAS ${name})
  endif()
  set(${name}_PYTHON_DIR ${py_dir} PARENT_SCOPE)
  set(${name}_HEADERS ${cpp_out} PARENT_SCOPE)
endfunction()
