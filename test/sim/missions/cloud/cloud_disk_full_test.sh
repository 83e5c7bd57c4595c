#!/bin/bash
# SPDX-License-Identifier: MIT
# A full disk (ctest mission_cloud_disk_full): `skyobs cloud --out` on a small tmpfs, in a
# mount namespace of the test's own (root needed; a loud skip, 77, otherwise). The command
# fails naming the file and "No space left on device"; nothing half-written is left, under
# its name or a temporary one; no report.json. Then a tmpfs that holds the log but not
# the rest: the log is whole (lcm-logplayer reads every event) and still no report.
set -euo pipefail
TOOLS=$1
HERE=$2
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root for a tmpfs in a mount namespace" >&2; exit 77; }
command -v unshare > /dev/null || { echo "SKIP: no unshare" >&2; exit 77; }
WORK=$(mktemp -d /tmp/skyobs_disk_full.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/probe"
unshare -m bash -c "mount -t tmpfs -o size=64k tmpfs '$WORK/probe'" 2> /dev/null ||
  { echo "SKIP: cannot mount a tmpfs in a mount namespace here" >&2; exit 77; }
fail() { echo "FAIL: $*" >&2; exit 1; }
# run SIZE: the mission on a tmpfs of SIZE; its stderr and status in $WORK/SIZE.{err,rc}, and
# what the tmpfs held, listed with sizes, in $WORK/SIZE.ls.
run() {
  unshare -m bash -c "
    mkdir -p '$WORK/mnt' && mount -t tmpfs -o size=$1 tmpfs '$WORK/mnt' &&
    { '$TOOLS/skyobs' cloud --config '$HERE/cloud_small.yaml' --no-figures --out '$WORK/mnt/out' \
        > /dev/null 2> '$WORK/$1.err'; echo \$? > '$WORK/$1.rc'; } ;
    find '$WORK/mnt' -type f -printf '%f %s\n' | sort > '$WORK/$1.ls'
    [ -f '$WORK/mnt/out/log.lcm' ] && cp '$WORK/mnt/out/log.lcm' '$WORK/$1.log.lcm' || true"
}
echo "== 64 KiB: the log does not fit"
run 64k
[ "$(cat "$WORK/64k.rc")" -ne 0 ] || fail "a full disk exits 0"
grep -q "log.lcm.*No space left on device" "$WORK/64k.err" || fail "no clear error: $(cat "$WORK/64k.err")"
! grep -q "\.tmp \|report.json\|log.lcm" "$WORK/64k.ls" || fail "left behind: $(cat "$WORK/64k.ls")"
echo "== room for the log, not for the report"
"$TOOLS/skyobs" cloud --config "$HERE/cloud_small.yaml" --no-figures --out "$WORK/whole" > /dev/null 2>&1
pages() { echo $(( ($(stat -c %s "$1") + 4095) / 4096 )); }
kb=$(( ($(pages "$WORK/whole/log.lcm") + $(pages "$WORK/whole/mission.yaml") + 1) * 4 ))
run "${kb}k"
grep -q "^log.lcm " "$WORK/${kb}k.ls" || fail "no log at ${kb} KiB: $(cat "$WORK/${kb}k.err")"
[ "$(cat "$WORK/${kb}k.rc")" -ne 0 ] || fail "a full disk exits 0 (${kb} KiB)"
grep -q "report.json.*No space left on device" "$WORK/${kb}k.err" ||
  fail "no clear error: $(cat "$WORK/${kb}k.err")"
! grep -q "\.tmp \|^report.json " "$WORK/${kb}k.ls" || fail "left behind: $(cat "$WORK/${kb}k.ls")"
cmp "$WORK/${kb}k.log.lcm" "$WORK/whole/log.lcm" || fail "the log on the full disk is not whole"
events=$(timeout 60 lcm-logplayer -v -s 100 -l "udpm://239.255.76.67:$((20000 + $$ % 20000))?ttl=0" \
         "$WORK/${kb}k.log.lcm" | grep -c " Channel ")
[ "$events" -gt 1000 ] || fail "the log holds $events events"
echo "PASS: a full disk is named and leaves no half-written output (log whole at ${kb} KiB: $events events)"
