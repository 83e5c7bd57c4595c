#!/bin/sh
# SPDX-License-Identifier: MIT
# Planets (thesis appendix 2.A) over ROS 1, one process per node: messages/s, median of RUNS.
#   planets_ros1.sh SKYOBS_BIN [RUNS] [STOP] [QUEUE] [ACKS]
# SKYOBS_BIN is the build's tools/skyobs; ACKS is every (thesis 2.5, default) or half.
# messages/s = messages emitted by all nodes / the longest node's run time (start barrier
# included, as `skyobs dsaam planets --transport ros1` counts it). Each run has a ROS
# namespace of its own. The master is the one at ROS_MASTER_URI if it answers; otherwise
# the script starts a roscore on a free loopback port and stops it at the end.
set -eu
bin=$1
runs=${2:-3}
stop=${3:-100000}
queue=${4:-3}
acks=${5:-every}
dir=$(mktemp -d)
core=""
cleanup() {
  if [ -n "$core" ]; then
    kill -INT "$core" 2>/dev/null || true
    wait "$core" 2>/dev/null || true
  fi
  rm -rf "$dir"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

answers() {  # a TCP connection to the master's port succeeds
  python3 -c "import socket,sys,urllib.parse as u; p=u.urlparse(sys.argv[1]);
socket.create_connection((p.hostname, p.port), 1)" "$1" 2>/dev/null
}
if [ -z "${ROS_MASTER_URI:-}" ] || ! answers "$ROS_MASTER_URI"; then
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
  export ROS_HOME="$dir/ros" ROS_LOG_DIR="$dir/ros/log"
  roscore -p "$port" >"$dir/roscore.log" 2>&1 &
  core=$!
  i=0
  until answers "$ROS_MASTER_URI"; do
    i=$((i + 1))
    [ "$i" -lt 300 ] || { echo "roscore did not start:"; cat "$dir/roscore.log"; exit 1; }
    sleep 0.1
  done
  echo "started roscore at $ROS_MASTER_URI"
fi
rates=""
i=0
while [ "$i" -lt "$runs" ]; do
  space="bench$$_$i"
  echo "run $i: namespace /$space, $(uptime | sed 's/.*load/load/')"
  pids=""
  for n in red green blue yellow; do
    "$bin" dsaam node "$n" planets --stop "$stop" --queue "$queue" --transport ros1 \
        --ros-namespace "$space" --ros-acks "$acks" >"$dir/$n.out" 2>&1 &
    pids="$pids $!"
  done
  for p in $pids; do wait "$p" || { cat "$dir"/*.out; exit 1; }; done
  rate=$(cat "$dir"/*.out | awk '/^stats /{for(k=2;k<=NF;k++){split($k,a,"=");s[a[1]]+=a[2];
          if(a[1]=="run_s"&&a[2]>m)m=a[2]}} END{printf "%.0f %d %.3f %.3f", s["emitted"]/m,
          s["emitted"], m, s["acks_sent"]/s["emitted"]}')
  set -- $rate
  echo "run $i: messages=$2 wall_s=$3 acks_per_message=$4 messages/s=$1"
  rates="$rates $1"
  i=$((i + 1))
done
median=$(echo $rates | tr ' ' '\n' | sort -n | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}')
echo "planets over ROS 1 (4 processes, stop=$stop, queue=$queue, acks=$acks): median messages/s: $median"
