#!/bin/bash
# SPDX-License-Identifier: MIT
# skyobs station as users run it (ctest station_cli): each bad input (no --live, a mission
# file that is not the cloud mission's, --uavs out of range, a missing, malformed or
# group-readable key, a URL that cannot be opened) is an error naming it, before anything
# starts (no output folder); SIGTERM ends a live run cleanly, its log, timing and mission
# written, and the log replays.
set -euo pipefail
TOOLS=$1
CONFIG=$2
CROP=$3
WORK=$(mktemp -d /tmp/skyobs_station_cli.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
S="$TOOLS/skyobs"
URL="udpm://239.255.76.72:$((20000 + $$ * 2654435761 % 20000))?ttl=0"

expect() {  # expect PATTERN COMMAND...: fails with status 2, PATTERN on stderr, no output
  local pattern=$1; shift
  set +e; "$@" > "$WORK/err.out" 2>&1; local rc=$?; set -e
  [ $rc -eq 2 ] || fail "exit $rc, not 2: $* ($(cat "$WORK/err.out"))"
  grep -q -- "$pattern" "$WORK/err.out" || fail "no '$pattern' from $*: $(cat "$WORK/err.out")"
  [ ! -e "$WORK/out" ] || fail "$* wrote an output before failing"
}
run() { "$S" station --mission "$CONFIG" --lcm-url "$URL" --out "$WORK/out" "$@"; }
expect "give --live" run
expect "wind_field: missing section" "$S" station --mission "$CROP" --live --lcm-url "$URL" --out "$WORK/out"
expect "nowhere.yaml" "$S" station --mission "$WORK/nowhere.yaml" --live --lcm-url "$URL" --out "$WORK/out"
expect "\-\-uavs 0: expected 1..16" run --live --uavs 0
expect "\-\-uavs 17: expected 1..16" run --live --uavs 17
expect "no.key" run --live --link-key "$WORK/no.key"
echo "not a key" > "$WORK/bad.key"; chmod 600 "$WORK/bad.key"
expect "bad.key" run --live --link-key "$WORK/bad.key"
"$S" link-key "$WORK/open.key" > /dev/null; chmod 640 "$WORK/open.key"
expect "open.key" run --live --link-key "$WORK/open.key"
expect "cannot be opened" "$S" station --mission "$CONFIG" --live --lcm-url "udpm://300.0.0.1:7667" --out "$WORK/out"
expect "plan lead" run --live --plan-lead 20

echo "== SIGTERM ends a run cleanly"
"$S" station --mission "$CONFIG" --live --lcm-url "$URL" --uavs 2 --out "$WORK/run" > "$WORK/run.out" 2>&1 &
pid=$!
sleep 2
kill -TERM "$pid"
wait "$pid" || fail "the station did not end cleanly on SIGTERM: $(cat "$WORK/run.out")"
grep -q "^station: stopping at t=" "$WORK/run.out" || fail "no stop line: $(cat "$WORK/run.out")"
for f in log.lcm timing.json mission.yaml; do [ -s "$WORK/run/$f" ] || fail "no $f"; done
grep -q '"stop_s"' "$WORK/run/timing.json" || fail "timing.json incomplete"
"$S" replay "$WORK/run/log.lcm" --out "$WORK/replay" | grep -q "^replay: identical" ||
  fail "the log of a stopped run does not replay"
echo "PASS"
