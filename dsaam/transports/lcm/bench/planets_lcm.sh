#!/bin/bash
# SPDX-License-Identifier: MIT
# The planets benchmark over LCM, one process per node: median messages/s of RUNS runs
# for each setting, with the 1-minute load average before each run (the figure depends on
# what else the machine does: run it quiet).
#   dsaam/transports/lcm/bench/planets_lcm.sh BUILD/tools/skyobs [RUNS] [-- extra args]
set -euo pipefail
skyobs=${1:?usage: planets_lcm.sh path/to/skyobs [runs] [-- extra planets args]}
runs=${2:-3}
shift $(( $# >= 2 ? 2 : 1 ))
[[ ${1:-} == -- ]] && shift
extra=("$@")
settings=(
  "--transport lcm"
  "--transport lcm --queue 16"
  "--transport lcm --lcm-url mpudpm://239.255.76.67:7667?ttl=0"
  "--transport lcm --queue 16 --lcm-url mpudpm://239.255.76.67:7667?ttl=0"
)
for s in "${settings[@]}"; do
  rates=() loads=() digest=
  for ((i = 0; i < runs; ++i)); do
    loads+=("$(cut -d' ' -f1 /proc/loadavg)")
    # shellcheck disable=SC2086
    out=$("$skyobs" dsaam planets $s "${extra[@]}" 2>/dev/null)
    rates+=("$(sed -n 's/^messages\/s: //p' <<<"$out")")
    d=$(sed -n 's/^final state digest: //p' <<<"$out")
    [[ -z $digest || $d == "$digest" ]] || { echo "digest changed: $digest then $d" >&2; exit 1; }
    digest=$d
    acks=$(sed -n 's/.*acks_per_message=\([0-9.]*\).*/\1/p' <<<"$out")
  done
  median=$(printf '%s\n' "${rates[@]}" | sort -n | sed -n "$(( (runs + 1) / 2 ))p")
  printf '%-75s median %6s msg/s  runs %s  load %s  acks/msg %s  digest %s\n' "$s" "$median" \
    "${rates[*]}" "${loads[*]}" "${acks:-?}" "$digest"
done
