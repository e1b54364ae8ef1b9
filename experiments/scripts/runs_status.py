#!/usr/bin/env python3
"""Where every training run under runs/ stands, to pick up long runs across sessions.

One line per run directory (runs/<task>/<name> with a config.yaml): its latest metrics step
against total_steps, the latest checkpoint's step, the last evaluation's success and final
distance, whether it finished (final_eval.json), and the builds that trained it (history.json,
older runs have none and show "-"). Reads files only; runs nothing.
  experiments/scripts/runs_status.py [RUNS_ROOT, default runs]
"""
import csv
import json
import os
import re
import sys


def total_steps(config_path):
    with open(config_path) as f:
        for line in f:
            m = re.match(r"^total_steps:\s*(\d+)", line)
            if m:
                return int(m.group(1))
    return None


def last_row(metrics_path):
    row = None
    try:
        with open(metrics_path) as f:
            for row in csv.DictReader(f):
                pass
    except FileNotFoundError:
        pass
    return row


def latest_checkpoint(run):
    ckpts = os.path.join(run, "checkpoints")
    if not os.path.isdir(ckpts):
        return None
    steps = [int(m.group(1)) for n in os.listdir(ckpts) if (m := re.match(r"ckpt_(\d+)\.bin$", n))]
    return max(steps) if steps else None


def builds(run):
    """The commits that trained the run, in order, e.g. 'c40fa76' or 'c40fa76>1a2b3c4'."""
    try:
        with open(os.path.join(run, "history.json")) as f:
            entries = json.load(f)
    except (FileNotFoundError, ValueError):
        return "-"
    seen = []
    for e in entries:
        c = e.get("commit", "?") + (".dirty" if e.get("dirty") else "")
        if not seen or seen[-1] != c:
            seen.append(c)
    return ">".join(seen) or "-"


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "runs"
    print(f"{'run':44} {'step':>9} {'of':>9} {'ckpt':>9} {'eval':>5} {'dist':>6}  {'builds':16} state")
    for task in sorted(os.listdir(root)):
        tdir = os.path.join(root, task)
        if not os.path.isdir(tdir):
            continue
        for name in sorted(os.listdir(tdir)):
            run = os.path.join(tdir, name)
            if not os.path.isfile(os.path.join(run, "config.yaml")):
                continue
            row = last_row(os.path.join(run, "metrics.csv")) or {}
            total = total_steps(os.path.join(run, "config.yaml"))
            ckpt = latest_checkpoint(run)
            final = os.path.join(run, "final_eval.json")
            if os.path.isfile(final):
                with open(final) as f:
                    state = f"done: final success {json.load(f)['success_rate']:.2f}"
            elif ckpt is not None:
                state = "resumable"
            else:
                state = "no checkpoint"
            step = row.get("step", "-")
            succ = row.get("eval/success_rate", "")
            dist = row.get("eval/final_distance", "")
            succ = f"{float(succ):.2f}" if succ not in ("", None) else "-"
            dist = f"{float(dist):.1f}" if dist not in ("", None) else "-"
            print(f"{task + '/' + name:44} {step:>9} {total or '-':>9} {ckpt if ckpt is not None else '-':>9} "
                  f"{succ:>5} {dist:>6}  {builds(run):16} {state}")


if __name__ == "__main__":
    main()
