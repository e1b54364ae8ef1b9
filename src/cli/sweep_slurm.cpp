#include "sweep_slurm.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/fs.h"

namespace dgrl::cli {

namespace {

// Runs a shell command; returns its stdout, with its exit status in *code (127: not found).
std::string capture(const std::string& cmd, int* code) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    *code = 127;
    return out;
  }
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int ws = ::pclose(p);
  *code = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128;
  return out;
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string absolute(const std::string& p) { return std::filesystem::absolute(p).string(); }

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

// task index -> squeue state (PENDING, RUNNING, REQUEUED, ...) of the sweep's job array
std::map<int, std::string> queued_tasks(const std::string& out) {
  std::map<int, std::string> tasks;
  const std::string id_file = out + "/slurm/job_id";
  if (!file_exists(id_file)) return tasks;
  int code = 0;
  const std::string text =
      capture("squeue -h -r -j " + quoted(trim(read_file(id_file))) + " -o '%K %T'", &code);
  if (code != 0) return tasks;  // no squeue, or the job left the controller's memory
  std::istringstream in(text);
  int task;
  std::string state;
  while (in >> task >> state) tasks[task] = state;
  return tasks;
}

volatile sig_atomic_t g_child = 0;
volatile sig_atomic_t g_signalled = 0;

// the job's stop signals go on to dgrl train, which checkpoints and stops
void forward(int sig) {
  g_signalled = 1;
  if (g_child > 0) ::kill(static_cast<pid_t>(g_child), sig);
}

}  // namespace

// Starts `exe args...` with stdout and stderr appended to log; returns the child's pid.
pid_t spawn_logged(const std::string& exe, const std::vector<std::string>& args,
                   const std::string& log) {
  pid_t pid = ::fork();
  if (pid < 0) throw Error("dgrl sweep: fork failed");
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "a");
    if (f) {
      ::dup2(fileno(f), STDOUT_FILENO);
      ::dup2(fileno(f), STDERR_FILENO);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    std::_Exit(127);
  }
  return pid;
}

void slurm_submit(const std::string& sweep_file, const std::string& out,
                  const std::vector<SweepRun>& runs, const std::vector<size_t>& todo,
                  const SweepOptions& o, const std::string& exe) {
  const std::string dir = out + "/slurm";
  make_dirs(dir);
  std::string array, index;
  for (size_t i : todo) array += (array.empty() ? "" : ",") + std::to_string(i);
  for (size_t i = 0; i < runs.size(); ++i) index += std::to_string(i) + " " + runs[i].name + "\n";
  write_file_atomic(dir + "/tasks.txt", index);
  // Each task runs `dgrl sweep --run-task i` in the submitting directory (the sweep file's paths
  // are relative to it). B: sends the time-limit warning to the batch shell, which exec made that
  // process; --requeue lets preemption and the task itself put it back in the queue.
  std::ostringstream sh;
  sh << "#!/bin/bash\n"
     << "# written by `dgrl sweep " << sweep_file << " --backend slurm`: task i trains run i of "
     << "tasks.txt\n"
     << "#SBATCH --job-name=dgrl-sweep\n"
     << "#SBATCH --array=" << array << "\n"
     << "#SBATCH --output=" << absolute(dir) << "/task_%a.out\n"
     << "#SBATCH --requeue\n"
     << "#SBATCH --open-mode=append\n"  // a requeued task adds to its output
     << "#SBATCH --signal=B:USR1@" << o.signal_grace << "\n"
     << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  if (!o.partition.empty()) sh << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) sh << "#SBATCH --time=" << o.time << "\n";
  if (!o.mem.empty()) sh << "#SBATCH --mem=" << o.mem << "\n";
  for (const std::string& a : o.sbatch_args) sh << "#SBATCH " << a << "\n";
  sh << "export OPENBLAS_NUM_THREADS=" << o.cpus_per_task << " OMP_NUM_THREADS=" << o.cpus_per_task
     << "\n"
     << "cd " << quoted(absolute(".")) << "\n"
     << "exec " << quoted(absolute(exe)) << " sweep " << quoted(sweep_file)
     << " --run-task \"$SLURM_ARRAY_TASK_ID\"\n";
  const std::string script = dir + "/sweep.sbatch";
  write_file_atomic(script, sh.str());
  int code = 0;
  const std::string reply = trim(capture("sbatch --parsable " + quoted(script), &code));
  if (code == 127 || reply.find("not found") != std::string::npos)
    throw Error("dgrl sweep --backend slurm: sbatch is not installed or not on PATH");
  if (code != 0) throw Error("dgrl sweep --backend slurm: sbatch refused " + script + ": " + reply);
  const std::string job = reply.substr(0, reply.find(';'));  // "id;cluster" on federations
  write_file_atomic(dir + "/job_id", job + "\n");
  append_line(dir + "/submissions.log", job + " " + array);
  std::printf("[sweep] submitted job array %s (%zu of %zu runs; %zu finished) with %s\n",
              job.c_str(), todo.size(), runs.size(), runs.size() - todo.size(), script.c_str());
  std::printf("[sweep] follow it: dgrl sweep %s --status\n", sweep_file.c_str());
  std::fflush(stdout);
}

std::set<size_t> slurm_queued(const std::string& out) {
  std::set<size_t> s;
  for (const auto& [task, state] : queued_tasks(out)) s.insert(static_cast<size_t>(task));
  return s;
}

void slurm_wait(const std::string& out, const std::vector<SweepRun>& runs) {
  (void)runs;
  // a task requeued after a stop shows as PENDING again, so an empty queue means done
  while (!queued_tasks(out).empty()) std::this_thread::sleep_for(std::chrono::seconds(3));
}

int slurm_run_task(const std::vector<SweepRun>& runs, int index, const std::string& exe,
                   const std::function<std::vector<std::string>(size_t)>& args_of) {
  if (index < 0 || static_cast<size_t>(index) >= runs.size())
    throw Error("dgrl sweep --run-task " + std::to_string(index) + ": the sweep has " +
                std::to_string(runs.size()) + " runs (0.." + std::to_string(runs.size() - 1) + ")");
  const SweepRun& r = runs[index];
  if (file_exists(r.dir + "/final_eval.json")) {
    std::printf("[sweep] done   %s (skipped)\n", r.name.c_str());
    return 0;
  }
  const std::vector<std::string> args = args_of(static_cast<size_t>(index));
  struct sigaction sa {};
  sa.sa_handler = forward;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGTERM, SIGUSR1, SIGINT}) ::sigaction(sig, &sa, nullptr);
  // handlers do not survive exec: dgrl train gets the signals' default dispositions, then its own
  const pid_t pid = spawn_logged(exe, args, r.dir + ".log");
  g_child = pid;
  int ws = 0;
  while (::waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
  }
  g_child = 0;
  const int status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
  if (file_exists(r.dir + "/final_eval.json")) {
    std::printf("[sweep] ok     %s\n", r.name.c_str());
    return 0;
  }
  const char* job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if ((g_signalled || WIFSIGNALED(ws)) && job && task) {
    // stopped before its end (time limit, preemption): back in the queue, to resume from its
    // checkpoint; a preempted task Slurm requeues itself, and this second request is refused
    int code = 0;
    const std::string id = std::string(job) + "_" + task;
    const std::string reply = capture("scontrol requeue " + quoted(id), &code);
    std::printf("[sweep] stopped %s at a signal; requeue %s: %s\n", r.name.c_str(), id.c_str(),
                code == 0 ? "ok" : trim(reply).c_str());
    return 0;
  }
  std::printf("[sweep] FAILED %s (exit %d, see %s.log)\n", r.name.c_str(), status, r.dir.c_str());
  return status == 0 ? 1 : status;
}

int sweep_status(const std::string& out, const std::vector<SweepRun>& runs) {
  const std::map<int, std::string> queued = queued_tasks(out);
  std::map<std::string, int> counts;
  for (size_t i = 0; i < runs.size(); ++i) {
    const SweepRun& r = runs[i];
    std::string state;
    if (file_exists(r.dir + "/final_eval.json")) {
      state = "finished";
    } else if (auto q = queued.find(static_cast<int>(i)); q != queued.end()) {
      state = q->second == "RUNNING" || q->second == "COMPLETING" ? "running" : "pending";
    } else if (file_exists(r.dir + "/checkpoints/latest")) {
      state = "interrupted";
    } else if (file_exists(r.dir + ".log") &&
               read_file(r.dir + ".log").find("error:") != std::string::npos) {
      state = "failed";
    } else {
      state = "new";
    }
    ++counts[state];
    // how far it got: the last metrics row's step
    std::string step = "-";
    if (file_exists(r.dir + "/metrics.csv")) {
      const std::string csv = trim(read_file(r.dir + "/metrics.csv"));
      const size_t nl = csv.rfind('\n');
      if (nl != std::string::npos) step = csv.substr(nl + 1, csv.find(',', nl + 1) - nl - 1);
    }
    std::printf("%-40s %-12s step %s\n", r.name.c_str(), state.c_str(), step.c_str());
  }
  std::string line;
  for (const auto& [state, n] : counts)
    line += (line.empty() ? "" : ", ") + std::to_string(n) + " " + state;
  std::printf("[sweep] %zu runs: %s\n", runs.size(), line.c_str());
  return 0;
}

}  // namespace dgrl::cli
