#!/usr/bin/env python3
"""How often an Ant run's training episodes ended with the ant on its back, over training.

Reads the replay buffer of each run's latest checkpoint (every episode since the start while the
ring has not wrapped: replay.capacity 1M holds a 1M-step run), takes the torso quaternion
(w, x, y, z) = qpos[3:7] where each episode ended, and counts it flipped when the torso's z axis
points down (w^2 + z^2 < x^2 + y^2), as StepInfo::flipped does. Prints, per window of env steps,
the share of the window's training episodes that ended flipped. Runs started by a dgrl that logs
rollout/flipped_rate have the same numbers in metrics.csv; this reads older runs too.
  experiments/scripts/flip_history.py RUN_DIR... [--window 100000]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from antmaze_coverage import replay_end_quaternions  # noqa: E402


def curve(run, window):
    lengths, quats = replay_end_quaternions(run)
    # a unit quaternion in every episode's last observation, or the replay layout is not the one
    # read here (another obs size, say)
    bad = [q for q in quats if abs(sum(c * c for c in q) - 1) > 1e-6]
    if bad:
        sys.exit(f"{run}: {len(bad)} episode ends hold no unit quaternion at qpos[3:7]; "
                 "not an Ant run, or a replay layout this script does not know")
    out, step, n, flipped, mark = [], 0, 0, 0, window
    for length, (w, x, y, z) in zip(lengths, quats):
        step += length
        n += 1
        flipped += w * w + z * z < x * x + y * y
        if step >= mark:
            out.append((mark, flipped / n, n))
            n = flipped = 0
            mark += window
    if n:
        out.append((step, flipped / n, n))
    return out


def main(args):
    window = 100000
    if "--window" in args:
        i = args.index("--window")
        window = int(args[i + 1])
        del args[i:i + 2]
    if not args:
        sys.exit(__doc__)
    curves = {r: curve(r.rstrip("/"), window) for r in args}
    print("| steps up to | " + " | ".join(curves) + " |")
    print("|---|" + "---|" * len(curves))
    rows = max(len(c) for c in curves.values())
    for i in range(rows):
        mark = next(c[i][0] for c in curves.values() if i < len(c))
        cells = [f"{c[i][1]:.2f} ({c[i][2]} ep.)" if i < len(c) else "-" for c in curves.values()]
        print(f"| {mark // 1000}k | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
