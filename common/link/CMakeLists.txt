# SPDX-License-Identifier: MIT
# common/link: signed links between the ground station and its vehicles (HMAC-SHA256 from
# OpenSSL, after MAVLink 2 message signing), and `skyobs link-key`, which makes a key.
find_package(OpenSSL 3 REQUIRED)
skyobs_add_library(skyobs_link ALIAS skyobs::link
  SOURCES src/link_signing.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE_DEPS OpenSSL::Crypto skyobs::math)
skyobs_add_command(link-key SOURCES tools/link_key_command.cpp
  DEPS skyobs::link skyobs::util CLI11::CLI11)
