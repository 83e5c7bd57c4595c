# SPDX-License-Identifier: MIT
# The `skyobs` command (build/tools/skyobs).
skyobs_add_executable(skyobs SOURCES skyobs/main.cpp DEPS dsaam::apps)
