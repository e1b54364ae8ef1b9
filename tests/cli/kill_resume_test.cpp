// Real `dgrl train` processes on one run directory: kill -9 at several points, a stop signal
// (SIGTERM, SIGUSR1: preemption), or a kill before the first checkpoint, each followed by
// `--resume`, must end with the same metrics as an uninterrupted run (CPU, same seed); and a
// second writer on a run directory is refused while the first finishes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/fs.h"

namespace {

namespace fs = std::filesystem;

const char* kTiny[] = {"total_steps=2400",
                       "train.warmup_steps=300",
                       "train.eval_interval=400",
                       "train.eval_episodes=2",
                       "train.final_eval_episodes=3",
                       "train.checkpoint_interval=400",
                       "train.graph_interval=300",
                       "low.actor_critic.hidden=32,32",
                       "low.actor_critic.batch_size=32",
                       "low.vq.hidden=16",
                       "low.vq.codes=8",
                       "planner.min_nodes=2",
                       "replay.capacity=20000"};

// dgrl with args; its stdout and stderr go to `output` (a file), or nowhere
pid_t spawn(const std::vector<std::string>& args, const std::string& output = "/dev/null") {
  pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string bin = std::string(DGRL_BINARY_DIR) + "/bin/dgrl";
    argv.push_back(const_cast<char*>(bin.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    freopen(output.c_str(), "w", stderr);
    dup2(fileno(stderr), fileno(stdout));
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

std::vector<std::string> train_args(const std::string& out,
                                    const std::vector<std::string>& more = {}) {
  std::vector<std::string> a = {"train",
                                std::string(DGRL_SOURCE_DIR) + "/configs/pointmaze_u.yaml"};
  for (const char* o : kTiny) a.push_back(o);
  a.insert(a.end(), more.begin(), more.end());
  a.push_back("--out");
  a.push_back(out);
  return a;
}

long long checkpoint_step(const std::string& dir) {
  std::string latest = dir + "/checkpoints/latest";
  if (!dgrl::file_exists(latest)) return -1;
  std::string name;
  try {
    name = dgrl::read_file(latest);  // ckpt_<12 digits>.bin
  } catch (const dgrl::Error&) {     // replaced between the check and the read
    return -1;
  }
  return name.size() > 17 ? std::atoll(name.substr(5, 12).c_str()) : -1;
}

// metrics.csv without the time/ columns (the last 7)
std::string learning_columns(const std::string& dir) {
  std::istringstream in(dgrl::read_file(dir + "/metrics.csv"));
  std::string line, out;
  while (std::getline(in, line)) {
    size_t cut = line.size();
    for (int k = 0; k < 7; ++k) cut = line.rfind(',', cut - 1);
    out += line.substr(0, cut) + "\n";
  }
  return out;
}

// The final evaluation in everything but its wall-clock fields and the OMPL geodesic (a
// time-limited planner on OMPL's process-wide random stream: not bit-reproducible).
nlohmann::json outcome(const std::string& dir) {
  auto j = nlohmann::json::parse(dgrl::read_file(dir + "/final_eval.json"));
  for (const char* f : {"search_ms_per_decision", "decision_ms_per_step", "geodesic", "path_ratio"})
    j.erase(f);
  return j;
}

std::string fresh(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("dgrl_kill_" + name)).string();
  fs::remove_all(d);
  return d;
}

// The uninterrupted run the interrupted ones are held to (trained once per process; ctest -j
// runs each test in a process of its own, so the directory is the process's).
const std::string& straight_run() {
  static const std::string dir = [] {
    std::string a = fresh("a" + std::to_string(getpid()));
    EXPECT_EQ(wait_exit(spawn(train_args(a))), 0);
    return a;
  }();
  return dir;
}

// Waits (up to two minutes) until `done` holds or the process ends; false if it ended first.
bool wait_for(pid_t pid, const std::function<bool()>& done) {
  auto t0 = std::chrono::steady_clock::now();
  while (!done() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    int status;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

// The steps of a run's metrics rows, in file order.
std::vector<long long> row_steps(const std::string& dir) {
  if (!dgrl::file_exists(dir + "/metrics.csv")) return {};
  std::istringstream in(dgrl::read_file(dir + "/metrics.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<long long> steps;
  while (std::getline(in, line)) steps.push_back(std::atoll(line.c_str()));
  return steps;
}

TEST(KillResume, KillNineAtSeveralPointsThenResumeMatchesUninterruptedRun) {
  const std::string a = straight_run(), b = fresh("b");

  // kill after the checkpoint at step >= k, after a varying delay so that the kill lands in
  // different phases (rollout, update, evaluation, checkpoint writing)
  const std::vector<std::pair<long long, int>> kills = {{400, 0}, {800, 150}, {1600, 40}};
  int killed = 0;
  for (size_t i = 0; i < kills.size(); ++i) {
    pid_t pid = i == 0 ? spawn(train_args(b)) : spawn({"train", "--resume", b});
    auto t0 = std::chrono::steady_clock::now();
    while (checkpoint_step(b) < kills[i].first &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
      int status;
      if (waitpid(pid, &status, WNOHANG) == pid) FAIL() << "run ended before the kill point";
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kills[i].second));
    kill(pid, SIGKILL);
    if (wait_exit(pid) == -SIGKILL) ++killed;
  }
  EXPECT_EQ(killed, 3);
  ASSERT_EQ(wait_exit(spawn({"train", "--resume", b})), 0);
  EXPECT_EQ(learning_columns(a), learning_columns(b));
  EXPECT_EQ(outcome(a), outcome(b));
}

// A preempted task (Slurm's SIGTERM, or the SIGUSR1 of --signal before a time limit) stops after
// the episode under way with a checkpoint and exit code 75; resumed, it ends as an
// uninterrupted run.
TEST(KillResume, AStopSignalCheckpointsAndTheResumedRunMatchesAnUninterruptedOne) {
  const std::string a = straight_run(), b = fresh("signal");
  const std::vector<std::pair<int, long long>> stops = {{SIGTERM, 800}, {SIGUSR1, 1600}};
  for (size_t i = 0; i < stops.size(); ++i) {
    const std::string log = b + ".log" + std::to_string(i);
    pid_t pid = i == 0 ? spawn(train_args(b), log) : spawn({"train", "--resume", b}, log);
    ASSERT_TRUE(wait_for(pid, [&] { return checkpoint_step(b) >= stops[i].second; }))
        << dgrl::read_file(log);
    kill(pid, stops[i].first);
    EXPECT_EQ(wait_exit(pid), 75) << dgrl::read_file(log);
    const std::string said = dgrl::read_file(log);
    EXPECT_NE(
        said.find("stopped by signal " + std::to_string(stops[i].first) + " at step " +
                  std::to_string(checkpoint_step(b)) + "; resume with dgrl train --resume " + b),
        std::string::npos)
        << said;
    EXPECT_FALSE(dgrl::file_exists(b + "/final_eval.json"));
  }
  ASSERT_EQ(wait_exit(spawn({"train", "--resume", b})), 0);
  EXPECT_EQ(learning_columns(a), learning_columns(b));
  EXPECT_EQ(outcome(a), outcome(b));
}

// Two writers on one run directory: the second (a resume, or a new run with the same --out) is
// refused with exit 2 and one line naming the holder's PID, also after a bounded --wait-lock;
// the first finishes, and metrics.csv holds each row once.
TEST(KillResume, ASecondWriterIsRefusedWhileTheFirstFinishes) {
  const std::string d = fresh("two_writers");
  pid_t first = spawn(train_args(d));
  const std::string pid = std::to_string(first);
  ASSERT_TRUE(wait_for(first, [&] {
    return dgrl::file_exists(d + "/.lock") && dgrl::read_file(d + "/.lock") == pid + "\n";
  }));
  // stopped while the others try, so that it holds the lock however fast it trains
  kill(first, SIGSTOP);
  const std::vector<std::vector<std::string>> seconds = {
      {"train", "--resume", d}, train_args(d), {"train", "--resume", d, "--wait-lock", "1"}};
  for (size_t i = 0; i < seconds.size(); ++i) {
    const std::string log = d + ".second" + std::to_string(i);
    EXPECT_EQ(wait_exit(spawn(seconds[i], log)), 2);
    const std::string said = dgrl::read_file(log);
    EXPECT_NE(said.find("process " + pid + " is training in this run directory"), std::string::npos)
        << said;
    EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << said;
  }
  EXPECT_NE(dgrl::read_file(d + ".second2").find("after 1 s of --wait-lock"), std::string::npos);
  kill(first, SIGCONT);
  ASSERT_EQ(wait_exit(first), 0);
  const std::vector<long long> steps = row_steps(d);
  EXPECT_EQ(steps, row_steps(straight_run()));
  EXPECT_EQ(std::adjacent_find(steps.begin(), steps.end(), std::greater_equal<>()), steps.end());
  EXPECT_EQ(learning_columns(straight_run()), learning_columns(d));
}

// A run killed before its first checkpoint starts again from step 0 with its config.yaml
// (no CONFIG.yaml needed), its partial metrics.csv and TensorBoard file cleared, and finishes.
TEST(KillResume, AResumeOfARunWithoutACheckpointStartsFromZeroAndFinishes) {
  const std::string d = fresh("no_checkpoint");
  // the first checkpoint only at the end, so the kill lands before it, after the first row
  pid_t pid = spawn(train_args(d, {"train.checkpoint_interval=100000"}));
  ASSERT_TRUE(wait_for(pid, [&] { return row_steps(d).size() >= 1; }));
  kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), -SIGKILL);
  ASSERT_EQ(checkpoint_step(d), -1);
  const std::string log = d + ".log";
  ASSERT_EQ(wait_exit(spawn({"train", "--resume", d}, log)), 0) << dgrl::read_file(log);
  EXPECT_NE(dgrl::read_file(log).find("training again from step 0"), std::string::npos);
  // checkpoints draw nothing from the random streams: the run is the uninterrupted one's
  EXPECT_EQ(learning_columns(straight_run()), learning_columns(d));
  EXPECT_EQ(outcome(straight_run()), outcome(d));
  int tb_files = 0;
  for (const auto& e : fs::directory_iterator(d + "/tb")) tb_files += e.is_regular_file();
  EXPECT_EQ(tb_files, 1);
  auto history = nlohmann::json::parse(dgrl::read_file(d + "/history.json"));
  ASSERT_EQ(history.size(), 2u);
  EXPECT_EQ(history[1]["event"], "start");
  EXPECT_EQ(history[1]["step"], 0);
}

}  // namespace
