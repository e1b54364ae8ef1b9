#!/usr/bin/env python3
"""The ablation over G (code groups) as one markdown table, a row per run, sorted by G.

For each run directory (runs/<task>/<name> or its kept record experiments/runs/<task>/<name>):
  G and codes per group            config.yaml low.vq.groups / low.vq.codes
  high level it trained with       config.yaml high_level (learned: DGRL+HRAC; graph: the planner)
  success, HRAC protocol           final_eval.json (the run's own high level, 50 episodes)
  success, strict protocol         eval_learned@dhrl.json (learned managers; final_evals.sh), or
                                   eval_graph@dhrl.json (graph-trained runs; for runs trained
                                   with planner.prune_after 1, eval_graph@dhrl~prune_after=1.json
                                   where that is missing: the same settings)
  graph planner with SGM pruning   eval_graph~prune_after=1.json, both protocols (and, for graphs
                                   of over 10^4 nodes, without the search's time limit), and
                                   with planner.reach_radius=0.5 (eval_graph~prune_after=1,
                                   reach_radius=0.5[,time_limit_ms=0].json), and with waypoints
                                   at most 10 steps ahead (...,reach_radius=0.5,horizon=10[,...])
  first evaluation at 0.5 / 0.8    metrics.csv eval/success_rate (10 episodes every 10k steps)
  codes used, perplexity           final_evals.txt (`dgrl graph stats`: each group's EMA counts),
                                   else metrics.csv's last vq/used_codes and vq/perplexity (the
                                   same counts as a total and a mean over groups)
  goal's code prototype distance   final_evals.txt (`dgrl graph stats --goal`)
  decoding distance over the maze  final_evals.txt (`dgrl graph stats --goal-grid`): median, p90
                                   and mean of |decode(encode(g)) - g| on a grid of free space
  wall clock                       metrics.csv time/elapsed_s, scaled to 1M steps
A run without final_eval.json is marked partial and shows its last periodic evaluation.
  experiments/scripts/groups_table.py RUN_DIR...
"""
import argparse
import csv
import json
import os
import re

import yaml


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def fmt_rate(j):
    return "-" if j is None else "%.2f" % j.get("success_rate", 0.0)


def first_reach(rows, level):
    for r in rows:
        v = r.get("eval/success_rate", "")
        if v != "" and float(v) >= level:
            return "%dk" % (int(float(r["step"])) // 1000)
    return "-"


def stats_from_text(path):
    """Codes used per group, perplexities and the goal's prototype distance from final_evals.txt."""
    used, perp, dist = [], [], None
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    for m in re.finditer(r"^group \d+: (\d+)/(\d+) codes used, perplexity ([0-9.]+)", text, re.M):
        used.append(int(m.group(1)))
        perp.append(float(m.group(3)))
    m = re.search(r"\(distance ([0-9.]+)\)", text)
    if m:
        dist = float(m.group(1))
    m = re.search(r"^goal grid: .*-> (\d+) distinct codes; decoding distance mean ([0-9.]+) "
                  r"median ([0-9.]+) p90 ([0-9.]+)", text, re.M)
    grid = "%s / %s / %s (%s codes)" % (m.group(3), m.group(4), m.group(2), m.group(1)) if m else "-"
    return used, perp, dist, grid


def row(run):
    with open(os.path.join(run, "config.yaml")) as f:
        cfg = yaml.safe_load(f)
    vq = cfg.get("low", {}).get("vq", {})
    groups, codes = vq.get("groups", "?"), vq.get("codes", "?")
    with open(os.path.join(run, "metrics.csv")) as f:
        rows = list(csv.DictReader(f))
    last = rows[-1]
    step = int(float(last["step"]))
    final = load_json(os.path.join(run, "final_eval.json"))
    own = fmt_rate(final) if final else "%s (last eval, partial)" % last.get("eval/success_rate", "-")
    high = cfg.get("high_level", "?")
    strict_json = load_json(os.path.join(
        run, "eval_graph@dhrl.json" if high == "graph" else "eval_learned@dhrl.json"))
    # a graph run trained with pruning (prune_after 1) is evaluated as trained by the pruning
    # evaluation final_evals.sh runs, which writes no eval_graph@dhrl.json of its own
    if not strict_json and high == "graph" and cfg.get("planner", {}).get("prune_after") == 1:
        strict_json = load_json(os.path.join(run, "eval_graph@dhrl~prune_after=1.json"))
    strict = fmt_rate(strict_json)
    graph = "%s / %s" % (
        fmt_rate(load_json(os.path.join(run, "eval_graph~prune_after=1.json"))),
        fmt_rate(load_json(os.path.join(run, "eval_graph@dhrl~prune_after=1.json"))),
    )
    # large graphs (final_evals.sh: over 10^4 nodes) are also searched without a time limit
    unl = [load_json(os.path.join(run, "eval_graph%s~prune_after=1,time_limit_ms=0.json" % p))
           for p in ("", "@dhrl")]
    if any(unl):
        graph += "; no search time limit: %s / %s" % (fmt_rate(unl[0]), fmt_rate(unl[1]))
    # progress near a path node (final_evals.sh; on large graphs also without the time limit)
    # and with nearer waypoints (planner.horizon 10, final_evals.sh)
    rr, near = ["-", "-"], ["-", "-"]
    for i, p in enumerate(("", "@dhrl")):
        for tag in ("", ",time_limit_ms=0"):
            j = load_json(os.path.join(run, "eval_graph%s~prune_after=1,reach_radius=0.5%s.json"
                                       % (p, tag)))
            if j:
                rr[i] = fmt_rate(j)
            j = load_json(os.path.join(
                run, "eval_graph%s~prune_after=1,reach_radius=0.5,horizon=10%s.json" % (p, tag)))
            if j:
                near[i] = fmt_rate(j)
    st = stats_from_text(os.path.join(run, "final_evals.txt"))
    if st and st[0]:
        used = "%d/%d" % (sum(st[0]), len(st[0]) * int(codes)) if codes != "?" else str(sum(st[0]))
        perp = "%.1f-%.1f" % (min(st[1]), max(st[1]))
        dist = "-" if st[2] is None else "%.2f" % st[2]
        grid = st[3]
    else:  # the last logged EMA counts (metrics.csv: a total and a mean), no decoding distance
        u = last.get("vq/used_codes", "")
        used = "-" if not u else "%d/%s" % (int(float(u)), groups * codes if codes != "?" else "?")
        p = last.get("vq/perplexity", "")
        perp = "%.1f (mean)" % float(p) if p else "-"
        dist = grid = "-"
    elapsed = float(last.get("time/elapsed_s") or 0.0)
    hours = "%.2f" % (elapsed / 3600.0 * 1e6 / step) if step else "-"
    return groups, [
        str(groups), str(codes), run, high, str(step), own, strict, graph, " / ".join(rr),
        " / ".join(near),
        "%s / %s" % (first_reach(rows, 0.5), first_reach(rows, 0.8)), used, perp, dist, grid, hours,
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    out = [row(r.rstrip("/")) for r in a.runs]
    out.sort(key=lambda x: (x[0] if isinstance(x[0], int) else 1 << 30, x[1][2]))
    print("| G | codes per group | run | trained with | steps | success, HRAC protocol | strict | "
          "graph + pruning, HRAC / strict | graph + pruning + reach_radius 0.5, HRAC / strict | "
          "... + horizon 10, HRAC / strict | first eval at 0.5 / 0.8 | codes used | perplexity per group | "
          "goal's prototype distance | decoding distance over free space: median / p90 / mean "
          "(distinct codes) | h per 1M |")
    print("|" + "---|" * 16)
    for _, cells in out:
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
