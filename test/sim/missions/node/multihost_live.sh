#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The live ground station against the firmware as vehicles, on three hosts: network
# namespaces the test creates, joined by a bridge. The three `skyobs node firmware<i> --live`
# processes on one (the aircraft), the world (`skyobs node flight<i> --live`, paced at 1) on
# another, `skyobs station --live` on the third, for 60 s of wall time over LCM multicast with
# ttl=1 (it never leaves these namespaces). Every vehicle must receive at least 5 plans and
# fly them (its states follow each plan's turn radii, checked in the station's log), and the
# station's log must replay bit for bit. With a link key on every end, signed.
# Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN): without it, exits 77, which ctest reports as a
# skip, with the reason printed (never a silent pass).
#   multihost_live.sh TOOLS_DIR MISSION FLOWN_CHECK
set -euo pipefail
TOOLS=${1:?usage: multihost_live.sh TOOLS_DIR MISSION FLOWN_CHECK}
CONFIG=${2:?usage: multihost_live.sh TOOLS_DIR MISSION FLOWN_CHECK}
CHECK=${3:?usage: multihost_live.sh TOOLS_DIR MISSION FLOWN_CHECK}
S="$TOOLS/skyobs"
SECONDS_LIVE=${SKYOBS_LIVE_SECONDS:-60}
tag="skl$$"
work=$(mktemp -d /tmp/skyobs_multihost_live.XXXXXX)
if ! command -v ip >/dev/null || ! ip netns add "${tag}probe" 2>"$work/err"; then
  echo "SKIPPED: multi-host test needs 'ip netns' with root privileges: $(cat "$work/err" 2>/dev/null)"
  rm -rf "$work"
  exit 77
fi
ip netns del "${tag}probe"
cleanup() {
  kill $(jobs -p) 2>/dev/null || true
  for ns in $(ip netns list | awk '{print $1}' | grep "^${tag}" || true); do ip netns del "$ns"; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; tail -n 5 "$work"/*.out >&2 || true; exit 1; }

# Three hosts on one link-local switch (a bridge in a fourth namespace).
ip netns add "${tag}sw"
ip netns exec "${tag}sw" ip link add swbr type bridge
ip netns exec "${tag}sw" sh -c 'echo 0 > /sys/class/net/swbr/bridge/multicast_snooping' 2>/dev/null || true
ip netns exec "${tag}sw" ip link set swbr up
n=1
for h in air world gnd; do
  ip netns add "${tag}$h"
  ip link add "e$h" netns "${tag}$h" type veth peer name "p$h" netns "${tag}sw"
  ip netns exec "${tag}sw" ip link set "p$h" master swbr up
  ip netns exec "${tag}$h" ip link set lo up
  ip netns exec "${tag}$h" ip addr add "169.254.79.$n/24" dev "e$h"
  ip netns exec "${tag}$h" ip link set "e$h" up
  ip netns exec "${tag}$h" ip route add 224.0.0.0/4 dev "e$h"
  n=$((n + 1))
done
url="udpm://239.255.76.70:$((20000 + $$ * 2654435761 % 30000))?ttl=1"
cp "$CONFIG" "$work/mission.yaml"
"$S" link-key "$work/key" > /dev/null

pids=()
for i in 0 1 2; do
  ip netns exec "${tag}world" "$S" node "flight$i" --live --mission "$work/mission.yaml" \
    --lcm-url "$url" --start-timeout 20 --out "$work/parts" > "$work/flight$i.out" 2>&1 &
  pids+=($!)
  ip netns exec "${tag}air" "$S" node "firmware$i" --live --mission "$work/mission.yaml" \
    --lcm-url "$url" --link-key "$work/key" --start-timeout 20 --out "$work/parts" \
    > "$work/firmware$i.out" 2>&1 &
  pids+=($!)
done
t0=$(date +%s%N)
ip netns exec "${tag}gnd" "$S" station --mission "$work/mission.yaml" --live --lcm-url "$url" \
  --link-key "$work/key" --out "$work/station" > "$work/station.out" 2>&1 &
station=$!
sleep "$SECONDS_LIVE"
kill -INT "$station"
wait "$station" || fail "the station failed"
wall_ms=$(( ($(date +%s%N) - t0) / 1000000 ))
# The vehicles fly on without a station; they are not what is checked.
kill "${pids[@]}" 2>/dev/null || true
wait 2>/dev/null || true

grep -q "^station: stopping at" "$work/station.out" || fail "SIGINT did not stop the station cleanly"
[ -s "$work/station/log.lcm" ] && [ -s "$work/station/timing.json" ] || fail "no log or timing"
"$CHECK" "$work/station/log.lcm" 3 5 | tee "$work/flown.out" || fail "the vehicles did not fly the plans"
# The firmware names the first plan it refuses of each kind: none may be refused.
! grep -h "refused" "$work"/firmware*.out || fail "a vehicle refused a plan"
"$S" replay "$work/station/log.lcm" --out "$work/replay" | tee "$work/replay.out" ||
  fail "the live log does not replay"
grep -q "^replay: identical" "$work/replay.out" || fail "the replay differs"
python3 - "$work/station/timing.json" <<'PY' || fail "timing.json"
import json, sys
t = json.load(open(sys.argv[1]))
assert t["signed"], "the link is not signed"
assert not t["refused"].get("unsigned") and not t["refused"].get("wrong_key"), t["refused"]
lat = t["plan_latency_s"]
assert lat["n"] >= 5, lat
assert t["first_slice_ahead_s"] > 0, "a plan's first slice was in the past when sent"
print("live: plan latency p50 %.2f s p99 %.2f s over %d plans, first slice >= %.2f s ahead, "
      "station CPU %.1f %%, late %d, refused %s" % (
      lat["p50"], lat["p99"], lat["n"], t["first_slice_ahead_s"], 100 * t["cpu_share"],
      sum(f["late"] for f in t["flows"].values()), t["refused"] or "none"))
PY
echo "multi-host live: 3 hosts, 3 vehicles + world + station for $wall_ms ms of wall time"
grep -h "^station: t=.* |" "$work/station.out" | tail -n 1
echo "PASS"
