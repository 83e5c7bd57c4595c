# SPDX-License-Identifier: MIT
# gs/mapper: WindMapper (retention over the shared training set, learning, snapshots) and
# its DSAAM wiring in a small system with three fake UAVs and a fake planner.
skyobs_add_test(mapper_node_test
  SOURCES wind_mapper_test.cpp mapper_node_test.cpp
  DEPS skyobs::mapper_node
  LABELS unit
  SANITIZED THREAD_SANITIZED)
