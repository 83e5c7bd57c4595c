#!/bin/bash
# SPDX-License-Identifier: MIT
# skyobs cloud --transport dds (ctest mission_cloud_dds): one process per node over
# Cyclone DDS (loopback, a domain of its own per run) gives the log.lcm and report.json of the
# in-process run, byte for byte, also with two DDS missions at once on this machine.
set -euo pipefail
TOOLS=$1
HERE=$2
CONFIG=$HERE/cloud_small.yaml
WORK=$(mktemp -d /tmp/skyobs_cloud_dds.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cloud() { "$TOOLS/skyobs" cloud --config "$CONFIG" --no-figures "$@"; }
same() {  # same DIR_A DIR_B
  cmp "$1/log.lcm" "$2/log.lcm" || fail "log.lcm differs: $1 vs $2"
  cmp "$1/report.json" "$2/report.json" || fail "report.json differs: $1 vs $2"
}

echo "== in process"
cloud --out "$WORK/a" > /dev/null

echo "== over DDS, one process per node"
cloud --out "$WORK/d" --transport dds > "$WORK/d.out"
grep -q "^report: $WORK/d/report.json" "$WORK/d.out" || fail "no report line"
grep -q '"transport": "dds"' "$WORK/d/timing.json" || fail "timing.json does not say dds"
same "$WORK/a" "$WORK/d"

echo "== two DDS missions at once (domains of their own) and one in process"
cloud --out "$WORK/p1" --transport dds > /dev/null &
P1=$!
cloud --out "$WORK/p2" --transport dds > /dev/null &
P2=$!
cloud --out "$WORK/p3" --seed 8 > /dev/null &
P3=$!
wait $P1 && wait $P2 && wait $P3 || fail "a concurrent mission failed"
same "$WORK/a" "$WORK/p1"
same "$WORK/a" "$WORK/p2"
cmp -s "$WORK/a/report.json" "$WORK/p3/report.json" && fail "another seed gave the same report"

echo "== a domain out of range is refused, naming the option"
if cloud --out "$WORK/bad" --transport dds --dds-domain 231 > "$WORK/bad.out" 2>&1; then
  fail "--dds-domain 231 was accepted"
fi
grep -q "dds-domain" "$WORK/bad.out" || { cat "$WORK/bad.out"; fail "the option is not named"; }
echo "PASS"
