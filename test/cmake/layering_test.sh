#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# cmake/SkyobsLayering.cmake on a small project of its own: the allowed links configure, and
# each forbidden one fails the configuration with a message naming both targets and parts.
#   layering_test.sh PROJECT_SOURCE_DIR
set -euo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0

# A project of interface libraries, one folder per part; $1 is "from:to" links to add.
make_project() {
  local dir=$1; shift
  rm -rf "$dir"; mkdir -p "$dir"
  for p in dsaam msgs common firmware ground_station sim sim/missions/cloud test; do
    mkdir -p "$dir/$p"
    local name=${p//\//_}
    printf 'add_library(%s INTERFACE)\n' "$name" > "$dir/$p/CMakeLists.txt"
  done
  {
    echo 'cmake_minimum_required(VERSION 3.25)'
    echo 'project(layering_fixture LANGUAGES NONE)'
    echo "include($src/cmake/SkyobsLayering.cmake)"
    for p in dsaam msgs common firmware ground_station sim sim/missions/cloud test; do
      echo "add_subdirectory($p)"
    done
    for edge in "$@"; do
      echo "target_link_libraries(${edge%%:*} INTERFACE ${edge##*:})"
    done
    echo 'skyobs_check_layering()'
  } > "$dir/CMakeLists.txt"
}

expect_ok() {
  make_project "$work/p" "$@"
  if cmake -S "$work/p" -B "$work/p/build" > "$work/log" 2>&1; then
    echo "ok: allowed: $*"
  else
    echo "FAIL: allowed links refused: $*"; cat "$work/log"; fails=$((fails + 1))
  fi
}

# expect_refused FROM:TO FROM_PART TO_PART
expect_refused() {
  make_project "$work/p" "$1"
  local from=${1%%:*} to=${1##*:}
  if cmake -S "$work/p" -B "$work/p/build" > "$work/log" 2>&1; then
    echo "FAIL: forbidden link $from -> $to configured"; fails=$((fails + 1))
  elif grep -q "$from ($2) links $to ($3)" "$work/log"; then
    echo "ok: refused: $from ($2) -> $to ($3)"
  else
    echo "FAIL: $from -> $to refused without naming both:"; cat "$work/log"; fails=$((fails + 1))
  fi
}

expect_ok firmware:msgs firmware:dsaam firmware:common ground_station:firmware \
  ground_station:dsaam sim:firmware sim:common sim_missions_cloud:sim \
  sim_missions_cloud:ground_station test:sim_missions_cloud test:ground_station
expect_refused ground_station:sim ground_station sim
expect_refused firmware:sim firmware sim
expect_refused firmware:ground_station firmware ground_station
expect_refused dsaam:msgs dsaam msgs
expect_refused dsaam:common dsaam common
expect_refused sim:sim_missions_cloud sim assembly
expect_refused ground_station:sim_missions_cloud ground_station assembly
expect_refused sim:ground_station sim ground_station

echo "$(( 10 - fails )) passed, $fails failed"
[ "$fails" -eq 0 ]
