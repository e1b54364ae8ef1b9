# dgrl sweep configs/sweeps/antmaze_groups.yaml --jobs 2
# The seed's ablation over the number of code groups G (appendix C.5) with DGRL+HRAC on AntMaze,
# G in {2, 4, 8, 16, 32} x 3 seeds; finished runs are skipped, interrupted ones resumed.
config: configs/antmaze_dgrl_hrac.yaml
out: runs/sweep_antmaze_groups_dgrl_hrac
seeds: [0, 1, 2]
grid:
  low.vq.groups: [2, 4, 8, 16, 32]
metric: eval/success_rate
