#!/usr/bin/env python3
"""Summarize learning runs (runs/bench/<name>/) into <out>.md and a curves CSV.

    python3 experiments/scripts/summarize.py --runs runs/bench --prefix u_ --out experiments/pointmaze_u/pointmaze_u
"""
import argparse
import csv
import glob
import json
import os
import platform
import subprocess


def machine():
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.node()}: {os.cpu_count()} cores, {cpu}, {platform.platform()}"


def commit():
    try:
        return subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], text=True).strip()
    except Exception:
        return "unknown"


def write_svg(path, curves, names, title):
    """Eval success against env steps, one polyline per run (graph runs solid, others dashed)."""
    W, H, L, B, T, R = 720, 360, 60, 40, 30, 170
    xmax = max(c["step"] for c in curves) or 1
    px = lambda x: L + (W - L - R) * x / xmax
    py = lambda y: H - B - (H - B - T) * y
    colors = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{L}" y="18" font-size="13">{title}</text>']
    for y in (0, 0.25, 0.5, 0.75, 1.0):
        out.append(f'<line x1="{L}" x2="{W - R}" y1="{py(y):.1f}" y2="{py(y):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{L - 6}" y="{py(y) + 4:.1f}" text-anchor="end">{y:.2f}</text>')
    for i in range(0, 6):
        x = xmax * i / 5
        out.append(f'<text x="{px(x):.1f}" y="{H - B + 16}" text-anchor="middle">{int(x/1000)}k</text>')
    out.append(f'<text x="{(L + W - R) / 2}" y="{H - 6}" text-anchor="middle">environment steps</text>')
    out.append(f'<text x="14" y="{(H - B + T) / 2}" transform="rotate(-90 14 {(H - B + T) / 2})" '
               'text-anchor="middle">eval success rate</text>')
    for k, n in enumerate(names):
        pts = sorted((c["step"], c["eval_success_rate"]) for c in curves if c["run"] == n)
        col = colors[k % len(colors)]
        dash = "" if "graph" in n else ' stroke-dasharray="5,3"'
        poly = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts)
        out.append(f'<polyline fill="none" stroke="{col}" stroke-width="1.8"{dash} points="{poly}"><title>{n}</title></polyline>')
        out.append(f'<line x1="{W - R + 10}" x2="{W - R + 30}" y1="{T + 14 * k}" y2="{T + 14 * k}" stroke="{col}" stroke-width="2"{dash}/>')
        out.append(f'<text x="{W - R + 34}" y="{T + 14 * k + 4}">{n}</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--runs", default="runs/bench")
    p.add_argument("--prefix", default="")
    p.add_argument("--out", required=True)
    p.add_argument("--command", default="experiments/scripts/learning_runs.sh")
    p.add_argument("--provenance", default="", help="replaces the commit line (how the runs map "
                   "to commits, when they were made from an uncommitted tree)")
    a = p.parse_args()
    rows, curves = [], []
    for d in sorted(glob.glob(os.path.join(a.runs, a.prefix + "*"))):
        if not os.path.isdir(d):
            continue
        name = os.path.basename(d)
        metrics = list(csv.DictReader(open(os.path.join(d, "metrics.csv"))))
        if not metrics:
            continue
        final = {}
        if os.path.exists(os.path.join(d, "final_eval.json")):
            final = json.load(open(os.path.join(d, "final_eval.json")))
        first = {t: next((int(float(m["step"])) for m in metrics
                          if float(m["eval/success_rate"]) >= t), None) for t in (0.5, 0.8, 0.9)}
        last = metrics[-1]
        total = float(last["time/elapsed_s"])
        rows.append({
            "run": name,
            "steps": int(float(last["step"])),
            "final_success": final.get("success_rate"),
            "final_episodes": final.get("episodes"),
            "first_0.5": first[0.5], "first_0.8": first[0.8], "first_0.9": first[0.9],
            "wall_s": total,
            "steps_per_s": float(last["time/steps_per_s"]),
            "update_share": float(last["time/update_s"]) / total if total else 0,
            "env_share": float(last["time/env_s"]) / total if total else 0,
            "plan_share": float(last["time/plan_s"]) / total if total else 0,
            "graph_nodes": int(float(last["graph/nodes"])),
        })
        for m in metrics:
            curves.append({"run": name, "step": int(float(m["step"])),
                           "eval_success_rate": float(m["eval/success_rate"]),
                           "rollout_success_rate": float(m["rollout/success_rate"])})
    with open(a.out + "_curves.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["run", "step", "eval_success_rate",
                                          "rollout_success_rate"])
        w.writeheader()
        w.writerows(curves)
    fmt = lambda v, spec="{:.2f}": "-" if v is None else spec.format(v)
    lines = [f"# Learning runs: {a.prefix or 'all'}", "",
             f"- command: `{a.command}`, then `python3 experiments/scripts/summarize.py --runs {a.runs} "
             f"--prefix {a.prefix} --out {a.out}`",
             f"- commit: {a.provenance or commit()}", f"- machine: {machine()}",
             "- two runs at a time on the 2 cores, one torch/OpenBLAS thread each; wall time is "
             "per run while sharing the machine", "",
             "| run | steps | final success (episodes) | first eval >= 0.5 / 0.8 / 0.9 at step | "
             "wall s | env steps/s | share updates / env / planning | graph nodes |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['run']} | {r['steps']} | {fmt(r['final_success'])} ({r['final_episodes']}) | "
            f"{r['first_0.5'] or '-'} / {r['first_0.8'] or '-'} / {r['first_0.9'] or '-'} | "
            f"{r['wall_s']:.0f} | {r['steps_per_s']:.0f} | {r['update_share']:.2f} / "
            f"{r['env_share']:.2f} / {r['plan_share']:.3f} | {r['graph_nodes']} |")
    lines += ["", "Evaluation success per evaluation point (10 episodes each; the final row of "
              "each run is the 50-episode final evaluation in the table above) is in "
              f"`{os.path.basename(a.out)}_curves.csv`.", ""]
    # compact curve table
    names = [r["run"] for r in rows]
    steps = sorted({c["step"] for c in curves})
    if names:
        lines.append("| step | " + " | ".join(names) + " |")
        lines.append("|---" * (len(names) + 1) + "|")
        by = {(c["run"], c["step"]): c["eval_success_rate"] for c in curves}
        for s in steps:
            lines.append(f"| {s} | " + " | ".join(fmt(by.get((n, s))) for n in names) + " |")
    if names:
        write_svg(a.out + "_curves.svg", curves, names,
                  f"{a.prefix.rstrip('_') or 'runs'}: eval success (10 episodes per point)")
        lines.append("")
        lines.append(f"![curves]({os.path.basename(a.out)}_curves.svg)")
    open(a.out + ".md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines[:12 + len(rows)]))


if __name__ == "__main__":
    main()
