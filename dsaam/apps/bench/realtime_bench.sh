#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Figures of the real-time mode: how close to their wall deadlines paced runs perform their
# events, in process and over LCM, idle and beside CPU hogs, and whether the bits stay those
# of the unpaced run. Prints; asserts nothing but that the commands run (run-benchmarks
# --smoke calls it with small sizes). The planets emit 4.2 M messages per second of
# simulation, beyond what a small machine runs unpaced: at factor 1 they measure how the
# mode behaves behind the clock; the 1 kHz topology (kilohertz.yaml) is a load it keeps up
# with.
#   realtime_bench.sh BUILD_DIR [--smoke]
set -euo pipefail
build=${1:-build}
smoke=${2:-}
skyobs="$build/tools/skyobs"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
mission="$here/../../../launch/missions/cloud.yaml"
khz="$here/kilohertz.yaml"
port=$((20000 + ($$ * 2654435761 + 17) % 30000))  # pid hashed: runs started together get ports far apart
url="udpm://239.255.76.67:$port?ttl=0"
planets_stop=10000000 planets_lcm_stop=100000 cloud_s=60
[ "$smoke" = "--smoke" ] && { planets_stop=20000; planets_lcm_stop=2000; cloud_s=4; }
work=$(mktemp -d)
# The smoke run: 0.2 s of the 1 kHz topology instead of 1 s.
[ "$smoke" = "--smoke" ] && { sed 's/^stop: .*/stop: 200000/' "$khz" > "$work/khz.yaml"; khz="$work/khz.yaml"; }
hogs=()
cleanup() { for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$work"; }
trap cleanup EXIT
digest() { grep '^final state digest' "$1" || echo "no digest"; }
results() { grep '^node ' "$1" | md5sum | cut -c1-16; }
wall() { awk -v t0="$1" -v t1="$(date +%s%N)" 'BEGIN { printf "%.2f", (t1 - t0) / 1e9 }'; }
figures() { grep -E '^timing: (emitted|consumed|start skew)' "$1" | sed 's/^/  /' || true; }

echo "== real time: planets at factor 1 in process, $planets_stop ticks (us) of simulation"
t0=$(date +%s%N)
"$skyobs" dsaam planets --stop $planets_stop --realtime 1 > "$work/p.out" 2> "$work/p.err"
echo "wall $(wall "$t0") s; $(digest "$work/p.out"); $(grep -c 'behind the wall clock' "$work/p.err" || true) behind-the-clock warnings"
figures "$work/p.out"
echo "== real time: planets at factor 1 over LCM, one process per node, $planets_lcm_stop ticks"
t0=$(date +%s%N)
"$skyobs" dsaam planets --stop $planets_lcm_stop --realtime 1 --transport lcm --lcm-url "$url" \
  > "$work/pl.out" 2>&1
echo "wall $(wall "$t0") s; $(digest "$work/pl.out")"
figures "$work/pl.out"

"$skyobs" dsaam run "$khz" --executor single > "$work/kref.out"
echo "== real time: the 1 kHz topology ($(basename "$khz"), $(sed -n 's/^stop: //p' "$khz") us) at factor 1; unpaced results $(results "$work/kref.out")"
for how in "in process, threads:" "in process, single:--executor single" \
           "over LCM:--transport lcm --lcm-url $url"; do
  label=${how%%:*} args=${how#*:}
  # shellcheck disable=SC2086
  "$skyobs" dsaam run "$khz" --realtime 1 $args > "$work/k.out" 2>&1
  echo "$label: results $(results "$work/k.out")"
  figures "$work/k.out"
done

echo "== real time: the default cloud mission, $cloud_s s at factor 1, against the unpaced run"
"$skyobs" cloud --config "$mission" --duration "$cloud_s" --no-figures --out "$work/c0" > /dev/null 2>&1
t0=$(date +%s%N)
"$skyobs" cloud --config "$mission" --duration "$cloud_s" --no-figures --realtime 1 \
  --out "$work/c1" > "$work/c1.out" 2>&1
same() { cmp -s "$1" "$2" && echo equal || echo DIFFERENT; }
echo "wall $(wall "$t0") s (the command, report included); report.json" \
  "$(same "$work/c0/report.json" "$work/c1/report.json"), log.lcm $(same "$work/c0/log.lcm" "$work/c1/log.lcm")"
figures "$work/c1.out"

echo "== real time beside 2 busy-loop CPU hogs: the 1 kHz topology at factor 1"
for _ in 1 2; do (while :; do :; done) & hogs+=($!); done
"$skyobs" dsaam run "$khz" --realtime 1 --late-policy drop_late --late-tolerance-us 1000 \
  > "$work/d.out" 2>&1
echo "drop_late (tolerance 1 ms): results $(results "$work/d.out")"
figures "$work/d.out"
grep -E "skipped" "$work/d.out" | sed 's/^/  /' || true
"$skyobs" dsaam run "$khz" --realtime 1 > "$work/b.out" 2>&1
echo "block: results $(results "$work/b.out") (unpaced $(results "$work/kref.out"))"
figures "$work/b.out"
