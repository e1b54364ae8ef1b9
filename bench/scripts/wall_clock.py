#!/usr/bin/env python3
"""Wall clock per 1M env steps of finished runs, and where it went (a markdown table).

For each run directory (runs/<task>/<name> or its kept record bench/results/runs/<task>/<name>),
the last metrics.csv row's time/ columns: total wall time (the run's own, over every session it
spanned), updates (low level, manager, adjacency network), env steps, periodic evaluations,
high-level decisions (planning), goal-graph rebuilds, and the rest (replay inserts, logging,
checkpoints). history.json names the builds and hosts that trained it.
  bench/scripts/wall_clock.py RUN_DIR... [--min-steps 1000000]
"""
import argparse
import csv
import json
import os


def row(run):
    with open(os.path.join(run, "metrics.csv")) as f:
        last = list(csv.DictReader(f))[-1]
    t = {k[5:]: float(v) for k, v in last.items() if k.startswith("time/") and v != ""}
    builds = []
    try:
        with open(os.path.join(run, "history.json")) as f:
            for h in json.load(f):
                if h.get("commit") and h["commit"] not in builds:
                    builds.append(h["commit"])
    except (OSError, ValueError):
        pass
    return int(last["step"]), t, builds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--min-steps", type=int, default=1)
    a = ap.parse_args()
    print("| run | steps | wall s | h per 1M | update % | env % | eval % | plan % | graph % | rest % | builds |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for run in a.runs:
        steps, t, builds = row(run)
        if steps < a.min_steps:
            continue
        total = t["elapsed_s"]
        parts = [t.get(k, 0.0) for k in ("update_s", "env_s", "eval_s", "plan_s", "graph_s")]
        rest = max(0.0, total - sum(parts))
        pct = " | ".join(f"{100 * p / total:.1f}" for p in parts + [rest])
        name = run.rstrip("/").replace("bench/results/runs/", "").replace("runs/", "")
        print(f"| {name} | {steps} | {total:,.0f} | {total / steps * 1e6 / 3600:.2f} | {pct} | "
              f"{', '.join(builds)} |")


if __name__ == "__main__":
    main()
