# SPDX-License-Identifier: MIT
add_subdirectory(wind)
add_subdirectory(sensors)
add_subdirectory(flight)
add_subdirectory(node)
add_subdirectory(coverage)
add_subdirectory(ground)
add_subdirectory(camera)
add_subdirectory(gusts)
