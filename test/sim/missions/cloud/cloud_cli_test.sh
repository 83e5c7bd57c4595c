#!/bin/bash
# SPDX-License-Identifier: MIT
# skyobs cloud / replay / batch as users run them (ctest mission_cloud_cli):
#  - same seed, byte-identical log.lcm and report.json: twice in process, over LCM with one
#    process per node (ttl=0, a port of its own), and three missions at once on this machine;
#  - a replay of the recorded log reproduces its plans; a bad mission file names its key;
#  - a batch resumes and its runs equal single runs; bad input (counts, scenarios, mission,
#    folder, a folder of another mission's runs) stops it before any run; a run killed is
#    recorded in batch.json and the others go on; interrupted (SIGINT) it exits 130, marks
#    and stops its runs, writes no batch.json, and resumed gives the uninterrupted batch.json.
set -euo pipefail
TOOLS=$1
HERE=$2
CONFIG=$HERE/cloud_small.yaml
WORK=$(mktemp -d /tmp/skyobs_cloud_cli.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cloud() { "$TOOLS/skyobs" cloud --config "$CONFIG" --no-figures "$@"; }
same() {  # same DIR_A DIR_B
  cmp "$1/log.lcm" "$2/log.lcm" || fail "log.lcm differs: $1 vs $2"
  cmp "$1/report.json" "$2/report.json" || fail "report.json differs: $1 vs $2"
}

echo "== in process, twice"
cloud --out "$WORK/a" > "$WORK/a.out"
grep -q "^report: $WORK/a/report.json" "$WORK/a.out" || fail "no report line"
cloud --out "$WORK/b" --executor single > /dev/null
# lcm-logplayer reads the log and replays every event (on a port of our own, ttl=0).
events=$(sed -n 's/^log: .* (\([0-9]*\) events)$/\1/p' "$WORK/a.out")
[ -n "$events" ] || fail "no log line"
played=$(timeout 60 lcm-logplayer -v -s 100 -l "udpm://239.255.76.67:$((20000 + $$ * 2654435761 % 20000))?ttl=0" \
         "$WORK/a/log.lcm" | grep -c " Channel ")
[ "$played" -eq "$events" ] || fail "lcm-logplayer played $played of $events events"
same "$WORK/a" "$WORK/b"
for f in log.lcm report.json timing.json summary.txt mission.yaml; do
  [ -s "$WORK/a/$f" ] || fail "missing $f"
done
grep -q '"rmse_w"' "$WORK/a/report.json" || fail "report.json has no rmse_w"
grep -q '"wall_s"' "$WORK/a/report.json" && fail "report.json holds a wall time"

echo "== over LCM, one process per node"
cloud --out "$WORK/l" --transport lcm > /dev/null
same "$WORK/a" "$WORK/l"

echo "== over LCM, SIGTERM: every node stopped, none left behind, exit 143"
"$TOOLS/skyobs" cloud --config "$CONFIG" --no-figures --out "$WORK/lt" --transport lcm \
  --duration 3000 > /dev/null 2> "$WORK/lt.err" &  # not the function: $! must be skyobs'
pid=$!
for _ in $(seq 100); do pgrep -f "skyobs-node.*$WORK/lt/parts" > /dev/null && break; sleep 0.05; done
sleep 0.5
kill -TERM "$pid"
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" -eq 143 ] || fail "an interrupted mission exits $rc, not 143: $(cat "$WORK/lt.err")"
grep -q "interrupted (Terminated); stopped because of it: " "$WORK/lt.err" ||
  fail "no interruption line: $(cat "$WORK/lt.err")"
! pgrep -f "skyobs-node.*$WORK/lt/parts" > /dev/null || fail "a node of the interrupted mission is left"
[ ! -e "$WORK/lt/report.json" ] || fail "an interrupted mission wrote a report"
echo "== in process, SIGINT: exit 130, the log of the part flown (that of a mission of that duration), partial.json, no report"
"$TOOLS/skyobs" cloud --config "$CONFIG" --no-figures --out "$WORK/ii" --duration 3000 \
  > /dev/null 2> "$WORK/ii.err" &
pid=$!
for _ in $(seq 600); do grep -q "plan [3-9]/\|plan [1-9][0-9]" "$WORK/ii.err" && break; sleep 0.05; done
kill -INT "$pid"
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" -eq 130 ] || fail "an interrupted in-process mission exits $rc, not 130: $(cat "$WORK/ii.err")"
[ ! -e "$WORK/ii/report.json" ] || fail "an interrupted mission wrote a report"
grep -q '"partial": true' "$WORK/ii/partial.json" || fail "no partial.json"
grep -q '"exact": true' "$WORK/ii/partial.json" || fail "the cut is not exact: $(cat "$WORK/ii/partial.json")"
flown=$(sed -n 's/.*"stopped_at_s": \([0-9]*\).*/\1/p' "$WORK/ii/partial.json")
grep -q "interrupted (Interrupt) at t = $flown s of 3000 s" "$WORK/ii.err" || fail "no interruption line: $(cat "$WORK/ii.err")"
cloud --out "$WORK/iw" --duration "$flown" > /dev/null
cmp "$WORK/ii/log.lcm" "$WORK/iw/log.lcm" || fail "the partial log is not that of a $flown s mission"
echo "== over LCM, kill -9 of the command: its node processes end with it"
"$TOOLS/skyobs" cloud --config "$CONFIG" --no-figures --out "$WORK/lk" --transport lcm \
  --duration 3000 > /dev/null 2>&1 &
pid=$!
for _ in $(seq 100); do pgrep -f "skyobs-node.*$WORK/lk/parts" > /dev/null && break; sleep 0.05; done
sleep 0.5
kill -KILL "$pid"
for _ in $(seq 40); do pgrep -f "skyobs-node.*$WORK/lk/parts" > /dev/null || break; sleep 0.05; done
! pgrep -f "skyobs-node.*$WORK/lk/parts" > /dev/null || fail "nodes outlived their killed command"

echo "== three missions at once (two in process, one over LCM)"
cloud --out "$WORK/p1" > /dev/null &
P1=$!
cloud --out "$WORK/p2" --transport lcm > /dev/null &
P2=$!
cloud --out "$WORK/p3" > /dev/null &
P3=$!
wait $P1 && wait $P2 && wait $P3 || fail "a concurrent mission failed"
for d in p1 p2 p3; do same "$WORK/a" "$WORK/$d"; done

echo "== replay"
"$TOOLS/skyobs" replay "$WORK/a/log.lcm" --out "$WORK/r" | tee "$WORK/r.out"
grep -q "^replay: identical" "$WORK/r.out" || fail "replay not identical"
# Against another mission's config (other seed: other planner draws), plans must differ.
sed 's/^seed: 7/seed: 8/' "$CONFIG" > "$WORK/other.yaml"
set +e
"$TOOLS/skyobs" replay "$WORK/a/log.lcm" --config "$WORK/other.yaml" --out "$WORK/r2" > "$WORK/r2.out"
rc=$?
set -e
[ $rc -eq 1 ] || fail "replay against another seed exited $rc, expected 1"
grep -q "DIFFERENT" "$WORK/r2.out" || fail "replay did not name a difference"
cat "$WORK/r2.out"

echo "== bad mission files"
printf 'uavs: 3\nplaner: {dt: 1}\nwind_field: {seed: 1}\n' > "$WORK/bad.yaml"
set +e
"$TOOLS/skyobs" cloud --config "$WORK/bad.yaml" --out "$WORK/bad" > "$WORK/bad.out" 2>&1
rc=$?
set -e
[ $rc -ne 0 ] || fail "a bad key was accepted"
grep -q "bad.yaml: planer: unknown key" "$WORK/bad.out" || { cat "$WORK/bad.out"; fail "bad key not named"; }
"$TOOLS/skyobs" cloud --config "$WORK/missing.yaml" > "$WORK/miss.out" 2>&1 && fail "a missing file was accepted"
grep -q "missing.yaml: cannot read" "$WORK/miss.out" || fail "missing file not named"

echo "== batch, resumable"
"$TOOLS/skyobs" batch --config "$CONFIG" --runs 1 --scenarios all,no-energy --jobs 2 \
  --out "$WORK/batch" --no-figures > "$WORK/batch.out"
[ -s "$WORK/batch/batch.json" ] || fail "no batch.json"
grep -q "no-energy" "$WORK/batch/summary.txt" || fail "batch summary lacks a scenario"
cloud --out "$WORK/s1" --scenario no-energy --seed 1 > /dev/null
cmp "$WORK/s1/report.json" "$WORK/batch/no-energy/seed-1/report.json" || fail "batch run differs"
"$TOOLS/skyobs" batch --config "$CONFIG" --runs 1 --scenarios all,no-energy --jobs 2 \
  --out "$WORK/batch" --no-figures > "$WORK/batch2.out" 2> "$WORK/batch2.err"
grep -q "2 already done" "$WORK/batch2.err" || { cat "$WORK/batch2.err"; fail "batch did not resume"; }
grep -q "^PASS 'all' uses\|^MISS 'all' uses" "$WORK/batch/summary.txt" || fail "no saving line"
# The results page from the folder: the thesis' comparison, the command and the machine.
mkdir "$WORK/results"
"$HERE/../../../../tools/cloud-results" "$WORK/batch" "$WORK/results/cloud.md" > /dev/null
grep -q "^| box RMSE w at the end \[m/s\] (1.18) | no-energy lowest | " "$WORK/results/cloud.md" ||
  fail "no box RMSE row in cloud.md"
grep -q "^- Batch: \`skyobs batch --config .* --runs 1 " "$WORK/results/cloud.md" || fail "no command in cloud.md"
grep -q "^- Machine: .* cores" "$WORK/results/cloud.md" || fail "no machine in cloud.md"

echo "== batch: bad input stops it before any run, naming what and where"
bad_batch() {  # bad_batch EXPECTED_TEXT ARGS...: fails naming EXPECTED_TEXT, starts no run
  local says=$1; shift
  set +e; "$TOOLS/skyobs" batch --no-figures "$@" > "$WORK/bb.out" 2>&1; local rc=$?; set -e
  [ "$rc" -ne 0 ] || fail "batch $* was accepted"
  grep -qF -- "$says" "$WORK/bb.out" || fail "batch $*: no '$says' in: $(cat "$WORK/bb.out")"
  ! grep -q "^batch: .* runs" "$WORK/bb.out" || fail "batch $* started: $(cat "$WORK/bb.out")"
}
bad_batch "--runs: 0: expected at least 1 run per scenario" --config "$CONFIG" --runs 0 --out "$WORK/bb"
bad_batch "--runs: 'x': not a whole number" --config "$CONFIG" --runs x --out "$WORK/bb"
bad_batch "--jobs: -1: expected at least 1 mission at once" --config "$CONFIG" --jobs -1 --out "$WORK/bb"
bad_batch "scenario 'bogus', expected all, no-info or no-energy" --config "$CONFIG" \
  --scenarios all,bogus --out "$WORK/bb"
bad_batch "--scenarios 'all,all': 'all' twice" --config "$CONFIG" --scenarios all,all --out "$WORK/bb"
bad_batch "command line: duration" --config "$CONFIG" --duration -5 --out "$WORK/bb"
bad_batch "missing.yaml: cannot read" --config "$WORK/missing.yaml" --out "$WORK/bb"
[ ! -e "$WORK/bb" ] || fail "a refused batch made its folder"
touch "$WORK/a_file"
bad_batch "--out $WORK/a_file/batch: cannot create the folder" --config "$CONFIG" --out "$WORK/a_file/batch"
# The folder of the batch above holds runs of another duration: resuming would mix them.
bad_batch "$WORK/batch/all/seed-1/mission.yaml: the folder holds a run of another mission (line" \
  --config "$CONFIG" --runs 1 --scenarios all,no-energy --duration 77 --out "$WORK/batch"
cmp "$WORK/s1/report.json" "$WORK/batch/no-energy/seed-1/report.json" || fail "a refused batch changed a run"

echo "== batch: a run that fails is recorded with its error, the others go on"
"$TOOLS/skyobs" batch --config "$CONFIG" --runs 2 --scenarios all --jobs 1 --duration 100 \
  --no-figures --out "$WORK/bfail" > "$WORK/bfail.out" 2> "$WORK/bfail.err" &
pid=$!
for _ in $(seq 200); do
  victim=$(pgrep -f "skyobs-cloud.*$WORK/bfail/all/seed-1" || true)
  [ -n "$victim" ] && break
  sleep 0.05
done
[ -n "$victim" ] || fail "the first run of the batch never started"
kill -9 $victim
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" -eq 1 ] || fail "a batch with a failed run exits $rc, not 1: $(cat "$WORK/bfail.err")"
[ -s "$WORK/bfail/all/seed-2/report.json" ] || fail "the batch did not go on after a failed run"
python3 - "$WORK/bfail/batch.json" <<'PY' || fail "batch.json does not record the failed run"
import json, sys
s = json.load(open(sys.argv[1]))["all"]
assert s["runs"] == 1, s["runs"]
assert [f["seed"] for f in s["failed"]] == [1], s["failed"]
assert s["failed"][0]["error"].startswith("killed by signal 9"), s["failed"][0]
PY
grep -q "runs   1 (1 failed)" "$WORK/bfail/summary.txt" || fail "the summary does not count the failed run"
grep -q "seed-1/cloud.log: killed by signal 9" "$WORK/bfail.err" || fail "no failed run named: $(cat "$WORK/bfail.err")"

echo "== batch interrupted (SIGINT) and resumed: the batch.json of one never interrupted"
long=(--config "$CONFIG" --runs 2 --scenarios all --jobs 2 --duration 100 --no-figures)
"$TOOLS/skyobs" batch "${long[@]}" --out "$WORK/bref" > /dev/null 2>&1
"$TOOLS/skyobs" batch "${long[@]}" --out "$WORK/bint" > /dev/null 2> "$WORK/bint.err" &
pid=$!
for _ in $(seq 100); do [ -e "$WORK/bint/all/seed-2/cloud.log" ] && break; sleep 0.05; done
kill -INT "$pid"
set +e; wait "$pid"; rc=$?; set -e
[ "$rc" -eq 130 ] || fail "an interrupted batch exits $rc, not 130: $(cat "$WORK/bint.err")"
grep -q "^batch: interrupted (Interrupt): 0 of 2 runs done, 2 stopped" "$WORK/bint.err" ||
  fail "no interruption line: $(cat "$WORK/bint.err")"
[ ! -e "$WORK/bint/batch.json" ] || fail "an interrupted batch wrote a batch.json"
[ ! -e "$WORK/bint/all/seed-1/report.json" ] || fail "an interrupted run has a report.json"
grep -q "^batch: interrupted" "$WORK/bint/all/seed-1/cloud.log" || fail "the stopped run is not marked"
sleep 0.2
! pgrep -f "skyobs-cloud.*$WORK/bint" > /dev/null || fail "a run of the interrupted batch is left"
"$TOOLS/skyobs" batch "${long[@]}" --out "$WORK/bint" > /dev/null 2>&1 || fail "the resumed batch failed"
cmp "$WORK/bref/batch.json" "$WORK/bint/batch.json" || fail "the resumed batch's batch.json differs"
echo "PASS"
