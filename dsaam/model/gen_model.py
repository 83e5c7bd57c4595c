#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Generate a Promela model of a DSAAM system from a topology description.

The node semantics live in dsaam_node.pml (one generic `node` proctype); this script only
writes the topology tables as preprocessor macros in front of it and an init process that
starts one node per DSAAM node. The output file is self-contained (spin -t can replay a
trail from it alone).

Topology file format (one statement per line, '#' starts a comment):

    stop  <t>                 stop time: events with timestamp >= t are ended
    queue <q>                 capacity of every input buffer
    node  <name> ...          optional: fixes node order (else: order of appearance)
    flow  <name> <source> -> <sink>[:<q>] ... period <d>[,<d>...] [start <t>] [pred|obs]
    flow  <name> <source> -> <sink>[:<q>] ... [start <t>] event

A flow has one source node and any number of sink nodes (one input per sink, whose buffer
holds `queue` messages unless a per-input size is given as <sink>:<q>); its period
list is cycled through (a single value = constant period); it starts at timestamp 0 and
is a prediction flow unless told otherwise. An event flow has no period: its source may
emit after each of its callbacks (dsaam_node.pml, "Event flows"). Outputs are indexed in flow order, inputs in
(flow, sink) order; these fixed orders break ties between events of equal key.
"""

import argparse
import os
import re
import sys


class Flow:
    def __init__(self, name, source, sinks, caps, periods, start, obs, line, ev=False):
        self.name, self.source, self.sinks, self.caps = name, source, sinks, caps
        self.periods, self.start, self.obs, self.line = periods, start, obs, line
        self.ev = ev


def parse(path):
    stop = queue = None
    nodes, flows = [], []

    def add_node(name):
        if name not in nodes:
            nodes.append(name)

    def ident(name, where):
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            sys.exit(f"{where}: '{name}' is not an identifier")
        return name

    with open(path, encoding="utf-8") as f:
        for lineno, raw in enumerate(f, 1):
            words = raw.split("#", 1)[0].split()
            if not words:
                continue
            where = f"{path}:{lineno}"
            kw, args = words[0], words[1:]
            if kw == "stop" and len(args) == 1:
                stop = int(args[0])
            elif kw == "queue" and len(args) == 1:
                queue = int(args[0])
            elif kw == "node" and args:
                for a in args:
                    add_node(ident(a, where))
            elif kw == "flow":
                if len(args) < 5 or args[2] != "->":
                    sys.exit(f"{where}: expected: flow <name> <source> -> <sinks...> period <d> ...")
                name, source = ident(args[0], where), ident(args[1], where)
                rest = args[3:]
                sinks, caps = [], []
                while rest and rest[0] not in ("period", "start", "pred", "obs", "event"):
                    sink, _, cap = rest.pop(0).partition(":")
                    sinks.append(ident(sink, where))
                    caps.append(int(cap) if cap else None)
                    if cap and int(cap) < 1:
                        sys.exit(f"{where}: buffer size of {sink} must be >= 1")
                periods, start, obs, ev = None, 0, False, False
                while rest:
                    w = rest.pop(0)
                    if w == "period" and rest:
                        periods = [int(x) for x in rest.pop(0).split(",")]
                    elif w == "start" and rest:
                        start = int(rest.pop(0))
                    elif w in ("pred", "obs"):
                        obs = w == "obs"
                    elif w == "event":
                        ev = True
                    else:
                        sys.exit(f"{where}: unexpected '{w}'")
                if ev:
                    if periods:
                        sys.exit(f"{where}: event flow {name} has no period (delta = 0)")
                    periods = [1]  # unused: the table needs a row
                if not periods or any(p <= 0 for p in periods):
                    sys.exit(f"{where}: flow {name} needs positive periods")
                if source in sinks or len(set(sinks)) != len(sinks):
                    sys.exit(f"{where}: flow {name}: no self loop, each sink once (sect. 2.4.2.1)")
                if any(fl.name == name for fl in flows):
                    sys.exit(f"{where}: duplicate flow {name}")
                add_node(source)
                for s in sinks:
                    add_node(s)
                flows.append(Flow(name, source, sinks, caps, periods, start, obs, lineno, ev))
            else:
                sys.exit(f"{where}: cannot parse: {raw.strip()}")
    return stop, queue, nodes, flows


def cond_macro(name, arg, values):
    """#define name(arg) as a chain of Promela conditional expressions over 0..n-1."""
    if len(set(values)) == 1:
        return f"#define {name}({arg}) ({values[0]})"
    expr = str(values[-1])
    for i in range(len(values) - 2, -1, -1):
        expr = f"(({arg}) == {i} -> {values[i]} : {expr})"
    return f"#define {name}({arg}) {expr}"


def generate(topo_path, stop, queue):
    f_stop, f_queue, nodes, flows = parse(topo_path)
    stop = stop if stop is not None else f_stop
    queue = queue if queue is not None else f_queue
    if stop is None or queue is None:
        sys.exit(f"{topo_path}: stop and queue must be given (in the file or on the command line)")
    if queue < 1:
        sys.exit("queue must be >= 1")
    if not flows:
        sys.exit(f"{topo_path}: no flows")

    # Outputs and inputs numbered node by node (flow order inside a node).
    outputs = []  # flows, grouped by source node
    inputs = []  # (flow, sink) grouped by sink node
    for n in nodes:
        outputs += [fl for fl in flows if fl.source == n]
    for n in nodes:
        inputs += [(fl, n) for fl in flows if n in fl.sinks]
    caps = [fl.caps[fl.sinks.index(n)] or queue for fl, n in inputs]
    out_idx = {fl.name: k for k, fl in enumerate(outputs)}
    nout, nin, nn = len(outputs), len(inputs), len(nodes)
    if nin > 31:
        sys.exit("at most 31 inputs (alpha is an int bitmask)")

    tmax = stop + max(max(fl.periods) for fl in flows) + max(fl.start for fl in flows)
    if tmax > 255 or 3 * tmax + 2 > 32000:
        sys.exit("timestamps must fit in a byte: lower stop/periods/start")

    def lo_hi(items, owner):
        lo, hi = [], []
        for n in nodes:
            ks = [k for k, it in enumerate(items) if owner(it) == n]
            lo.append(ks[0] if ks else 0)
            hi.append(ks[-1] + 1 if ks else 0)
        return lo, hi

    out_lo, out_hi = lo_hi(outputs, lambda fl: fl.source)
    in_lo, in_hi = lo_hi(inputs, lambda it: it[1])
    maxout = max([1] + [h - l for l, h in zip(out_lo, out_hi)])
    maxin = max([1] + [h - l for l, h in zip(in_lo, in_hi)])

    sinks_mask = []
    for fl in outputs:
        mask = 0
        for j, (g, sink) in enumerate(inputs):
            if g is fl:
                mask |= 1 << j
        sinks_mask.append(mask)
    maxp = max(len(fl.periods) for fl in flows)
    delta_rows = []
    for fl in outputs:
        delta_rows.append([fl.periods[p % len(fl.periods)] for p in range(maxp)])

    L = []
    L.append(f"/* Generated by gen_model.py from {os.path.basename(topo_path)} -- do not edit. */")
    L.append(f"/* stop = {stop}, queue = {queue} */")
    L.append("/* nodes:")
    for i, n in enumerate(nodes):
        L.append(f" *   {i} {n}: outputs {out_lo[i]}..{out_hi[i] - 1}, inputs {in_lo[i]}..{in_hi[i] - 1}")
    L.append(" * outputs:")
    for k, fl in enumerate(outputs):
        kind = "event" if fl.ev else "obs" if fl.obs else "pred"
        per = "-" if fl.ev else ",".join(map(str, fl.periods))
        L.append(f" *   {k} {fl.name} ({kind}, period {per}, start {fl.start}) {fl.source} -> {' '.join(fl.sinks)}")
    L.append(" * inputs:")
    for j, (fl, sink) in enumerate(inputs):
        L.append(f" *   {j} {sink} <- {fl.name} (output {out_idx[fl.name]}, buffer {caps[j]})")
    L.append(" */")
    L.append(f"#define NNODES {nn}")
    L.append(f"#define NOUT {max(nout, 1)}")
    L.append(f"#define NIN {max(nin, 1)}")
    L.append(f"#define MAXOUT {maxout}")
    L.append(f"#define MAXIN {maxin}")
    L.append(f"#define QCAP {max(caps or [queue])}")
    L.append(f"#define STOP {stop}")
    L.append(cond_macro("OUT_LO", "n", out_lo))
    L.append(cond_macro("OUT_HI", "n", out_hi))
    L.append(cond_macro("IN_LO", "n", in_lo))
    L.append(cond_macro("IN_HI", "n", in_hi))
    L.append(cond_macro("OUT_OBS", "k", [1 if fl.obs else 0 for fl in outputs]))
    L.append(cond_macro("OUT_START", "k", [fl.start for fl in outputs]))
    L.append(cond_macro("OUT_NP", "k", [len(fl.periods) for fl in outputs]))
    L.append(cond_macro("OUT_SINKS", "k", sinks_mask))
    L.append(cond_macro("IN_SRC", "j", [out_idx[fl.name] for fl, _ in inputs] or [0]))
    L.append(cond_macro("IN_CAP", "j", caps or [queue]))
    L.append(cond_macro("IN_NODE", "j", [nodes.index(sink) for _, sink in inputs] or [0]))
    # Names for the trail printouts: mtype constants n_<node>, f_<flow>.
    L.append("mtype = { " + ", ".join([f"n_{x}" for x in nodes] + [f"f_{fl.name}" for fl in outputs]) + " };")
    L.append(cond_macro("NODE_NAME", "n", [f"n_{x}" for x in nodes]))
    L.append(cond_macro("OUT_NAME", "k", [f"f_{fl.name}" for fl in outputs]))
    # OUT_DELTA(k, p): row by output, then column by period index.
    cols = [cond_macro(f"OUT_DELTA_{k}", "p", row) for k, row in enumerate(delta_rows)]
    L += cols
    expr = f"OUT_DELTA_{nout - 1}(p)"
    for k in range(nout - 2, -1, -1):
        expr = f"((k) == {k} -> OUT_DELTA_{k}(p) : {expr})"
    L.append(f"#define OUT_DELTA(k, p) {expr}")
    L.append("#define SERVE_OPTIONS " + " ".join(f"SERVE({j})" for j in range(nin)))
    blocked = " && ".join(f"((alpha & (1 << {j})) == 0 || len(B[{j}]) >= IN_CAP({j}))" for j in range(nin))
    L.append(f"#define POLL_BLOCKED ({blocked or '1'})")
    if any(fl.ev for fl in flows):
        L.append("#define EVENTS")
        L.append("#define EV_SERVE_OPTIONS " + " ".join(f"EVSERVE({j})" for j in range(nin)))
        L.append(cond_macro("OUT_EV", "k", [1 if fl.ev else 0 for fl in outputs]))
        L.append(cond_macro("IN_EV", "j", [1 if fl.ev else 0 for fl, _ in inputs] or [0]))
        changed = []
        for nd in nodes:
            js = [j for j, (fl, _) in enumerate(inputs) if fl.ev and fl.source == nd]
            changed.append("(" + " || ".join(f"fresh[{j}]" for j in js) + ")" if js else "0")
        L.append(cond_macro("REQ_CHANGED", "n", changed))
    L.append("")

    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "dsaam_node.pml"), encoding="utf-8") as f:
        L.append(f.read())

    L.append("init {")
    L.append("  byte n;")
    L.append("  atomic {")
    if any(fl.ev for fl in flows):
        L.append("    n = 0;")
        L.append("    do")
        L.append("    :: n < NIN -> req[n] = NOREQ; n++")
        L.append("    :: else -> break")
        L.append("    od;")
        L.append("    n = 0;")
        L.append("    do")
        L.append("    :: n < NOUT -> gr[n] = OUT_START(n); n++")
        L.append("    :: else -> break")
        L.append("    od;")
    L.append("    n = 0;")
    L.append("    do")
    L.append("    :: n < NNODES -> run node(n); n++")
    L.append("    :: else -> break")
    L.append("    od")
    L.append("  }")
    L.append("}")
    return "\n".join(L) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("topology")
    ap.add_argument("-o", "--output", required=True, help="the .pml to write")
    ap.add_argument("--stop", type=int, help="override the stop time")
    ap.add_argument("--queue", type=int, help="override the buffer capacity")
    a = ap.parse_args()
    text = generate(a.topology, a.stop, a.queue)
    with open(a.output, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    main()
