# dgrl sweep configs/sweeps/pointmaze_u.yaml --jobs 2
# The graph planner against no high level over the same DGRL low level on PointMaze-U, 3 seeds.
config: configs/pointmaze_u.yaml
out: runs/sweep_pointmaze_u
seeds: [0, 1, 2]
overrides: [total_steps=50000]
grid:
  high_level: [graph, none]
metric: eval/success_rate
