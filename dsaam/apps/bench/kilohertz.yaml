# SPDX-License-Identifier: MIT
# A workload real time can keep up with, for the lateness figures of the real-time mode
# (docs/results/dsaam.md): three nodes, flows at 0.5-2 kHz with a variable period and an
# observation flow, 1 s of simulation.
#   build/tools/skyobs dsaam run dsaam/apps/bench/kilohertz.yaml --realtime 1
stop: 1000000
nodes: [{name: a}, {name: b}, {name: c}]
flows:
  - {name: a/x, from: a, to: [b, c], period: 1000}
  - {name: b/x, from: b, to: [a], period: [500, 1500]}
  - {name: c/x, from: c, to: [a, b], period: 2000, type: obs}
