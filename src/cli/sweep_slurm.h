#pragma once
// dgrl sweep's Slurm backend (sweep.cpp holds the sweep file and the local backend): the job
// array's batch script and submission, the task that runs inside it, and the sweep's status from
// run directories and squeue.
#include <sys/types.h>

#include <functional>
#include <set>
#include <string>
#include <vector>

#include "commands.h"

namespace dgrl::cli {

// One run of a sweep: its name (OUT/<name>), directory, grid group and overrides.
struct SweepRun {
  std::string name, dir;
  std::string group;  // grid combination without the seed
  std::vector<std::string> overrides;
};

// Starts `exe args...` with stdout and stderr appended to log; returns the child's pid.
pid_t spawn_logged(const std::string& exe, const std::vector<std::string>& args,
                   const std::string& log);

// Writes OUT/slurm/sweep.sbatch for the runs `todo` (indices into runs) and submits it with
// sbatch; the job id goes to OUT/slurm/job_id. Throws dgrl::Error naming the command when sbatch
// is missing or refuses.
void slurm_submit(const std::string& sweep_file, const std::string& out,
                  const std::vector<SweepRun>& runs, const std::vector<size_t>& todo,
                  const SweepOptions& options, const std::string& dgrl_exe);

// The task indices of the sweep's last job array that squeue still lists (pending, running,
// requeued); empty without a job or without squeue.
std::set<size_t> slurm_queued(const std::string& out);

// Polls squeue until none of the job's tasks is pending or running.
void slurm_wait(const std::string& out, const std::vector<SweepRun>& runs);

// Inside a Slurm task: runs `dgrl train` (args_of(index), which starts, resumes or restarts the
// run) as a child, forwards SIGTERM and SIGUSR1 to it (dgrl train checkpoints and stops), and
// asks Slurm to requeue this task when the run stopped unfinished. Returns the exit code.
int slurm_run_task(const std::vector<SweepRun>& runs, int index, const std::string& dgrl_exe,
                   const std::function<std::vector<std::string>(size_t)>& args_of);

// Prints one line per run: finished, running, pending, interrupted (a checkpoint, not queued),
// failed (its log ends in an error, not queued) or new. Returns 0.
int sweep_status(const std::string& out, const std::vector<SweepRun>& runs);

}  // namespace dgrl::cli
