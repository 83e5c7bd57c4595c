#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""log_prefix_check.py PARTIAL WHOLE CUT_S: exit 0 if the events of the LCM log PARTIAL
(channel, timestamp, bytes; event numbers aside) are exactly those of WHOLE stamped before
CUT_S seconds, in the same order, and PARTIAL is not empty. LCM's log format: per event a
sync word 0xEDA1DA01, event number (i64), timestamp (i64), channel and data lengths (i32),
channel, data; big-endian."""
import struct
import sys


def events(path):
    data = open(path, "rb").read()
    out, i = [], 0
    while i + 28 <= len(data):
        sync, _num, ts, cl, dl = struct.unpack(">IqqII", data[i:i + 28])
        if sync != 0xEDA1DA01:
            sys.exit(f"{path}: no sync word at byte {i}")
        i += 28
        out.append((ts, data[i:i + cl], data[i + cl:i + cl + dl]))
        i += cl + dl
    if i != len(data):
        sys.exit(f"{path}: {len(data) - i} bytes after the last whole event")
    return out


partial, whole, cut_us = events(sys.argv[1]), events(sys.argv[2]), float(sys.argv[3]) * 1e6
expected = [e for e in whole if e[0] < cut_us]
if not partial:
    sys.exit(f"{sys.argv[1]}: no event")
if partial != expected:
    first = next((k for k, (a, b) in enumerate(zip(partial, expected)) if a != b),
                 min(len(partial), len(expected)))
    sys.exit(f"{len(partial)} events where the whole log has {len(expected)} before the cut; "
             f"first difference at event {first}")
print(f"{len(partial)} events, the whole log's before t = {sys.argv[3]} s")
