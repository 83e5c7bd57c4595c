#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A live run on this host, for the figures of docs/results/station.md: the firmware of each
# vehicle as a vehicle (`skyobs node firmware<i> --live`), the world (`skyobs node flight<i>
# --live`) and `skyobs station --live`, over LCM multicast with ttl=0 (it never leaves this
# host), for SECONDS of wall time; then the station's plan latency, CPU share, late and
# refused messages from its timing.json, and the replay of its log.
#   live_run.sh TOOLS_DIR MISSION SECONDS OUT_DIR [--link-key]
set -euo pipefail
TOOLS=${1:?usage: live_run.sh TOOLS_DIR MISSION SECONDS OUT_DIR [--link-key]}
MISSION=${2:?}
SECONDS_LIVE=${3:?}
OUT=${4:?}
S="$TOOLS/skyobs"
mkdir -p "$OUT"
url="udpm://239.255.76.73:$((20000 + $$ * 2654435761 % 30000))?ttl=0"
# The vehicles fly a minute longer than the station runs.
sed "s/^duration: .*/duration: $((SECONDS_LIVE + 60))/" "$MISSION" > "$OUT/mission.yaml"
uavs=$(awk '/^uavs:/ {print $2}' "$OUT/mission.yaml")
key=()
if [ "${5:-}" = "--link-key" ]; then
  rm -f "$OUT/key"
  "$S" link-key "$OUT/key" > /dev/null
  key=(--link-key "$OUT/key")
fi
pids=()
cleanup() { kill "${pids[@]}" 2>/dev/null || true; }
trap cleanup EXIT
for ((i = 0; i < uavs; i++)); do
  "$S" node "flight$i" --live --mission "$OUT/mission.yaml" --lcm-url "$url" --out "$OUT/parts" \
    > "$OUT/flight$i.out" 2>&1 &
  pids+=($!)
  "$S" node "firmware$i" --live --mission "$OUT/mission.yaml" --lcm-url "$url" "${key[@]}" \
    --out "$OUT/parts" > "$OUT/firmware$i.out" 2>&1 &
  pids+=($!)
done
"$S" station --mission "$OUT/mission.yaml" --live --lcm-url "$url" "${key[@]}" \
  --duration "$SECONDS_LIVE" --out "$OUT/station" > "$OUT/station.out" 2>&1
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$OUT/station/timing.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
lat, end = t["plan_latency_s"], t["plan_since_period_end_s"]
print("live run: %d vehicles, %.0f s, %s: %d fleet plans" % (
    t["uavs"], t["wall_s"], "signed" if t["signed"] else "unsigned", lat["n"]))
print("  plan latency (period's last message in -> plan on the wire): p50 %.3f s, p99 %.3f s, max %.3f s"
      % (lat["p50"], lat["p99"], lat["max"]))
print("  from the period's end: p50 %.3f s, p99 %.3f s; first slice at least %.3f s ahead when sent"
      % (end["p50"], end["p99"], t["first_slice_ahead_s"]))
print("  station CPU %.1f s in %.0f s: %.1f %% of one core (GP fit %.1f s, planning %.1f s)" % (
    t["cpu_s"], t["wall_s"], 100 * t["cpu_share"], t["gp_fit_s"], t["planning_s"]))
print("  messages taken %d, late %d, refused %s" % (
    sum(f["taken"] for f in t["flows"].values()), sum(f["late"] for f in t["flows"].values()),
    t["refused"] or "none"))
PY
"$S" replay "$OUT/station/log.lcm" --out "$OUT/replay"
