# dgrl sweep configs/sweeps/antmaze_groups.yaml --jobs 2
# The seed's ablation over the number of code groups G (appendix C.5, Figure 13) on AntMaze with
# DGRL+HRAC, as the seed ran it: G in {2, 4, 8, 16, 32} x 3 seeds; codes per group and segment
# size fixed. Not with the graph planner: its nodes are the code tuples seen in replay, and with
# many groups nearly every achieved goal is its own tuple (after 3k AntMaze steps: 167 nodes at
# G = 2, 587 at G = 8, 1623 at G = 32), so G would change the graph's granularity as well.
# Finished runs are skipped and interrupted ones resumed, so the sweep can span sessions.
# DGRL+HRAC costs ~1.8-2.8 h per 1M steps here beside another run (bench/results/wall_clock.md):
# 15 runs are ~30-40 lane-hours; experiments/scripts/issue4_queue.txt runs the seed-0 row (G = 4, 8, 16, 32).
config: configs/antmaze_dgrl_hrac.yaml
out: runs/sweep_antmaze_groups_dgrl_hrac
seeds: [0, 1, 2]
grid:
  low.vq.groups: [2, 4, 8, 16, 32]
metric: eval/success_rate
