# SPDX-License-Identifier: MIT
skyobs_add_test(station_test
  SOURCES live_inbox_test.cpp
  DEPS skyobs::station GTest::gmock
  LABELS unit SANITIZED)
