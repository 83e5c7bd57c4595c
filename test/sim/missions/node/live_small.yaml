# SPDX-License-Identifier: MIT
# The live tests' mission: three vehicles, a plan every 5 s, a reduced planner budget. The
# vehicles fly its duration; the station runs for what the test gives it.
mission: live_small
seed: 7
duration: 90
uavs: 3
planner: {replan_period: 5, random_samples: 20, spsa_iterations: 30}
wind_field:
  seed: 1
