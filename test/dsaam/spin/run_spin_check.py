#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Run one SPIN check of a DSAAM topology and compare pan's verdict with the expected one.

For each requested phase the model is generated into <workdir>/<phase>/model.pml, then
`spin -a`, `cc pan.c` and `./pan` run there, and pan's output is parsed:

  --safety pass      errors: 0 (no invalid end state, no assertion violation), search complete
  --safety deadlock  pan reports an invalid end state and writes a trail
  --safety assert[:TEXT]  pan reports an assertion violation (whose text contains TEXT)
                     and writes a trail
  --np pass          compiled with -DNP, ./pan -l [-f]: errors: 0, search complete
  --np cycle         pan reports a non-progress cycle and writes a trail

A counterexample trail is replayed with `spin -t` and the end of the replay is printed.
Exit status 0 iff every phase gave the expected verdict.
"""

import argparse
import os
import re
import subprocess
import sys
import time


def run(cmd, cwd, log):
    t0 = time.monotonic()
    p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    dt = time.monotonic() - t0
    log.write(f"$ {' '.join(cmd)}\n{p.stdout}\n")
    return p.returncode, p.stdout, dt


def field(pattern, text, default="?"):
    m = re.search(pattern, text)
    return m.group(1) if m else default


def annotate(model_path, replay_lines):
    """Name the node and the DSAAM vertex (Wa/Em/Co/Done) of each process in the final
    state of a replay, from the line numbers spin prints and the labels of model.pml."""
    with open(model_path, encoding="utf-8") as f:
        text = f.read().splitlines()
    labels = [(i + 1, m.group(1)) for i, ln in enumerate(text)
              if (m := re.match(r"^(Wa|Em|Co|Done):", ln))]
    names = {int(m.group(1)): m.group(2) for ln in text
             if (m := re.match(r"^ \*\s+(\d+) (\S+): outputs", ln))}
    out = []
    for ln in replay_lines:
        m = re.match(r"^\s*\d+:\s+proc\s+(\d+) \(node:\d+\) \S+:(\d+)", ln)
        if not m:
            continue
        pid, line = int(m.group(1)), int(m.group(2))
        where = "start"
        for lno, lab in labels:
            if lno <= line:
                where = lab
        node = names.get(pid - 1, f"#{pid - 1}")  # init is pid 0, node n is pid n+1
        out.append(f"node {node} (pid {pid}) ends in {where} at line {line}")
    return out


def phase(a, name, expect, log):
    d = os.path.join(a.workdir, name)
    os.makedirs(d, exist_ok=True)
    for f in os.listdir(d):  # stale trails would fake a counterexample
        if f.endswith(".trail") or f.startswith("pan"):
            os.remove(os.path.join(d, f))
    model = "model.pml"
    gen = [a.python, a.gen, a.topology, "-o", os.path.join(d, model)]
    if a.queue is not None:
        gen += ["--queue", str(a.queue)]
    if a.stop is not None:
        gen += ["--stop", str(a.stop)]
    defines = [f"-D{x}" for x in a.define]
    cflags = ["-O2", "-w", "-DSAFETY" if name == "safety" else "-DNP"] + a.cflag
    panflags = [f"-m{a.depth}", "-n"]
    if name == "np":
        panflags += ["-l"] + (["-f"] if a.fair else [])

    for cmd in (gen, [a.spin] + defines + ["-a", model], [a.cc] + cflags + ["-o", "pan", "pan.c"]):
        rc, out, _ = run(cmd, d, log)
        if rc != 0:
            return False, f"{name}: `{' '.join(cmd)}` failed (rc {rc}):\n{out}"
    rc, out, dt = run(["./pan"] + panflags, d, log)

    errors = int(field(r"errors: (\d+)", out, "-1"))
    stored = field(r"(\d+) states, stored", out)
    trans = field(r"(\d+) transitions", out)
    depth = field(r"depth reached (\d+)", out)
    elapsed = field(r"elapsed time ([\d.e+]+) seconds", out)
    summary = (f"{name}: {stored} states stored, {trans} transitions, depth {depth}, "
               f"pan {elapsed} s (wall {dt:.2f} s), errors {errors}")
    trail = os.path.join(d, model + ".trail")
    has_trail = os.path.exists(trail)
    incomplete = "max search depth too small" in out
    deadlock = re.search(r"^pan:\d+: invalid end state", out, re.M) is not None
    violated = re.search(r"^pan:\d+: assertion violated (.*) \(at depth", out, re.M)
    cycle = re.search(r"^pan:\d+: non-progress cycle", out, re.M) is not None

    problems = []
    if rc != 0 or errors < 0:
        problems.append(f"pan exited with {rc} and no 'errors:' line")
    if incomplete:
        problems.append("search incomplete: max search depth too small (raise --depth)")
    if expect == "pass":
        if errors != 0:
            problems.append("expected no error")
    elif expect == "deadlock":
        if not (errors >= 1 and deadlock and not violated):
            problems.append("expected an invalid end state (deadlock)")
    elif expect.startswith("assert"):
        text = expect.partition(":")[2]
        if not (errors >= 1 and violated and text in violated.group(1)):
            problems.append(f"expected an assertion violation containing '{text}'")
    elif expect == "cycle":
        if not (errors >= 1 and cycle):
            problems.append("expected a non-progress cycle")
    else:
        problems.append(f"unknown expectation {expect}")
    if errors >= 1:
        if expect != "pass" and not has_trail:
            problems.append("no trail file written")
        what = "invalid end state" if deadlock else "non-progress cycle" if cycle else \
            f"assertion violated {violated.group(1)}" if violated else "error"
        summary += f"; counterexample: {what}"
        if has_trail:
            _, replay, _ = run([a.spin] + defines + ["-t", model], d, log)
            lines = [ln.strip() for ln in replay.splitlines() if ln.strip()]
            events = [ln[len("MSC: "):] for ln in lines if ln.startswith("MSC: ")]
            marks = [ln for ln in lines if ln.startswith("spin:") or "START OF CYCLE" in ln]
            queues = [ln for ln in lines if ln.startswith("queue ")]
            summary += f"; trail {trail}"
            summary += f"\n  replay: spin {' '.join(defines + ['-t'])} model.pml (in {d})"
            summary += f"\n  last of {len(events)} message events:\n    " + "\n    ".join(events[-10:] or ["(none)"])
            summary += "\n  " + "\n  ".join(marks)
            summary += "\n  final state: " + "; ".join(annotate(os.path.join(d, model), lines) + queues)
    if problems:
        ends = "\n".join(out.strip().splitlines()[-25:])
        return False, summary + "\n  FAILED: " + "; ".join(problems) + f"\n  pan output tail:\n{ends}"
    return True, summary + f"  [as expected: {expect}]"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--name", required=True)
    ap.add_argument("--topology", required=True)
    ap.add_argument("--gen", required=True, help="gen_model.py")
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--queue", type=int)
    ap.add_argument("--stop", type=int)
    ap.add_argument("--define", action="append", default=[], help="spin -D option (model switch)")
    ap.add_argument("--cflag", action="append", default=[], help="extra flag to compile pan.c")
    ap.add_argument("--safety", help="expected safety verdict")
    ap.add_argument("--np", help="expected non-progress verdict")
    ap.add_argument("--fair", action="store_true", help="pan -f (weak fairness) for --np")
    ap.add_argument("--depth", type=int, default=200000, help="pan -m")
    ap.add_argument("--spin", default="spin")
    ap.add_argument("--cc", default="cc")
    ap.add_argument("--python", default=sys.executable)
    a = ap.parse_args()
    if not a.safety and not a.np:
        ap.error("nothing to check: give --safety and/or --np")
    os.makedirs(a.workdir, exist_ok=True)
    ok = True
    with open(os.path.join(a.workdir, "log.txt"), "w", encoding="utf-8") as log:
        for name, expect in (("safety", a.safety), ("np", a.np)):
            if expect:
                good, msg = phase(a, name, expect, log)
                print(f"[{a.name}] {msg}", flush=True)
                ok = ok and good
    print(f"[{a.name}] {'PASS' if ok else 'FAIL'} (full log: {os.path.join(a.workdir, 'log.txt')})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
