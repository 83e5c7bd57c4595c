#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The cloud mission across two hosts in real time: two network namespaces the test creates,
# joined by a veth pair, the firmware processes on one (the aircraft) and the rest on the
# other (simulator and ground station), every node `skyobs node` over LCM multicast with
# ttl=1 (it never leaves these namespaces), paced at factor 1 for 30 s of simulation. The
# merged log.lcm and report.json must equal the unpaced in-process run's bytes.
# Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN): without it, exits 77, which ctest reports as a
# skip, with the reason printed (never a silent pass).
#   multihost_cloud.sh TOOLS_DIR SMALL_CLOUD_MISSION
set -euo pipefail
TOOLS=${1:?usage: multihost_cloud.sh TOOLS_DIR MISSION}
CONFIG=${2:?usage: multihost_cloud.sh TOOLS_DIR MISSION}
S="$TOOLS/skyobs"
tag="skc$$"
work=$(mktemp -d /tmp/skyobs_multihost_cloud.XXXXXX)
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
fail() { echo "FAIL: $*" >&2; exit 1; }

# Two hosts on one link-local wire.
ip netns add "${tag}air"
ip netns add "${tag}gnd"
ip link add va netns "${tag}air" type veth peer name vg netns "${tag}gnd"
for h in air:va:1 gnd:vg:2; do
  IFS=: read -r ns dev n <<< "$h"
  ip netns exec "${tag}$ns" ip link set lo up
  ip netns exec "${tag}$ns" ip addr add 169.254.78.$n/24 dev "$dev"
  ip netns exec "${tag}$ns" ip link set "$dev" up
  ip netns exec "${tag}$ns" ip route add 224.0.0.0/4 dev "$dev"
done
url="udpm://239.255.76.69:$((20000 + $$ * 2654435761 % 30000))?ttl=1"

sed 's/^duration: .*/duration: 30/' "$CONFIG" > "$work/mission.yaml"
"$S" cloud --config "$work/mission.yaml" --no-figures --out "$work/inproc" > /dev/null 2>&1 ||
  fail "the in-process run failed"

t0=$(date +%s%N)
pids=()
for n in flight0 flight1 firmware0 firmware1 mapper planner; do
  case $n in firmware*) ns=air ;; *) ns=gnd ;; esac
  ip netns exec "${tag}$ns" "$S" node "$n" --mission "$work/mission.yaml" --lcm-url "$url" \
    --realtime 1 --start-timeout 20 --out "$work/parts" > "$work/$n.out" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || fail "a node failed: $(cat "$work"/*.out)"; done
wall_ms=$(( ($(date +%s%N) - t0) / 1000000 ))
[ "$wall_ms" -ge 30000 ] || fail "30 s of simulation at factor 1 took $wall_ms ms"
"$S" cloud --config "$work/mission.yaml" --no-figures --parts "$work/parts" --out "$work/merged" \
  > /dev/null 2>&1 || fail "the merge failed"
cmp "$work/inproc/log.lcm" "$work/merged/log.lcm" || fail "log.lcm differs across hosts"
cmp "$work/inproc/report.json" "$work/merged/report.json" || fail "report.json differs across hosts"
# The figures of the record: wall time, and each node's late messages and start lateness.
late=$(cat "$work"/*.out | grep "^timing: node" | grep -c " late=[1-9]" || true)
echo "multi-host cloud: 2 hosts, 6 nodes, 30 s at factor 1 in $wall_ms ms, bytes equal;" \
  "node flows with late events: $late of $(cat "$work"/*.out | grep -c "^timing: node")"
grep -h "timing:" "$work"/*.out | sort | uniq -c | head -20 || true
echo "PASS"
