#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes test/ground_station/error_model/data/networkx_resistance.json: a few weighted
graphs and their resistance distances by networkx (weights are conductances:
invert_weight=False), against which resistance_distance_test checks ResistanceDistance.
Run with a python3 that has networkx (>= 3.1) and numpy, e.g. Debian's python3 with a
networkx on PYTHONPATH:  python3 make_networkx_reference.py OUT.json
"""
import json
import random
import sys

import networkx as nx


def graph(seed, n, p):
    rng = random.Random(seed)
    g = nx.Graph()
    g.add_nodes_from(range(n))
    for k in range(n - 1):  # spanning path: connected
        g.add_edge(k, k + 1, weight=round(rng.uniform(0.1, 3.0), 6))
    for k in range(n):
        for l in range(k + 2, n):
            if rng.random() < p:
                g.add_edge(k, l, weight=round(rng.uniform(0.1, 3.0), 6))
    return g


def main():
    out = []
    for seed, n, p in [(1, 6, 0.4), (2, 12, 0.2), (3, 25, 0.1)]:
        g = graph(seed, n, p)
        r = nx.resistance_distance(g, weight="weight", invert_weight=False)
        out.append({
            "n": n,
            "edges": [[int(i), int(j), d["weight"]] for i, j, d in g.edges(data=True)],
            "resistance": [[float(r[i][j]) for j in range(n)] for i in range(n)],
        })
    with open(sys.argv[1], "w") as f:
        json.dump({"networkx_version": nx.__version__, "graphs": out}, f, indent=1)


if __name__ == "__main__":
    main()
