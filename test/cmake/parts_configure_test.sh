#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The flight and station software without the simulation: the project configures with
# SKYOBS_PARTS="dsaam;msgs;firmware;ground_station", declares no target of sim/, and still
# declares the station's own (building it is `make parts-check`, too long for a test).
#   parts_configure_test.sh PROJECT_SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
rm -rf "$build"
cmake -S "$src" -B "$build" -G Ninja -DSKYOBS_PARTS="dsaam;msgs;firmware;ground_station" \
  -DSKYOBS_BUILD_BENCH=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3 > "$build.log" 2>&1 || {
  cat "$build.log"; echo "FAIL: the parts without sim do not configure"; exit 1; }
targets=$(ninja -C "$build" -t targets all | cut -d: -f1)
fails=0
for t in skyobs-errmodel skyobs_mapper_node skyobs_planner_node skyobs_coverage skyobs_slam_node \
         skyobs_firmware_node; do
  grep -q "$t" <<< "$targets" || {
    echo "FAIL: $t missing"; fails=$((fails + 1)); }
done
if grep -qE '(^|/)(sim_|skyobs_cloud_mission|skyobs_crop_mission|skyobs-cloud)' <<< "$targets"; then
  echo "FAIL: a target of sim/ is declared:"; grep -E '(^|/)(sim_|skyobs_cloud_mission|skyobs_crop_mission|skyobs-cloud)' <<< "$targets" | head
  fails=$((fails + 1))
fi
rm -rf "$build" "$build.log"
[ "$fails" -eq 0 ] && echo "ok: configured without sim"
[ "$fails" -eq 0 ]
