#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The default instruction set is one level, x86-64-v3, whatever machine configures (the
# same bytes on every machine that runs the build); a machine that cannot run it is told of
# the portable level before anything builds. The machine's answer is given through the
# cache (SKYOBS_HOST_RUNS_X86_64_V3), so both cases run on any machine.
#   x86_level_test.sh PROJECT_SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
fail() { echo "FAIL: $*"; exit 1; }
configure() {  # configure NAME ARGS...: the configure log in $build-NAME.log, its status
  local name=$1; shift
  rm -rf "$build-$name"
  cmake -S "$src" -B "$build-$name" -G Ninja -DSKYOBS_PARTS="dsaam;msgs;common" -DSKYOBS_BUILD_TESTS=OFF \
    -DSKYOBS_BUILD_BENCH=OFF -DSKYOBS_WITH_ROS=OFF -DSKYOBS_WITH_DDS=OFF "$@" > "$build-$name.log" 2>&1
}
configure v3 -DSKYOBS_HOST_RUNS_X86_64_V3=1 || { cat "$build-v3.log"; fail "the default does not configure"; }
grep -q "instruction set '-march=x86-64-v3 -ffp-contract=off'" "$build-v3.log" ||
  fail "the default is not x86-64-v3: $(grep 'instruction set' "$build-v3.log")"
if configure old -DSKYOBS_HOST_RUNS_X86_64_V3=0; then fail "a machine without AVX2 configured the default"; fi
grep -q "cannot run x86-64-v3 code" "$build-old.log" && grep -q -- "-DSKYOBS_X86_LEVEL=x86-64 " "$build-old.log" ||
  { cat "$build-old.log"; fail "no message naming the portable level"; }
configure portable -DSKYOBS_HOST_RUNS_X86_64_V3=0 -DSKYOBS_X86_LEVEL=x86-64 ||
  { cat "$build-portable.log"; fail "the portable level does not configure"; }
grep -q "instruction set '-march=x86-64 -ffp-contract=off'" "$build-portable.log" || fail "not the portable level"
configure auto -DSKYOBS_HOST_RUNS_X86_64_V3=0 -DSKYOBS_X86_LEVEL=auto || fail "auto does not configure"
grep -q "instruction set '-march=x86-64 -ffp-contract=off'" "$build-auto.log" || fail "auto did not fall back"
rm -rf "$build"-v3 "$build"-old "$build"-portable "$build"-auto "$build"-*.log
echo "ok: x86-64-v3 by default, the portable level named where it cannot run"
