#!/bin/bash
# SPDX-License-Identifier: MIT
# The kill campaign (ctest mission_cloud_kill: 3 trials per transport; `make test-campaign`:
# mission_cloud_kill_campaign, 10): `kill -9` of one node process of a cloud mission over LCM and over DDS, the
# seed picking the node and the time. Each trial: the command sees the death at once (its
# waitpid, not a peer timeout), exits non-zero naming the dead node first and the others
# as stopped because of it; every other node says why it stopped, naming the dead one; no
# process is left behind; no report is written; log.lcm holds every flow before a cut
# (partial.json), exactly as the mission run whole in process, and `skyobs replay` of it
# reproduces its models and plans.
#   cloud_kill_test.sh TOOLS HERE TRIALS TRANSPORT...
set -euo pipefail
TOOLS=$1
HERE=$2
TRIALS=$3
shift 3
WORK=$(mktemp -d /tmp/skyobs_cloud_kill.XXXXXX)
trap 'pkill -KILL -f "skyobs-node .*$WORK/" 2> /dev/null || true; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
REFERENCE_S=400  # [s] of simulation: the cuts come at most a few seconds of wall time in
for transport in "$@"; do
  for ((trial = 1; trial <= TRIALS; ++trial)); do
    h=$(((trial * 2654435761 + 40503) % 4294967296))  # the trial's seed: same node and time everywhere
    out=$WORK/$transport$trial
    "$TOOLS/skyobs" cloud --config "$HERE/cloud_small.yaml" --no-figures --out "$out" \
      --transport "$transport" --duration 3000 > /dev/null 2> "$out.err" &
    pid=$!
    for _ in $(seq 200); do
      [ "$(pgrep -f "skyobs-node .*$out/parts" | wc -l)" -ge 6 ] && break
      sleep 0.05
    done
    mapfile -t nodes < <(pgrep -af "skyobs-node .*$out/parts" | awk '{print $3}' | sort)
    [ ${#nodes[@]} -ge 6 ] || fail "$transport trial $trial: ${#nodes[@]} node processes started"
    victim=${nodes[h % ${#nodes[@]}]}
    delay_ms=$((200 + (h / 8) % 1800))
    sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
    vpid=$(pgrep -f "skyobs-node $victim .*$out/parts")
    t0=$(date +%s%N)
    kill -KILL "$vpid"
    set +e; wait "$pid"; rc=$?; set -e
    t1=$(date +%s%N)
    took_ms=$(((t1 - t0) / 1000000))
    echo "$transport trial $trial: kill -9 $victim after $delay_ms ms: exit $rc after $took_ms ms"
    err=$(cat "$out.err")
    [ "$rc" -ne 0 ] && [ "$rc" -ne 130 ] && [ "$rc" -ne 143 ] ||
      fail "exit $rc: $err"
    grep -q "node $victim failed (killed by signal 9 (Killed)); stopped because of it: " <<<"$err" ||
      fail "the command does not name $victim first: $err"
    for n in "${nodes[@]}"; do
      [ "$n" = "$victim" ] && continue
      grep -q "stopped because of it: .*\b$n\b" <<<"$err" || fail "$n not listed as stopped: $err"
      grep -q "skyobs node $n: stopped: node $victim failed (killed by signal 9 (Killed))" <<<"$err" ||
        fail "node $n does not say it stopped because $victim died: $err"
    done
    # Seen by the command's waitpid: within the stop grace (3 s), far below the peer
    # timeout (30 s) that is the only way the nodes themselves would notice.
    [ "$took_ms" -lt 15000 ] || fail "the death took $took_ms ms to end the mission"
    ! pgrep -f "skyobs-node .*$out/parts" > /dev/null || fail "a node process is left behind"
    [ ! -e "$out/report.json" ] || fail "a failed mission wrote a report"
    # The log of every flow before the cut (each node streamed its own): exactly the events
    # of the mission run whole in process, up to the cut.
    if [ -e "$out/partial.json" ]; then
      cut=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['stopped_at_s'])" "$out/partial.json")
      # One reference for every trial: the mission in process, longer than any cut.
      python3 -c "import sys; sys.exit(float(sys.argv[1]) >= $REFERENCE_S)" "$cut" ||
        fail "a cut at $cut s, past the $REFERENCE_S s reference"
      [ -e "$WORK/whole/log.lcm" ] ||
        "$TOOLS/skyobs" cloud --config "$HERE/cloud_small.yaml" --no-figures --out "$WORK/whole" \
          --duration "$REFERENCE_S" > /dev/null 2>&1 || fail "the in-process reference failed"
      python3 "$HERE/log_prefix_check.py" "$out/log.lcm" "$WORK/whole/log.lcm" "$cut" ||
        fail "the partial log is not the mission's log up to t = $cut s"
      # And a fresh ground station replays it: the same models and plans up to the cut.
      replayed=$("$TOOLS/skyobs" replay "$out/log.lcm" 2>&1 | tail -1)
      grep -q "^replay: identical: " <<<"$replayed" || fail "the partial log replays: $replayed"
      echo "  partial log: every flow before t = $cut s, as the mission's own; $replayed"
    else
      grep -q "no output written" <<<"$err" || fail "no partial log and no word of it: $err"
    fi
  done
done
echo "PASS: $TRIALS trial(s) per transport ($*)"
