#!/bin/bash
# SPDX-License-Identifier: MIT
# The default cloud mission (launch/missions/cloud.yaml, in process) gives the log.lcm and
# report.json committed in golden/cloud_default.json for the build's instruction set: the
# same bytes on every machine that runs the build. On a mismatch the first report field and
# the first log channel that differ are named. A change meant to move them records them
# again: golden_check.py record (see its usage).
#   golden_test.sh TOOLS_DIR HERE X86_FLAGS
set -euo pipefail
TOOLS=$1 HERE=$2 FLAGS=$3
level=$(sed -n 's/.*-march=\([^ ]*\).*/\1/p' <<< "$FLAGS")
[ -n "$level" ] || level=native-default
WORK=$(mktemp -d /tmp/skyobs_golden.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
"$TOOLS/skyobs" cloud --out "$WORK/run" --no-figures > "$WORK/cloud.out" 2>&1 ||
  { cat "$WORK/cloud.out"; echo "FAIL: the default cloud mission failed"; exit 1; }
# The checker names what differs: a report field changed in a copy of the run.
cp -r "$WORK/run" "$WORK/changed"
python3 - "$WORK/changed/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
r["summary"]["box_rmse_w"] = -1.0
json.dump(r, open(sys.argv[1], "w"))
PY
set +e
python3 "$HERE/golden_check.py" check "$HERE/golden/cloud_default.json" "$level" "$WORK/changed" \
  > "$WORK/changed.out"
rc=$?
set -e
if [ "$rc" -ne 77 ]; then
  [ "$rc" -eq 1 ] && grep -q "first at report.json.summary.box_rmse_w: -1.0 here" "$WORK/changed.out" ||
    { cat "$WORK/changed.out"; echo "FAIL: a changed report is not named"; exit 1; }
fi
python3 "$HERE/golden_check.py" check "$HERE/golden/cloud_default.json" "$level" "$WORK/run"
