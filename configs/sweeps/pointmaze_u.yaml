# dgrl sweep configs/sweeps/pointmaze_u.yaml --jobs 2
# The graph planner against no high level, on the same DGRL low level (z_q-conditioned TD3+HER),
# on PointMaze-U, 3 seeds each. Add low.bottleneck: [true, false] to the grid for the raw-goal
# baseline too (the product of the lists is run).
config: configs/pointmaze_u.yaml
out: runs/sweep_pointmaze_u
seeds: [0, 1, 2]
overrides: [total_steps=50000]
grid:
  high_level: [graph, none]
metric: eval/success_rate
