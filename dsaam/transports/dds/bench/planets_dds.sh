#!/bin/sh
# SPDX-License-Identifier: MIT
# Planets (thesis appendix 2.A) over DDS, one process per node: messages/s, median of RUNS.
#   planets_dds.sh DDS_NODE_BIN [RUNS] [STOP] [QUEUE]
# DDS_NODE_BIN is test/dsaam's dds_node (build dir). messages/s = messages emitted by all
# nodes / the longest node's run time (start barrier included, as `skyobs dsaam planets
# --transport lcm` counts it). Each run is on a DDS domain of its own.
set -eu
bin=$1
runs=${2:-3}
stop=${3:-100000}
queue=${4:-3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
rates=""
i=0
while [ "$i" -lt "$runs" ]; do
  domain=$(( ($$ + 37 * i) % 231 ))
  echo "run $i: domain $domain, $(uptime | sed 's/.*load/load/')"
  pids=""
  for n in red green blue yellow; do
    "$bin" "$n" planets --stop "$stop" --queue "$queue" --domain "$domain" >"$dir/$n.out" 2>&1 &
    pids="$pids $!"
  done
  for p in $pids; do wait "$p" || { cat "$dir"/*.out; exit 1; }; done
  rate=$(cat "$dir"/*.out | awk '/^stats /{for(k=2;k<=NF;k++){split($k,a,"=");s[a[1]]+=a[2];
          if(a[1]=="run_s"&&a[2]>m)m=a[2]}} END{printf "%.0f %d %.3f %.3f", s["emitted"]/m,
          s["emitted"], m, s["credits_sent"]/s["emitted"]}')
  set -- $rate
  echo "run $i: messages=$2 wall_s=$3 credits_per_message=$4 messages/s=$1"
  rates="$rates $1"
  i=$((i + 1))
done
median=$(echo $rates | tr ' ' '\n' | sort -n | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}')
echo "planets over DDS (4 processes, stop=$stop, queue=$queue): median messages/s: $median"
