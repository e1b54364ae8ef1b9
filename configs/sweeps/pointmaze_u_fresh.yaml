# dgrl sweep configs/sweeps/pointmaze_u_fresh.yaml --backend slurm --wait (or --jobs 2)
# The graph planner on PointMaze-U (configs/pointmaze_u.yaml, 100k steps) on seeds that chose no
# setting: the kept records behind the README's PointMaze-U row.
config: configs/pointmaze_u.yaml
out: runs/pointmaze_u_fresh
seeds: [10, 11, 12]
metric: eval/success_rate
