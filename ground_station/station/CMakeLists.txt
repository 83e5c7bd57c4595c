# SPDX-License-Identifier: MIT
# ground_station/station: the live ground station against real vehicles. live_inbox: what
# it takes from them over plain (optionally signed) LCM, checked, and who is stale.
skyobs_add_library(skyobs_station ALIAS skyobs::station
  SOURCES src/live_inbox.cpp
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS skyobs::msgs skyobs::link)
