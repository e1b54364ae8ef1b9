#!/usr/bin/env python3
"""Window means of metrics.csv columns, side by side for several runs (a markdown table).

Each row is a window of --every env steps ending at that step; each cell is the mean of the run's
rows in the window (periodic evaluations and rollout rates are noisy: 10-20 episodes a row).
Runs without rows in a window show "-".
  experiments/scripts/metrics_table.py RUN_DIR... [--columns eval/final_distance,rollout/success_rate]
                                 [--every 50000] [--until STEP]
"""
import argparse
import csv
import os


def load(run, columns):
    rows = []
    with open(os.path.join(run, "metrics.csv")) as f:
        for r in csv.DictReader(f):
            vals = {}
            for c in columns:
                if r.get(c) not in (None, ""):
                    vals[c] = float(r[c])
            rows.append((int(r["step"]), vals))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--columns", default="eval/final_distance,rollout/success_rate")
    ap.add_argument("--every", type=int, default=50000)
    ap.add_argument("--until", type=int, default=0)
    a = ap.parse_args()
    columns = a.columns.split(",")
    data = {run: load(run, columns) for run in a.runs}
    last = max((rows[-1][0] for rows in data.values() if rows), default=0)
    if a.until:
        last = min(last, a.until)
    names = [os.path.basename(os.path.normpath(r)) for r in a.runs]
    if len(set(names)) < len(names):  # same run name under two tasks' folders: keep the folder
        names = ["/".join(os.path.normpath(r).split(os.sep)[-2:]) for r in a.runs]
    print("| steps | " + " | ".join(f"{n} {c}" for c in columns for n in names) + " |")
    print("|---" * (1 + len(columns) * len(names)) + "|")
    end = a.every
    while end <= last + a.every - 1:
        cells = []
        for c in columns:
            for run in a.runs:
                v = [vals[c] for s, vals in data[run]
                     if end - a.every < s <= min(end, last) and c in vals]
                cells.append(f"{sum(v) / len(v):.2f}" if v else "-")
        print(f"| {end - a.every + 1}-{min(end, last)} | " + " | ".join(cells) + " |")
        end += a.every


if __name__ == "__main__":
    main()
