#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Golden digests of the default cloud mission: a run's log.lcm and report.json against the
ones committed for the build's instruction set, and on a mismatch the first thing that
differs named (the report's first JSON field, the log's first channel).

Usage: golden_check.py check  GOLDEN.json LEVEL RUN_DIR
       golden_check.py record GOLDEN.json LEVEL RUN_DIR   (after a change meant to move them)
"""
import hashlib
import json
import os
import struct
import sys

SYNC = 0xEDA1DA01


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def channels(path):
    """Per channel of an LCM log: its event count and the sha256 of its payloads in order."""
    out = {}
    with open(path, "rb") as f:
        data = f.read()
    at = 0
    while at < len(data):
        if len(data) - at < 28:
            raise ValueError(f"{path}: truncated event header at byte {at}")
        sync, _, _, clen, dlen = struct.unpack_from(">IqqII", data, at)
        if sync != SYNC:
            raise ValueError(f"{path}: no sync word at byte {at}")
        at += 28
        name = data[at:at + clen].decode()
        payload = data[at + clen:at + clen + dlen]
        at += clen + dlen
        c = out.setdefault(name, [0, hashlib.sha256()])
        c[0] += 1
        c[1].update(payload)
    return {k: {"events": n, "sha256": h.hexdigest()} for k, (n, h) in sorted(out.items())}


def first_difference(here, there, path="report.json"):
    if type(here) is not type(there):
        return f"{path}: {json.dumps(here)[:80]} here, {json.dumps(there)[:80]} golden"
    if isinstance(here, dict):
        for k in sorted(set(here) | set(there)):
            if k not in here:
                return f"{path}.{k}: missing here"
            if k not in there:
                return f"{path}.{k}: not in the golden report"
            d = first_difference(here[k], there[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(here, list):
        for i, (a, b) in enumerate(zip(here, there)):
            d = first_difference(a, b, f"{path}[{i}]")
            if d:
                return d
        if len(here) != len(there):
            return f"{path}: {len(here)} items here, {len(there)} golden"
        return None
    return None if here == there else f"{path}: {here!r} here, {there!r} golden"


def describe(run):
    log, report = os.path.join(run, "log.lcm"), os.path.join(run, "report.json")
    with open(report) as f:
        rep = json.load(f)
    return {"log_lcm_sha256": sha256(log), "report_json_sha256": sha256(report),
            "log_channels": channels(log), "report": rep}


def main(mode, golden_path, level, run):
    here = describe(run)
    golden = {}
    if os.path.exists(golden_path):
        with open(golden_path) as f:
            golden = json.load(f)
    if mode == "record":
        golden[level] = here
        with open(golden_path + ".tmp", "w") as f:
            json.dump(golden, f, indent=1, sort_keys=True)
            f.write("\n")
        os.replace(golden_path + ".tmp", golden_path)
        print(f"recorded the {level} digests in {golden_path}")
        return 0
    if level not in golden:
        print(f"SKIPPED: no golden digests for the instruction set {level} in {golden_path}; "
              f"record them with: {sys.argv[0]} record {golden_path} {level} RUN_DIR")
        return 77
    g = golden[level]
    problems = []
    if here["report_json_sha256"] != g["report_json_sha256"]:
        problems.append("report.json differs from the golden one; first at "
                        + (first_difference(here["report"], g["report"]) or "its bytes only"))
    if here["log_lcm_sha256"] != g["log_lcm_sha256"]:
        for name in sorted(set(here["log_channels"]) | set(g["log_channels"])):
            a, b = here["log_channels"].get(name), g["log_channels"].get(name)
            if a != b:
                problems.append(f"log.lcm differs from the golden one, on channel '{name}' "
                                f"(the first by name that differs): "
                                f"{a and a['events']} events here, {b and b['events']} golden"
                                + (", same count, other payloads" if a and b and
                                   a["events"] == b["events"] else ""))
                break
        else:
            problems.append("log.lcm differs from the golden one in its framing only")
    if problems:
        print("FAIL: the default cloud mission no longer gives its golden bytes (" + level + "):")
        for p in problems:
            print("  " + p)
        return 1
    print(f"ok: log.lcm {here['log_lcm_sha256'][:12]}..., report.json "
          f"{here['report_json_sha256'][:12]}... as committed for {level}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 5 or sys.argv[1] not in ("check", "record"):
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
