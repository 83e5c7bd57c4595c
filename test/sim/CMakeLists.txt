# SPDX-License-Identifier: MIT
add_subdirectory(wind)
add_subdirectory(sensors)
add_subdirectory(flight)
add_subdirectory(node)
