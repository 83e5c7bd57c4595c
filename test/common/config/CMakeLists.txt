# SPDX-License-Identifier: MIT
skyobs_add_test(config_test
  SOURCES yaml_section_test.cpp
  DEPS skyobs::config GTest::gmock
  LABELS unit SANITIZED)
