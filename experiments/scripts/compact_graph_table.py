#!/usr/bin/env python3
"""Tables the compact-abstraction runs (experiments/compact_graph/README.md): per run, the graph's
nodes and edges at the end, the median distance from a free-space goal to its code's decoded
prototype (`dgrl graph stats RUN --goal-grid 0.5`: the size of a code's region), the final
evaluation's success, final distance and path ratio, and the wall time; then, per variant over
its fresh seeds (10 and up: seed 0 chose the variants), the mean success with a 95%
percentile-bootstrap interval and k of N >= 0.8.

    python3 experiments/scripts/compact_graph_table.py runs/compact_graph/pointmaze-u/*_s*/
"""
import csv
import json
import random
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

DGRL = "build/bin/dgrl"


def grid_median(run):
    out = subprocess.run([DGRL, "graph", "stats", str(run), "--goal-grid", "0.5"],
                         capture_output=True, text=True, timeout=300).stdout
    m = re.search(r"median ([0-9.]+)", out)
    return float(m.group(1)) if m else float("nan")


def bootstrap(xs, reps=10000, seed=0):
    rng = random.Random(seed)
    means = sorted(sum(rng.choice(xs) for _ in xs) / len(xs) for _ in range(reps))
    return means[int(0.025 * reps)], means[int(0.975 * reps) - 1]


def main():
    runs = [Path(a) for a in sys.argv[1:] if (Path(a) / "final_eval.json").exists()]
    print("| run | nodes | edges | median code radius (m) | success | final distance | path ratio | wall (s) |")
    print("|---|---|---|---|---|---|---|---|")
    by_variant = defaultdict(list)
    for r in sorted(runs):
        fe = json.loads((r / "final_eval.json").read_text())
        rows = list(csv.DictReader(open(r / "metrics.csv")))
        last = rows[-1]
        succ = fe["success_rate"]
        seed = int(re.search(r"_s(\d+)$", r.name).group(1))
        if seed >= 10:
            by_variant[f"{r.parent.name}/{re.sub(r'_s[0-9]+$', '', r.name)}"].append(succ)
        wall = float(last["time/elapsed_s"])
        ratio = f"{fe['path_ratio']:.2f}" if succ > 0 else "-"
        print(f"| {r.parent.name}/{r.name} | {last['graph/nodes']} | {last['graph/edges']} | "
              f"{grid_median(r):.2f} | {succ:.2f} | {fe['mean_final_distance']:.2f} | {ratio} | "
              f"{wall:.0f} |")
    print()
    print("| variant (fresh seeds) | seeds | mean success [95% bootstrap CI] | k of N >= 0.8 |")
    print("|---|---|---|---|")
    for v, xs in sorted(by_variant.items()):
        lo, hi = bootstrap(xs)
        k = sum(x >= 0.8 for x in xs)
        print(f"| {v} | {len(xs)} | {sum(xs) / len(xs):.2f} [{lo:.2f}, {hi:.2f}] | {k} of {len(xs)} |")


if __name__ == "__main__":
    main()
