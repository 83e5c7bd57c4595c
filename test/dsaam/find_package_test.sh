#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs DSAAM from a skyobs build into a temporary prefix, builds a separate project
# with find_package(dsaam) against it and runs it.
#   find_package_test.sh BUILD_DIR
set -euo pipefail
build=$1
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --component dsaam --prefix "$tmp/prefix" >/dev/null
cmake -S "$here/package" -B "$tmp/build" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/build" >/dev/null
out=$("$tmp/build/consumer")
echo "$out"
# a emits t=0..9 (10), b t=0,2,..8 (5); sum = 0+..+9 + 10*(0+2+4+6+8)
[ "$out" = "messages=15 sum=245" ] || { echo "unexpected output"; exit 1; }
