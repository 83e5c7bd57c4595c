# SPDX-License-Identifier: MIT
# common/util: helpers of the command-line tools (header-only): this executable's path,
# child processes, files written atomically, JSON numbers (NaN as null). The process helpers
# are for tools only: they spawn processes.
skyobs_add_library(skyobs_util ALIAS skyobs::util
  INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_DEPS nlohmann_json::nlohmann_json)
