# SPDX-License-Identifier: MIT
# A small, fast cloud mission for the tests: 2 UAVs, 40 s, a reduced planner budget.
mission: cloud_small
seed: 7
duration: 40
uavs: 2
planner: {random_samples: 20, spsa_iterations: 30}
wind_field:
  seed: 1
