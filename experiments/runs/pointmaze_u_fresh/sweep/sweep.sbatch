#!/bin/bash
# written by `dgrl sweep configs/sweeps/pointmaze_u_fresh.yaml --backend slurm`: task i trains run i of tasks.txt
# (kept record: the checkout's absolute path, which dgrl writes here, is shown as $REPO)
#SBATCH --job-name=dgrl-sweep
#SBATCH --array=0,1,2
#SBATCH --output=$REPO/runs/pointmaze_u_fresh/slurm/task_%a.out
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --signal=B:USR1@120
#SBATCH --cpus-per-task=1
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
cd "$REPO"
exec "$REPO/runs/bin/dgrl-3979ad1" sweep 'configs/sweeps/pointmaze_u_fresh.yaml' --run-task "$SLURM_ARRAY_TASK_ID"
