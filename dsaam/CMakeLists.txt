# SPDX-License-Identifier: MIT
# DSAAM: decentralised time management (thesis ch. 2). Reusable on its own: it depends on
# no skyobs code, and installs a CMake package so another project can
#   find_package(dsaam) ... target_link_libraries(x PRIVATE dsaam::dsaam)
skyobs_add_library(dsaam ALIAS dsaam::dsaam
  SOURCES
    src/node.cpp src/node_events.cpp src/topology.cpp src/signal.cpp src/executor.cpp src/system.cpp
    src/tap.cpp src/log.cpp src/identity.cpp src/envelope.cpp src/peer_runtime.cpp
    src/transport_registry.cpp src/pacing.cpp src/timing.cpp
    transports/inproc/src/inproc_transport.cpp
  PUBLIC_DEPS Threads::Threads)
target_include_directories(dsaam PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/transports/inproc/include>
  $<INSTALL_INTERFACE:include>)
set_target_properties(dsaam PROPERTIES EXPORT_NAME dsaam)
# The envelope's header (dsaam.header_t) is an LCM type: lcm-gen's C++ is header-only, so
# the library includes it (and LCM's lcm_coretypes.h) without linking LCM, and neither
# appears in its public headers or its installed package.
skyobs_lcm_library(dsaam_wire_types FILES types/header_t.lcm)
add_dependencies(dsaam dsaam_wire_types_gen)
target_include_directories(dsaam SYSTEM PRIVATE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/lcmgen/cpp>
  $<BUILD_INTERFACE:$<TARGET_PROPERTY:PkgConfig::LCM,INTERFACE_INCLUDE_DIRECTORIES>>)
set_source_files_properties(src/envelope.cpp PROPERTIES COMPILE_OPTIONS -fno-strict-aliasing)

# dsaam_add_transport(NAME TARGET): the transport NAME is built, in TARGET, which defines
# dsaam::NAME::register_transport(TransportRegistry&). dsaam::transports registers every one
# (dsaam/transports.hpp), in the order they were added: a transport that is not built is
# not registered, and nothing outside the transports names one.
function(dsaam_add_transport name target)
  set_property(GLOBAL APPEND PROPERTY DSAAM_TRANSPORTS ${name})
  set_property(GLOBAL APPEND PROPERTY DSAAM_TRANSPORT_TARGETS ${target})
endfunction()
dsaam_add_transport(inproc dsaam::dsaam)
add_subdirectory(transports/lcm)
if(SKYOBS_WITH_DDS)
  add_subdirectory(transports/dds)  # Cyclone DDS (one node per process)
endif()
if(SKYOBS_WITH_ROS)
  add_subdirectory(transports/ros1)  # ROS 1 roscpp (one node per process)
endif()
get_property(_dsaam_transports GLOBAL PROPERTY DSAAM_TRANSPORTS)
get_property(_dsaam_transport_targets GLOBAL PROPERTY DSAAM_TRANSPORT_TARGETS)
set(DSAAM_TRANSPORT_DECLARATIONS "")
set(DSAAM_TRANSPORT_CALLS "")
foreach(t ${_dsaam_transports})
  string(APPEND DSAAM_TRANSPORT_DECLARATIONS
         "namespace dsaam::${t} {\nvoid register_transport(TransportRegistry& registry);\n}\n")
  string(APPEND DSAAM_TRANSPORT_CALLS "    ${t}::register_transport(r);\n")
endforeach()
configure_file(transports/transports.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/transports.cpp @ONLY)
skyobs_add_library(dsaam_transports ALIAS dsaam::transports
  SOURCES ${CMAKE_CURRENT_BINARY_DIR}/transports.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/transports/include
  PUBLIC_DEPS dsaam::dsaam
  PRIVATE_DEPS ${_dsaam_transport_targets})
add_subdirectory(apps)
if(SKYOBS_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/model/CMakeLists.txt)
  add_subdirectory(model)  # SPIN checks of the protocol (ctest label spin)
endif()

# CMake package: cmake --install build --component dsaam, then find_package(dsaam).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS dsaam EXPORT dsaamTargets COMPONENT dsaam
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/dsaam transports/inproc/include/dsaam
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dsaam)
install(EXPORT dsaamTargets NAMESPACE dsaam:: COMPONENT dsaam
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dsaam)
configure_package_config_file(cmake/dsaamConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dsaamConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dsaam)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dsaamConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dsaamConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/dsaamConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dsaam COMPONENT dsaam)
