# SPDX-License-Identifier: MIT
# The `skyobs` command (build/tools/skyobs): a dispatcher that links no part of the project
# (only the header-only helpers of common/util).
# Each part adds its commands as build/tools/skyobs-NAME with skyobs_add_command(), which
# `skyobs NAME` runs; building one command builds only the parts it links (`make run`).
skyobs_add_executable(skyobs SOURCES skyobs/main.cpp DEPS skyobs::util)
