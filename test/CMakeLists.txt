# SPDX-License-Identifier: MIT
# GoogleTest suites mirroring the source tree; each folder declares its tests with
# skyobs_add_test() (cmake/SkyobsHelpers.cmake).
add_subdirectory(msgs)
add_subdirectory(dsaam)
