#!/usr/bin/env python3
"""The distractors study as markdown tables: one row per model with the mean over seeds and
each seed's value, then each model's per-group NMI (cell, lamps, scene) for its first seed.

Reads experiments/runs/distractors/<model>_s<seed>/result.json (kept by distractors_study.sh).
  experiments/scripts/distractors_table.py [--root experiments/runs/distractors]
"""
import argparse
import glob
import json
import os
import re

MODELS = ["autoencoder", "autoencoder_dgrl", "inverse", "inverse_dgrl", "inverse_dgrl_vib"]
COLS = [("state_accuracy", "state accuracy (higher better)", "{:.3f}"),
        ("image_noise", "image noise: clean-frame MSE (lower better)", "{:.4f}"),
        ("temporal_noise", "temporal noise: R^2 of t (lower better)", "{:.3f}"),
        ("lamp_accuracy", "lamp colour accuracy (lower better)", "{:.3f}")]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--root", default="experiments/runs/distractors")
    a = p.parse_args()
    runs = {}
    for f in sorted(glob.glob(os.path.join(a.root, "*_s*", "result.json"))):
        m = re.match(r"(.+)_s(\d+)$", os.path.basename(os.path.dirname(f)))
        runs.setdefault(m.group(1), {})[int(m.group(2))] = json.load(open(f))
    seeds = sorted({s for r in runs.values() for s in r})
    print("| model | seeds | " + " | ".join(c[1] for c in COLS) + " |")
    print("|---|---|" + "---|" * len(COLS))
    for model in MODELS:
        if model not in runs:
            continue
        r = runs[model]
        cells = []
        for key, _, fmt in COLS:
            vals = [r[s][key] for s in sorted(r)]
            mean = sum(vals) / len(vals)
            each = ", ".join(fmt.format(v) for v in vals)
            cells.append(f"**{fmt.format(mean)}** ({each})")
        print(f"| `{model}` | {', '.join(str(s) for s in sorted(r))} | " + " | ".join(cells) + " |")
    first = next(iter(runs.values()))
    r0 = first[sorted(first)[0]]
    print()
    print(f"Chance: state {r0['state_chance']:.3f} (the commonest test cell), lamps "
          f"{r0['lamp_chance']:.3f}; the mean clean frame's image noise "
          f"{r0['image_noise_mean_frame']:.4f} (seed {sorted(first)[0]}). "
          f"{r0['train_samples']} training and {r0['test_samples']} test samples per seed.")
    print()
    print("Per code group (first seed of each model with the bottleneck): NMI of the group's code "
          "with (cell, lamp 0, lamp 1, scene), and its perplexity of 16 codes.")
    print()
    for model in MODELS:
        if model not in runs:
            continue
        s0 = sorted(runs[model])[0]
        r = runs[model][s0]
        if not r.get("group_nmi"):
            continue
        groups = "; ".join(
            "g{}: ({})".format(g, ", ".join(f"{v:.2f}" for v in row)) for g, row in enumerate(r["group_nmi"]))
        ppl = ", ".join(f"{v:.1f}" for v in r["perplexity"])
        print(f"- `{model}` seed {s0}: {groups}; perplexity {ppl}")
    print()
    print("Wall clock per run (train + probes, s): " + "; ".join(
        f"{m} " + ", ".join(f"{runs[m][s]['train_seconds'] + runs[m][s]['probe_seconds']:.0f}"
                            for s in sorted(runs[m])) for m in MODELS if m in runs))


if __name__ == "__main__":
    main()
