#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# DSAAM over LCM across hosts: three network namespaces (the test's own hosts) joined by
# veth pairs to a bridge in a fourth, nodes spread over them, LCM multicast with ttl=1
# that stays inside these namespaces. The digests must equal the in-process ones.
# Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN): without it, exits 77, which ctest reports as
# a skip, with the reason printed (never a silent pass).
#   multihost_lcm.sh SKYOBS_BINARY
set -euo pipefail
bin=${1:?usage: multihost_lcm.sh SKYOBS_BINARY}
tag="sk$$"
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

# Link-local addresses on links that exist only between these namespaces.
ip netns add "${tag}br"
ip netns exec "${tag}br" ip link add br0 type bridge
ip netns exec "${tag}br" ip link set br0 up
for h in 1 2 3; do
  ip netns add "${tag}h$h"
  ip link add v$h netns "${tag}h$h" type veth peer name p$h netns "${tag}br"
  ip netns exec "${tag}br" ip link set p$h master br0
  ip netns exec "${tag}br" ip link set p$h up
  ip netns exec "${tag}h$h" ip link set lo up
  ip netns exec "${tag}h$h" ip addr add 169.254.77.$h/24 dev v$h
  ip netns exec "${tag}h$h" ip link set v$h up
  ip netns exec "${tag}h$h" ip route add 224.0.0.0/4 dev v$h
done
url="udpm://239.255.76.67:$((20000 + $$ * 2654435761 % 30000))?ttl=1"

run_spread() {  # run_spread TOPOLOGY NODE... : node i on host (i mod 3) + 1
  local topo=$1; shift
  local i=0 pids=()
  for n in "$@"; do
    local h=$((i % 3 + 1))
    ip netns exec "${tag}h$h" "$bin" dsaam node "$n" $topo --transport lcm --lcm-url "$url" \
      --start-timeout 20 >"$work/$n.out" 2>"$work/$n.err" &
    pids+=($!)
    i=$((i + 1))
  done
  local rc=0
  for p in "${pids[@]}"; do wait "$p" || rc=1; done
  if [ $rc -ne 0 ]; then cat "$work"/*.err; return 1; fi
}

source "$(dirname "$0")/multihost_checks.sh"
[ $fail -eq 0 ] && echo "multi-host: 1 passed, 0 failed" || echo "multi-host: 0 passed, 1 failed"
exit $fail
