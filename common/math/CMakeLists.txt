# SPDX-License-Identifier: MIT
# common/math: the mathematical constants every part uses (header-only).
skyobs_add_library(skyobs_math ALIAS skyobs::math
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)
