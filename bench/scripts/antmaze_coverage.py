#!/usr/bin/env python3
"""How far a run's goal graph reaches along HRAC's AntMaze U (start (0, 0), goal (0, 16)).

For each run directory: the step of its latest metrics row, graph nodes, the 4x4 cells of
[-4, 20]^2 that hold a node prototype, and the furthest progress along the U's centre line
(0,0) -> (16,0) -> (16,16) -> (0,16), 48 units long, of any prototype within 4 of that line
(the goal is at 48; success under the hrac protocol needs the ant within 5 of it).
  bench/scripts/antmaze_coverage.py RUN_DIR... [--csv]
"""
import json
import math
import sys

SEGMENTS = [((0, 0), (16, 0)), ((16, 0), (16, 16)), ((16, 16), (0, 16))]


def progress(x, y):
    best, base = None, 0.0
    for (ax, ay), (bx, by) in SEGMENTS:
        dx, dy = bx - ax, by - ay
        length = math.hypot(dx, dy)
        t = max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / (length * length)))
        px, py = ax + t * dx, ay + t * dy
        d = math.hypot(x - px, y - py)
        if d <= 4 and (best is None or base + t * length > best):
            best = base + t * length
        base += length
    return best


def row(run):
    g = json.load(open(run + "/graph.json"))
    with open(run + "/metrics.csv") as f:
        lines = [l for l in f.read().splitlines() if l]
    step = int(float(lines[-1].split(",")[0])) if len(lines) > 1 else 0
    cells, far = set(), 0.0
    for n in g["nodes"]:
        x, y = n["mean_goal"][:2]
        cells.add((math.floor(x / 4), math.floor(y / 4)))
        p = progress(x, y)
        if p is not None:
            far = max(far, p)
    return step, len(g["nodes"]), len(cells), far


def main():
    args = [a for a in sys.argv[1:] if a != "--csv"]
    csv = "--csv" in sys.argv
    if not csv:
        print(f"{'run':40s} {'step':>8s} {'nodes':>6s} {'cells':>6s} {'U progress':>10s}")
    for run in args:
        step, nodes, cells, far = row(run)
        if csv:
            print(f"{run},{step},{nodes},{cells},{far:.2f}")
        else:
            print(f"{run:40s} {step:8d} {nodes:6d} {cells:6d} {far:10.2f}")


if __name__ == "__main__":
    main()
