#!/usr/bin/env python3
"""How far a run's goal graph reaches along HRAC's AntMaze U (start (0, 0), goal (0, 16)).

For each run directory: the step of its latest metrics row, graph nodes, the 4x4 cells of
[-4, 20]^2 that hold a node prototype, and the furthest progress along the U's centre line
(0,0) -> (16,0) -> (16,16) -> (0,16), 48 units long, of any prototype within 4 of that line
(the goal is at 48; success under the hrac protocol needs the ant within 5 of it).
  experiments/scripts/antmaze_coverage.py RUN_DIR... [--csv]
With --history, the same progress measured on the ant's achieved positions instead, from the
replay buffer of the run's latest checkpoint (episodes in the order they were collected): the
furthest progress reached by each multiple of 20k steps.
  experiments/scripts/antmaze_coverage.py --history RUN_DIR...
With --success, each run's evaluation success (metrics.csv) every 50k steps, and the mean of its
evaluations in its last 100k steps (the periodic evaluations are 10 episodes each).
  experiments/scripts/antmaze_coverage.py --success RUN_DIR...
"""
import array
import csv as csvmod
import json
import math
import struct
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


def replay_section(run):
    """(replay section bytes, T, filled, added, config text) of the latest checkpoint."""
    name = open(run + "/checkpoints/latest").read().strip()
    with open(run + "/checkpoints/" + name, "rb") as f:
        data = f.read()
    assert data[:8] == b"DGRLCKPT", "not a dgrl checkpoint"
    (hlen,) = struct.unpack_from("<Q", data, 12)
    header = json.loads(data[20:20 + hlen])
    pos = 20 + hlen
    sec = None
    for s in header["sections"]:
        if s["name"] == "replay":
            sec = data[pos:pos + s["size"]]
        pos += s["size"]
    cfg = open(run + "/config.yaml").read()
    slots, T, filled, added, transitions = struct.unpack_from("<QQQqq", sec, 0)
    return sec, T, filled, added, cfg


OBS_DIM = 30  # the ant's observation: qpos[0:15] (torso x, y, z, quaternion w, x, y, z, joints), qvel


def replay_achieved(run):
    """(episode lengths, achieved goals per episode) from the latest checkpoint's replay."""
    sec, T, filled, added, cfg = replay_section(run)
    off = 40
    off += 8 * filled * (T + 1) * OBS_DIM
    ag = array.array("d")
    ag.frombytes(sec[off:off + 8 * filled * (T + 1) * 2])
    assert added == filled, "the replay ring has wrapped: history is incomplete"
    off += 8 * filled * (T + 1) * 2
    act_dim = 8
    off += 8 * filled * T * act_dim
    goals = 1 if "goal_source: subgoal" not in cfg else T
    off += 8 * filled * goals * 2
    lengths = array.array("i")
    lengths.frombytes(sec[off:off + 4 * filled])
    return T, lengths, ag


def replay_end_quaternions(run):
    """(episode lengths, the torso quaternion (w, x, y, z) where each episode ended)."""
    sec, T, filled, added, cfg = replay_section(run)
    assert added == filled, "the replay ring has wrapped: history is incomplete"
    off = 40 + 8 * filled * (T + 1) * (OBS_DIM + 2) + 8 * filled * T * 8
    off += 8 * filled * (1 if "goal_source: subgoal" not in cfg else T) * 2
    lengths = array.array("i")
    lengths.frombytes(sec[off:off + 4 * filled])
    quats = [struct.unpack_from("<4d", sec, 40 + 8 * ((e * (T + 1) + n) * OBS_DIM + 3))
             for e, n in enumerate(lengths)]
    return lengths, quats


def history(run):
    T, lengths, ag = replay_achieved(run)
    step, far, next_mark, out = 0, 0.0, 20000, []
    for e, n in enumerate(lengths):
        base = e * (T + 1) * 2
        for t in range(n + 1):
            p = progress(ag[base + 2 * t], ag[base + 2 * t + 1])
            if p is not None and p > far:
                far = p
        step += n
        while step >= next_mark:
            out.append((next_mark, far))
            next_mark += 20000
    return out


def success_table(runs):
    cols = {}
    for r in runs:
        with open(r + "/metrics.csv") as f:
            rows = list(csvmod.DictReader(f))
        cols[r] = {int(x["step"]): float(x["eval/success_rate"]) for x in rows}
    steps = sorted({k for c in cols.values() for k in c if k % 50000 == 0})
    print("step," + ",".join(runs))
    for k in steps:
        print(str(k) + "," + ",".join(f"{cols[r][k]:.1f}" if k in cols[r] else "" for r in runs))
    last = []
    for r in runs:
        c = cols[r]
        end = max(c) if c else 0
        v = [y for k, y in c.items() if k > end - 100000]
        last.append(f"{sum(v) / len(v):.2f} (to {end // 1000}k)" if v else "")
    print("last 100k," + ",".join(last))


def main():
    if "--success" in sys.argv:
        success_table([a for a in sys.argv[1:] if a != "--success"])
        return
    if "--history" in sys.argv:
        runs = [a for a in sys.argv[1:] if a != "--history"]
        curves = {r: dict(history(r)) for r in runs}
        steps = sorted(set(k for c in curves.values() for k in c))
        print("step," + ",".join(runs))
        for k in steps:
            print(str(k) + "," + ",".join(f"{curves[r][k]:.2f}" if k in curves[r] else "" for r in runs))
        return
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
