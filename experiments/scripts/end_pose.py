#!/usr/bin/env python3
"""How an Ant task's evaluation episodes ended: upright or on its back, and where.

Reads the plans.jsonl an evaluation writes (RUN/plans.jsonl for the final one,
RUN/eval_<hl>[@protocol]_plans.jsonl for `dgrl eval`), whose lines carry end_observation: the
ant's observation starts with qpos, i.e. torso x, y, z and its orientation quaternion
(w, x, y, z). A torso whose own z axis points down (1 - 2(qx^2 + qy^2) < 0) has flipped; the HIRO
ant cannot right itself, so such an episode is lost from that step on.

  experiments/scripts/end_pose.py runs/antmaze/graph_s1/eval_graph_plans.jsonl [more ...] [--list]
"""
import json
import sys


def pose(line):
    o = line["end_observation"]
    qx, qy = o[4], o[5]
    return 1 - 2 * (qx * qx + qy * qy), o[2]


def main(args):
    listing = "--list" in args
    files = [a for a in args if a != "--list"]
    if not files:
        sys.exit(__doc__)
    print("| episodes file | episodes | successes | failures | failed on its back | failed upright |")
    print("|---|---|---|---|---|---|")
    for f in files:
        try:
            lines = [json.loads(s) for s in open(f) if s.strip()]
        except OSError as e:
            sys.exit(f"{f}: {e.strerror}")
        if any("end_observation" not in l for l in lines):
            sys.exit(f"{f}: lines without end_observation (written before dgrl kept it): "
                     "evaluate the run again with `dgrl eval`")
        fails = [l for l in lines if not l["success"]]
        flipped = [l for l in fails if pose(l)[0] < 0]
        print(f"| {f} | {len(lines)} | {len(lines) - len(fails)} | {len(fails)} | "
              f"{len(flipped)} | {len(fails) - len(flipped)} |")
        if listing:
            for l in fails:
                up, z = pose(l)
                state = "on its back" if up < 0 else "upright"
                end = ", ".join(f"{v:.1f}" for v in l["end"])
                print(f"  episode {l['episode']}: {state} (torso z-axis up {up:+.2f}, height {z:.2f})"
                      f" at ({end}), closest {l['closest_distance']:.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
