# SPDX-License-Identifier: MIT
# common/: what firmware, ground station and simulation share, below all three (DSAAM stays
# apart: it depends on nothing of skyobs).
#   math    skyobs::math    the mathematical constants
#   config  skyobs::config  the strict reader of YAML files and their sections
#   util    skyobs::util    command-line helpers: this executable's path, child processes,
#                           files written atomically
#   link    skyobs::link    signed links (HMAC-SHA256) between the station and its vehicles
add_subdirectory(math)
add_subdirectory(config)
add_subdirectory(util)
add_subdirectory(link)
