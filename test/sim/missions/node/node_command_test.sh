#!/bin/bash
# SPDX-License-Identifier: MIT
# skyobs node as users run it (ctest mission_node_cli): every node of the small cloud mission
# started by hand over LCM (ttl=0, a port of its own), its parts merged by
# `skyobs cloud --parts`, give the in-process log.lcm and report.json byte for byte; a node
# the mission has not, a crop mission, a missing part and a part of another mission are
# errors that name them. Paced (--realtime 20), the same bytes; a bad factor is an error. A
# node of another configuration is refused at the start barrier. The crop mission's camera
# and SLAM by hand and through `skyobs crop --transport lcm` give the in-process outputs.
set -euo pipefail
TOOLS=$1
CONFIG=$2
CROP=$3
WORK=$(mktemp -d /tmp/skyobs_node_cli.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
S="$TOOLS/skyobs"
URL="udpm://239.255.76.68:$((20000 + $$ * 2654435761 % 20000))?ttl=0"
NODES="flight0 flight1 firmware0 firmware1 mapper planner"

echo "== every node by hand, merged"
"$S" cloud --config "$CONFIG" --no-figures --out "$WORK/inproc" > /dev/null
pids=()
for n in $NODES; do
  "$S" node "$n" --mission "$CONFIG" --lcm-url "$URL" --out "$WORK/parts" > "$WORK/$n.out" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || fail "a node failed: $(cat "$WORK"/*.out)"; done
grep -q "^node planner: [0-9]* messages" "$WORK/planner.out" || fail "no planner line"
"$S" cloud --config "$CONFIG" --no-figures --parts "$WORK/parts" --out "$WORK/merged" > /dev/null
cmp "$WORK/inproc/log.lcm" "$WORK/merged/log.lcm" || fail "log.lcm differs"
cmp "$WORK/inproc/report.json" "$WORK/merged/report.json" || fail "report.json differs"

echo "== paced at 20x the wall clock: in process and node by node, the same bytes"
"$S" cloud --config "$CONFIG" --no-figures --realtime 20 --out "$WORK/paced" > /dev/null 2>&1
cmp "$WORK/inproc/log.lcm" "$WORK/paced/log.lcm" || fail "paced log.lcm differs"
cmp "$WORK/inproc/report.json" "$WORK/paced/report.json" || fail "paced report.json differs"
grep -q '"start_skew_ns"' "$WORK/paced/timing.json" || fail "no real-time figures in timing.json"
t0=$(date +%s%N)
"$S" cloud --config "$CONFIG" --no-figures --realtime 20 --transport lcm --out "$WORK/paced_lcm" \
  > /dev/null 2>&1
elapsed_ms=$(( ($(date +%s%N) - t0) / 1000000 ))
# 40 s of simulation at 20x take at least 2 s of wall time.
[ "$elapsed_ms" -ge 2000 ] || fail "a paced run took $elapsed_ms ms, under 40 s / 20"
cmp "$WORK/inproc/log.lcm" "$WORK/paced_lcm/log.lcm" || fail "paced log.lcm over LCM differs"
cmp "$WORK/inproc/report.json" "$WORK/paced_lcm/report.json" || fail "paced report over LCM differs"

echo "== a node killed: the others stopped at once, the dead one named first"
"$S" cloud --config "$CONFIG" --no-figures --realtime 2 --transport lcm --out "$WORK/kill" \
  > "$WORK/kill.out" 2>&1 &
cloud=$!
for _ in $(seq 100); do pgrep -f "skyobs-node firmware1 --mission $WORK/kill/" > /dev/null && break; sleep 0.1; done
sleep 2
pkill -9 -f "skyobs-node firmware1 --mission $WORK/kill/" || fail "no firmware1 process to kill"
t0=$(date +%s%N)
set +e; wait "$cloud"; rc=$?; set -e
stop_ms=$(( ($(date +%s%N) - t0) / 1000000 ))
[ $rc -ne 0 ] || fail "skyobs cloud succeeded with a node killed"
grep -q "node firmware1 failed (killed by signal 9" "$WORK/kill.out" ||
  fail "the dead node is not named first: $(cat "$WORK/kill.out")"
grep -q "stopped because of it: " "$WORK/kill.out" || fail "the others are not named: $(cat "$WORK/kill.out")"
[ "$stop_ms" -lt 5000 ] || fail "the run took $stop_ms ms to stop after the kill"
pgrep -f "skyobs-node .* --mission $WORK/kill/" && fail "node processes left behind"
echo "stopped $stop_ms ms after the kill"

echo "== the crop mission's nodes by hand, and skyobs crop over LCM: the in-process outputs"
C="--max-duration 2 --snapshot-every 3"
# shellcheck disable=SC2086
"$S" crop --config "$CROP" $C --no-figures --out "$WORK/crop_in" > /dev/null 2>&1
# shellcheck disable=SC2086
"$S" node camera --mission "$CROP" $C --lcm-url "$URL" --out "$WORK/crop_parts" \
  > "$WORK/camera.out" 2>&1 &
cam=$!
# shellcheck disable=SC2086
"$S" node slam --mission "$CROP" $C --lcm-url "$URL" --out "$WORK/crop_nodes" > "$WORK/slam.out" 2>&1 ||
  fail "the slam node failed: $(cat "$WORK/slam.out" "$WORK/camera.out")"
wait "$cam" || fail "the camera node failed: $(cat "$WORK/camera.out")"
grep -q "^node camera: [0-9]* messages" "$WORK/camera.out" || fail "no camera line"
[ -s "$WORK/crop_parts/camera.json" ] || fail "no camera.json"
# shellcheck disable=SC2086
"$S" crop --config "$CROP" $C --no-figures --transport lcm --out "$WORK/crop_lcm" > /dev/null 2>&1 ||
  fail "skyobs crop --transport lcm failed"
same_crop() {  # same_crop DIR: its outputs are the in-process run's (but the wall-time figure)
  for f in keyframes_slam.tum keyframes_truth.tum graph.json snapshots/snapshot_000.json; do
    cmp "$WORK/crop_in/$f" "$1/$f" || fail "$1/$f differs"
  done
  /usr/bin/python3 -c 'import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
a.pop("frames_per_second"); b.pop("frames_per_second")
sys.exit(a != b)' "$WORK/crop_in/report.json" "$1/report.json" || fail "$1/report.json differs"
}
same_crop "$WORK/crop_nodes"
same_crop "$WORK/crop_lcm"
# A camera of another seed would render other images: refused at the start barrier.
set +e
# shellcheck disable=SC2086
"$S" node camera --mission "$CROP" $C --seed 9 --lcm-url "$URL" --start-timeout 10 \
  --out "$WORK/x" > "$WORK/camera9.out" 2>&1 &
cam=$!
# shellcheck disable=SC2086
"$S" node slam --mission "$CROP" $C --lcm-url "$URL" --start-timeout 10 --out "$WORK/x" \
  > "$WORK/slam9.out" 2>&1
rc=$?
wait "$cam"; rc_cam=$?
set -e
[ $rc -ne 0 ] && [ $rc_cam -ne 0 ] || fail "a crop run of two seeds was not refused"
grep -q "was started from another configuration" "$WORK/camera9.out" "$WORK/slam9.out" ||
  fail "no configuration refusal: $(cat "$WORK/camera9.out" "$WORK/slam9.out")"

echo "== bad input"
expect() {  # expect PATTERN COMMAND...: fails with status 1 and PATTERN on stderr
  local pattern=$1; shift
  set +e; "$@" > "$WORK/err.out" 2>&1; local rc=$?; set -e
  [ $rc -eq 1 ] || fail "exit $rc, not 1: $*"
  grep -q -- "$pattern" "$WORK/err.out" || fail "no '$pattern' from $*: $(cat "$WORK/err.out")"
}
expect "has no node 'pilot'; its nodes: flight0, flight1, firmware0, firmware1, mapper, planner" \
  "$S" node pilot --mission "$CONFIG" --lcm-url "$URL"
expect "has no node 'pilot'; its nodes: camera, slam" "$S" node pilot --mission "$CROP" --lcm-url "$URL"
expect "realtime 0: expected a pacing factor > 0" "$S" node mapper --mission "$CONFIG" --realtime 0
expect "flying live (the live ground station is \`skyobs station --live\`)" \
  "$S" node mapper --live --mission "$CONFIG" --lcm-url "$URL"
expect "\-\-live needs \-\-lcm-url" "$S" node firmware0 --live --mission "$CONFIG"
expect "\-\-live runs at real time" "$S" node firmware0 --live --realtime 2 --mission "$CONFIG" --lcm-url "$URL"
expect "\-\-link-key signs the live link: give \-\-live too" \
  "$S" node firmware0 --link-key "$WORK/k" --mission "$CONFIG" --lcm-url "$URL"
expect "realtime fast: not a number" "$S" cloud --config "$CONFIG" --realtime fast --out "$WORK/x"
expect "/nonexistent.yaml: cannot be read" "$S" node mapper --mission /nonexistent.yaml
expect "no part of node 'flight0'" \
  "$S" cloud --config "$CONFIG" --no-figures --parts "$WORK/inproc" --out "$WORK/x"
# A part of a mission of another fleet size: its topology differs.
sed 's/^uavs: .*/uavs: 3/' "$CONFIG" > "$WORK/three.yaml"
expect "ran another mission (topology" \
  "$S" cloud --config "$WORK/three.yaml" --no-figures --parts "$WORK/parts" --out "$WORK/x"
# A node started from another configuration of the same mission (the topology does not
# show a seed) is refused at the start barrier, and so are its peers' runs.
echo "== a node of another configuration"
sed 's/^seed: .*/seed: 9/' "$CONFIG" > "$WORK/seed9.yaml"
pids=()
for n in $NODES; do
  file="$CONFIG"; [ "$n" = mapper ] && file="$WORK/seed9.yaml"
  "$S" node "$n" --mission "$file" --lcm-url "$URL" --start-timeout 10 --out "$WORK/mixed" \
    > "$WORK/mixed_$n.out" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do
  if wait "$p"; then fail "a node of a mixed run succeeded: $(cat "$WORK"/mixed_*.out)"; fi
done
grep -q "was started from another configuration" "$WORK"/mixed_*.out ||
  fail "no configuration refusal: $(cat "$WORK"/mixed_*.out)"
expect "ran another configuration of this mission" \
  "$S" cloud --config "$WORK/seed9.yaml" --no-figures --parts "$WORK/parts" --out "$WORK/x"
echo "PASS"
