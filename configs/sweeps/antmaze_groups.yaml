# dgrl sweep configs/sweeps/antmaze_groups.yaml --jobs 2
# The seed's ablation over the number of code groups G (appendix C.5, Figure 13) on AntMaze with
# the graph planner: G in {2, 4, 8, 16, 32} x 3 seeds; codes per group and segment size fixed.
# Finished runs are skipped and interrupted ones resumed, so the sweep can span sessions.
config: configs/antmaze_graph.yaml
out: runs/sweep_antmaze_groups
seeds: [0, 1, 2]
grid:
  low.vq.groups: [2, 4, 8, 16, 32]
metric: eval/success_rate
