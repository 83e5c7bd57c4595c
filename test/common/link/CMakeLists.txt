# SPDX-License-Identifier: MIT
skyobs_add_test(link_test
  SOURCES link_signing_test.cpp
  DEPS skyobs::link GTest::gmock
  LABELS unit SANITIZED)
