#!/usr/bin/env python3
"""Tables the held-out-goal study (experiments/held_out_goals/README.md). Per run: the final
evaluation's success and final distance on the five G-cell goals. Per protocol and variant over
the given seeds: mean success with a 95% percentile-bootstrap interval, the IQM (25% trimmed
mean, as rliable computes it) with its bootstrap interval, and k of N >= 0.8; then per variant
the generalization gap, corridor minus holdout, with a bootstrap interval over seeds resampled
in pairs (the same seed's two runs); last, per goal, the episodes that reached it and where the
final evaluation's episodes ended on average (RUN/plans.jsonl). Percentile intervals of a
success rate stay in [0, 1].

    python3 experiments/scripts/held_out_goals_table.py runs/held_out_goals --seeds 10 11 12 13 14
"""
import argparse
import json
import random
import re
from collections import defaultdict
from pathlib import Path


def iqm(xs):
    xs = sorted(xs)
    k = int(0.25 * len(xs))  # scipy.stats.trim_mean(xs, 0.25), which rliable's IQM calls
    mid = xs[k:len(xs) - k]
    return sum(mid) / len(mid)


def mean(xs):
    return sum(xs) / len(xs)


def bootstrap(xs, stat, reps=10000, seed=0):
    rng = random.Random(seed)
    vals = sorted(stat([rng.choice(xs) for _ in xs]) for _ in range(reps))
    return vals[int(0.025 * reps)], vals[int(0.975 * reps) - 1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("root", type=Path)
    ap.add_argument("--seeds", type=int, nargs="+", required=True)
    a = ap.parse_args()
    res = defaultdict(dict)  # (protocol, variant) -> seed -> (success, distance)
    ends = defaultdict(lambda: defaultdict(list))  # (protocol, variant) -> goal -> episodes
    for fe in sorted(a.root.glob("*/*_s*/final_eval.json")):
        run = fe.parent
        m = re.fullmatch(r"(.+)_s(\d+)", run.name)
        if not m or int(m.group(2)) not in a.seeds:
            continue
        j = json.loads(fe.read_text())
        res[(run.parent.name, m.group(1))][int(m.group(2))] = (j["success_rate"],
                                                               j["mean_final_distance"])
        plans = run / "plans.jsonl"
        for line in plans.read_text().splitlines() if plans.exists() else []:
            e = json.loads(line)
            ends[(run.parent.name, m.group(1))][tuple(e["goal"])].append(e)
    print("| protocol | variant | seeds | per seed | mean [95% CI] | IQM [95% CI] | k of N >= 0.8 "
          "| final distance |")
    print("|---|---|---|---|---|---|---|---|")
    for (p, v), by_seed in sorted(res.items()):
        xs = [by_seed[s][0] for s in sorted(by_seed)]
        d = mean([by_seed[s][1] for s in by_seed])
        lo, hi = bootstrap(xs, mean)
        ilo, ihi = bootstrap(xs, iqm)
        per = ", ".join(f"{x:.2f}" for x in xs)
        print(f"| {p} | {v} | {len(xs)} | {per} | {mean(xs):.2f} [{lo:.2f}, {hi:.2f}] | "
              f"{iqm(xs):.2f} [{ilo:.2f}, {ihi:.2f}] | {sum(x >= 0.8 for x in xs)} of {len(xs)} "
              f"| {d:.2f} |")
    print()
    print("| variant | seeds | gap: corridor - holdout, mean [95% CI] |")
    print("|---|---|---|")
    for v in sorted({v for (_, v) in res}):
        c, h = res.get(("corridor", v), {}), res.get(("holdout", v), {})
        both = sorted(set(c) & set(h))
        if not both:
            continue
        gaps = [c[s][0] - h[s][0] for s in both]
        lo, hi = bootstrap(gaps, mean)
        print(f"| {v} | {len(both)} | {mean(gaps):+.2f} [{lo:+.2f}, {hi:+.2f}] |")
    goals = sorted({g for by_goal in ends.values() for g in by_goal})
    if not goals:
        return
    print()
    print("| protocol | variant | " + " | ".join(f"goal ({g[0]:g}, {g[1]:g})" for g in goals) + " |")
    print("|---|---|" + "---|" * len(goals))
    for key, by_goal in sorted(ends.items()):
        cells = []
        for g in goals:
            eps = by_goal.get(g, [])
            if not eps:
                cells.append("-")
                continue
            ex = mean([e["end"][0] for e in eps])
            ey = mean([e["end"][1] for e in eps])
            cells.append(f"{sum(e['success'] for e in eps)}/{len(eps)}, ends ({ex:.1f}, {ey:.1f})")
        print(f"| {key[0]} | {key[1]} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
