#!/bin/bash
# SPDX-License-Identifier: MIT
# rviz under Xvfb, started with the bridge by launch/cloud_mission.launch on a recorded
# small cloud mission; a screenshot (xwd -> netpbm -> PNG) must show the mission box
# (magenta) and the UAVs (yellow). The PNG is kept: OUT_DIR/cloud_rviz.png. Before, the
# launch file's realtime:= argument is checked on the live mission's command line.
# Everything started here (Xvfb, roslaunch with its roscore, bridge and rviz) is stopped on
# exit, failure included.
# Usage: rviz_screenshot_test.sh TOOLS_DIR ROS_PACKAGE_ROOT LAUNCH_DIR SMALL_CONFIG OUT_DIR
set -euo pipefail
tools=$1 ros_root=$2 launch_dir=$3 config=$4 out_dir=$5
work=$(mktemp -d)
png=$out_dir/cloud_rviz.png
rm -f "$png"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT -- "-$pid" 2>/dev/null || true; done
  if [ -s "$work/shot.xwd" ] && [ ! -s "$png" ]; then
    mkdir -p "$out_dir"; xwdtopnm "$work/shot.xwd" 2>/dev/null | pnmtopng > "$png" || true
  fi
  sleep 2
  for pid in "${pids[@]}"; do kill -KILL -- "-$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

"$tools/skyobs" cloud --config "$config" --out "$work/run" --no-figures > "$work/cloud.txt"

# Xvfb picks a free display and writes its number on fd 3.
setsid Xvfb -displayfd 3 -screen 0 1280x800x24 -nolisten tcp 3> "$work/display" 2> "$work/xvfb.log" &
pids+=($!)
for _ in $(seq 100); do [ -s "$work/display" ] && break; sleep 0.1; done
export DISPLAY=:$(cat "$work/display")
echo "Xvfb on $DISPLAY"

port=$(free_port)
export ROS_MASTER_URI=http://127.0.0.1:$port/ ROS_IP=127.0.0.1 ROS_HOME=$work/ros ROS_LOG_DIR=$work/ros/log
export ROS_PACKAGE_PATH=$ros_root${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}
unset ROS_HOSTNAME
# The live mission's pace reaches its command (realtime:=FACTOR; roslaunch only parses).
args=$(roslaunch --args /mission "$launch_dir/cloud_mission.launch" realtime:=1)
case "$args" in
  *" cloud --transport lcm "*" --realtime 1 "*) ;;
  *) echo "FAIL: realtime:=1 is not on the mission's command line: $args"; exit 1 ;;
esac
# Software OpenGL (no GPU under Xvfb).
export LIBGL_ALWAYS_SOFTWARE=1
setsid roslaunch -p "$port" "$launch_dir/cloud_mission.launch" log:="$work/run/log.lcm" player:=bridge \
  speed:=0 > "$work/roslaunch.log" 2>&1 &
launch_pid=$!
pids+=($launch_pid)

# Pixels of a colour: yellow UAVs (lit, so shaded) and the unlit magenta box lines.
count_pixels() {
  xwdtopnm "$1" 2>/dev/null | /usr/bin/python3 -c '
import sys
import numpy as np
data = sys.stdin.buffer.read()
# P6 header: magic, width, height, maxval, each followed by one whitespace
fields, pos = [], 0
while len(fields) < 4:
    while data[pos:pos+1].isspace(): pos += 1
    start = pos
    while not data[pos:pos+1].isspace(): pos += 1
    fields.append(data[start:pos])
pos += 1
assert fields[0] == b"P6", fields
dtype = np.uint8 if int(fields[3]) < 256 else np.dtype(">u2")
px = np.frombuffer(data[pos:], dtype=dtype).reshape(-1, 3).astype(np.int64)
if dtype != np.uint8: px >>= 8
r, g, b = px[:, 0], px[:, 1], px[:, 2]
yellow = int(np.count_nonzero((r > 200) & (g > 200) & (b < 100)))
magenta = int(np.count_nonzero((r > 180) & (b > 180) & (g < 80)))
print(yellow, magenta)'
}

yellow=0 magenta=0
for attempt in $(seq 20); do
  sleep 2
  if ! kill -0 "$launch_pid" 2>/dev/null; then
    echo "FAIL: roslaunch exited"; cat "$work/roslaunch.log"; exit 1
  fi
  xwd -root -silent > "$work/shot.xwd" 2>/dev/null || continue
  read -r yellow magenta < <(count_pixels "$work/shot.xwd")
  echo "screenshot $attempt: $yellow yellow (UAV) and $magenta magenta (box) pixels"
  if [ "$yellow" -ge 20 ] && [ "$magenta" -ge 200 ]; then break; fi
done
mkdir -p "$out_dir"
xwdtopnm "$work/shot.xwd" 2>/dev/null | pnmtopng > "$png"
echo "screenshot kept: $png"
if [ "$yellow" -lt 20 ] || [ "$magenta" -lt 200 ]; then
  echo "FAIL: the UAVs or the box are not visible in $png"
  sed -n '1,200p' "$work/roslaunch.log"
  exit 1
fi
echo PASS
