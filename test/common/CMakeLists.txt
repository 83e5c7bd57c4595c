# SPDX-License-Identifier: MIT
# Suites of common/, one folder per component.
add_subdirectory(config)
add_subdirectory(link)
