#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# DSAAM over Cyclone DDS across hosts: three network namespaces (the test's own hosts)
# joined by veth pairs to a bridge in a fourth; each node's Cyclone uses only its host's
# veth and discovers the three hosts by unicast (no multicast). The results must equal the
# in-process ones. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN): without it, exits 77, which
# ctest reports as a skip, with the reason printed (never a silent pass).
#   multihost_dds.sh SKYOBS_BINARY
set -euo pipefail
bin=${1:?usage: multihost_dds.sh SKYOBS_BINARY}
tag="sd$$"
work=$(mktemp -d)
if ! command -v ip >/dev/null || ! ip netns add "${tag}probe" 2>"$work/err"; then
  echo "SKIPPED: multi-host test needs 'ip netns' with root privileges: $(cat "$work/err" 2>/dev/null)"
  exit 77
fi
ip netns del "${tag}probe"

cleanup() {
  for ns in $(ip netns list | awk '{print $1}' | grep "^${tag}" || true); do ip netns del "$ns"; done
  rm -rf "$work"
}
trap cleanup EXIT

# Private addresses on links that exist only between these namespaces.
ip netns add "${tag}br"
ip netns exec "${tag}br" ip link add br0 type bridge
ip netns exec "${tag}br" ip link set br0 up
for h in 1 2 3; do
  ip netns add "${tag}h$h"
  ip link add v$h netns "${tag}h$h" type veth peer name p$h netns "${tag}br"
  ip netns exec "${tag}br" ip link set p$h master br0
  ip netns exec "${tag}br" ip link set p$h up
  ip netns exec "${tag}h$h" ip link set lo up
  ip netns exec "${tag}h$h" ip addr add 10.231.77.$h/24 dev v$h
  ip netns exec "${tag}h$h" ip link set v$h up
done
run=0

run_spread() {  # run_spread "WORKLOAD ARGS" NODE... : node i on host (i mod 3) + 1
  local workload=$1; shift
  local domain=$(( ($$ + 37 * run) % 231 )) i=0 pids=()
  run=$((run + 1))
  for n in "$@"; do
    local h=$((i % 3 + 1))
    ip netns exec "${tag}h$h" "$bin" dsaam node "$n" $workload --transport dds \
      --dds-domain $domain --dds-interface v$h --dds-peer 10.231.77.1 --dds-peer 10.231.77.2 \
      --dds-peer 10.231.77.3 --start-timeout 20 >"$work/$n.out" 2>"$work/$n.err" &
    pids+=($!)
    i=$((i + 1))
  done
  local rc=0
  for p in "${pids[@]}"; do wait "$p" || rc=1; done
  if [ $rc -ne 0 ]; then cat "$work"/*.err; return 1; fi
}

source "$(dirname "$0")/multihost_checks.sh"
[ $fail -eq 0 ] && echo "multi-host dds: 1 passed, 0 failed" || echo "multi-host dds: 0 passed, 1 failed"
exit $fail
