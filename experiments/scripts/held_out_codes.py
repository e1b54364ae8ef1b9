#!/usr/bin/env python3
"""What the DGRL codes do with the held-out goals (experiments/held_out_goals/README.md). For each
bottleneck run (variant gGlC) of the study, `dgrl graph stats RUN --goal-grid 0.5 --json` over
the maze's free space gives, per code group, the normalized mutual information of its code with
the grid's x column and y row, and for the G cell's 64 grid points (the task's held-out goals
under both protocols' evaluation; training targets them only under `corridor`) how many get a
code tuple that goals outside the cell also get (they collapse onto a trained region), a new
tuple of group codes all used outside (composed from trained factors: the case the seed's
Theorem 1 is about), or a group code used only inside; and how far they decode from themselves
against the goals outside. Each run's answer is kept beside its record as goal_grid.json, so the
table can be made again from the records alone (--records-only).

    python3 experiments/scripts/held_out_codes.py --runs runs/held_out_goals \
        --records experiments/runs/held_out_goals --dgrl runs/bin/dgrl-55ee020 --seeds 10 11 12 13 14
"""
import argparse
import json
import os
import re
import subprocess
from collections import defaultdict
from pathlib import Path


def goal_grid(dgrl, run):
    out = subprocess.run([dgrl, "graph", "stats", str(run), "--goal-grid", "0.5", "--json"],
                         check=True, capture_output=True, text=True,
                         env={**os.environ, "OPENBLAS_NUM_THREADS": "1"}).stdout
    return json.loads(out)["goal_grid"]


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=Path, help="the study's run directories (with checkpoints)")
    ap.add_argument("--records", type=Path, required=True, help="the kept records")
    ap.add_argument("--dgrl", default="build/bin/dgrl")
    ap.add_argument("--seeds", type=int, nargs="+", required=True)
    ap.add_argument("--records-only", action="store_true", help="read goal_grid.json only")
    a = ap.parse_args()
    rows = defaultdict(list)  # (protocol, variant) -> per-seed goal grids
    for protocol in ("corridor", "holdout"):
        for seed in a.seeds:
            for rec in sorted((a.records / protocol).glob(f"*-g*l*_s{seed}")):
                kept = rec / "goal_grid.json"
                if not kept.exists() and not a.records_only:
                    run = a.runs / protocol / rec.name
                    if not (run / "checkpoints").exists():
                        continue
                    kept.write_text(json.dumps(goal_grid(a.dgrl, run), indent=1) + "\n")
                if kept.exists():
                    variant = re.sub(r"_s\d+$", "", rec.name)
                    rows[(protocol, variant)].append(json.loads(kept.read_text()))
    print("| protocol | variant | seeds | NMI with x, y of the group most about x | of the group "
          "most about y | G-cell points: shared with outside / new tuple of outside codes / "
          "a code only inside (of 64) | decoding distance, G cell / outside (m) |")
    print("|---|---|---|---|---|---|---|")
    for (protocol, variant), grids in sorted(rows.items()):
        bx = [max(g["groups"], key=lambda k: k["nmi_x"] - k["nmi_y"]) for g in grids]
        by = [max(g["groups"], key=lambda k: k["nmi_y"] - k["nmi_x"]) for g in grids]
        h = [g["held_out"] for g in grids if "held_out" in g]  # corridor holds nothing out
        one = len(grids[0]["groups"]) == 1
        gx = f"{mean([b['nmi_x'] for b in bx]):.2f}, {mean([b['nmi_y'] for b in bx]):.2f}"
        gy = "(one group)" if one else \
            f"{mean([b['nmi_x'] for b in by]):.2f}, {mean([b['nmi_y'] for b in by]):.2f}"
        if h:
            cells = (f"{mean([x['shared_with_outside'] for x in h]):.1f} / "
                     f"{mean([x['composed_from_outside_codes'] for x in h]):.1f} / "
                     f"{mean([x['with_codes_only_inside'] for x in h]):.1f} | "
                     f"{mean([x['mean_decoding_distance'] for x in h]):.2f} / "
                     f"{mean([x['mean_decoding_distance_outside'] for x in h]):.2f}")
        else:
            cells = "- | -"
        print(f"| {protocol} | {variant} | {len(grids)} | {gx} | {gy} | {cells} |")


if __name__ == "__main__":
    main()
