#!/usr/bin/env python3
"""Wall clock per 1M env steps of finished runs, and where it went (a markdown table).

For each run directory (runs/<task>/<name> or its kept record experiments/runs/<task>/<name>),
the last metrics.csv row's time/ columns: total wall time (the run's own, over every session it
spanned), updates (low level, manager, adjacency network), env steps, periodic evaluations,
high-level decisions (planning), goal-graph rebuilds, and the rest (replay inserts, logging,
checkpoints). history.json names the builds that trained it, and the machines: its "cpu" field
(model name, family and model numbers, CPUs, vector extension; builds from 2026-12-18 on), else
the OpenBLAS kernel set the run used ("kernels: SkylakeX"), which tells this project's machines
apart where the model name does not (all report "AMD EPYC"): SkylakeX on the AVX-512 Zen 5,
Sandybridge on the AVX2 Zen 1.
  experiments/scripts/wall_clock.py RUN_DIR... [--min-steps 1000000]
"""
import argparse
import csv
import json
import os


def row(run):
    with open(os.path.join(run, "metrics.csv")) as f:
        last = list(csv.DictReader(f))[-1]
    t = {k[5:]: float(v) for k, v in last.items() if k.startswith("time/") and v != ""}
    builds, machines = [], []
    try:
        with open(os.path.join(run, "history.json")) as f:
            for h in json.load(f):
                if h.get("commit") and h["commit"] not in builds:
                    builds.append(h["commit"])
                m = h.get("cpu") or kernels(h.get("blas", ""))
                if m and m not in machines:
                    machines.append(m)
    except (OSError, ValueError):
        pass
    return int(last["step"]), t, builds, machines


def kernels(blas):
    """ "kernels: X" from a history event's blas line ("BLAS: OpenBLAS SkylakeX (...)")."""
    words = blas.split()
    if len(words) >= 3 and words[0] == "BLAS:" and words[1] == "OpenBLAS":
        return "kernels: " + words[2]
    return ""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--min-steps", type=int, default=1)
    a = ap.parse_args()
    print("| run | steps | wall s | h per 1M | update % | env % | eval % | plan % | graph % | rest % | builds | machine |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for run in a.runs:
        steps, t, builds, machines = row(run)
        if steps < a.min_steps:
            continue
        total = t["elapsed_s"]
        parts = [t.get(k, 0.0) for k in ("update_s", "env_s", "eval_s", "plan_s", "graph_s")]
        rest = max(0.0, total - sum(parts))
        pct = " | ".join(f"{100 * p / total:.1f}" for p in parts + [rest])
        name = run.rstrip("/").replace("experiments/runs/", "").replace("runs/", "")
        print(f"| {name} | {steps} | {total:,.0f} | {total / steps * 1e6 / 3600:.2f} | {pct} | "
              f"{', '.join(builds)} | {'; '.join(machines) or '-'} |")


if __name__ == "__main__":
    main()
