# SPDX-License-Identifier: MIT
# DSAAM over ROS 1 (roscpp; one node per process; README.md). Built when SKYOBS_WITH_ROS is
# on, i.e. when cmake/SkyobsOptions.cmake found roscpp with Debian's python3 (catkin).
# The wire types (msg/*.msg) are ROS messages of the package dsaam_ros1, generated into the
# build tree by gencpp (Debian python3-gencpp), as catkin's generate_messages() would.
find_package(gencpp QUIET)
if(NOT gencpp_FOUND OR NOT GENCPP_BIN)
  message(WARNING "skyobs: roscpp found but not gencpp (Debian python3-gencpp): the ROS 1 "
                  "transport is off")
  return()
endif()
set(_dsaam_ros1_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(_dsaam_ros1_headers "")
foreach(msg Envelope Ack Presence)
  set(_in ${CMAKE_CURRENT_SOURCE_DIR}/msg/${msg}.msg)
  set(_out ${_dsaam_ros1_gen}/dsaam_ros1/${msg}.h)
  add_custom_command(OUTPUT ${_out}
    COMMAND ${PYTHON_EXECUTABLE} ${GENCPP_BIN} ${_in} -Idsaam_ros1:${CMAKE_CURRENT_SOURCE_DIR}/msg
            -p dsaam_ros1 -o ${_dsaam_ros1_gen}/dsaam_ros1 -e ${GENCPP_TEMPLATE_DIR}
    DEPENDS ${_in} ${GENCPP_BIN} ${GENCPP_TEMPLATE_DIR}/msg.h.template
    COMMENT "gencpp: dsaam_ros1/${msg}.msg"
    VERBATIM)
  list(APPEND _dsaam_ros1_headers ${_out})
endforeach()
add_custom_target(dsaam_ros1_msgs DEPENDS ${_dsaam_ros1_headers})

# roscpp (ROS::roscpp, cmake/SkyobsOptions.cmake) with the generated wire types.
add_library(dsaam_ros1_roscpp INTERFACE)
target_include_directories(dsaam_ros1_roscpp SYSTEM INTERFACE ${_dsaam_ros1_gen})
target_link_libraries(dsaam_ros1_roscpp INTERFACE ROS::roscpp)

# The topology id and node ids are DSAAM's (dsaam/identity.hpp), so every transport agrees.
skyobs_add_library(dsaam_ros1 ALIAS dsaam::ros1
  SOURCES src/ros1_transport.cpp src/ros1_registration.cpp src/inbound_envelope.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS dsaam::dsaam
  PRIVATE_DEPS dsaam_ros1_roscpp)
add_dependencies(dsaam_ros1 dsaam_ros1_msgs)
dsaam_add_transport(ros1 dsaam::ros1)
