# SPDX-License-Identifier: MIT
# The assembled missions (sim/missions): end to end, and their commands as users run them.
add_subdirectory(cloud)
add_subdirectory(crop)
