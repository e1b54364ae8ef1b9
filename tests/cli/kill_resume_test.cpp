// kill -9 at several points of a real `dgrl train`, then `--resume`, must end with the same
// metrics as an uninterrupted run (CPU, same seed).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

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
                       "low.td3.hidden=32,32",
                       "low.td3.batch_size=32",
                       "low.vq.hidden=16",
                       "low.vq.codes=8",
                       "planner.min_nodes=2",
                       "replay.capacity=20000"};

pid_t spawn(const std::vector<std::string>& args) {
  pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string bin = std::string(DGRL_BINARY_DIR) + "/bin/dgrl";
    argv.push_back(const_cast<char*>(bin.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    // quiet child
    freopen("/dev/null", "w", stderr);
    freopen("/dev/null", "w", stdout);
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

std::vector<std::string> train_args(const std::string& out) {
  std::vector<std::string> a = {"train",
                                std::string(DGRL_SOURCE_DIR) + "/configs/pointmaze_u.yaml"};
  for (const char* o : kTiny) a.push_back(o);
  a.push_back("--out");
  a.push_back(out);
  return a;
}

long long checkpoint_step(const std::string& dir) {
  std::string latest = dir + "/checkpoints/latest";
  if (!dgrl::file_exists(latest)) return -1;
  std::string name = dgrl::read_file(latest);  // ckpt_<12 digits>.bin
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

TEST(KillResume, KillNineAtSeveralPointsThenResumeMatchesUninterruptedRun) {
  std::string a = (fs::temp_directory_path() / "dgrl_kill_a").string();
  std::string b = (fs::temp_directory_path() / "dgrl_kill_b").string();
  fs::remove_all(a);
  fs::remove_all(b);
  ASSERT_EQ(wait_exit(spawn(train_args(a))), 0);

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
  // the final evaluation agrees in everything but its wall-clock fields and the OMPL geodesic
  // (a time-limited planner on OMPL's process-wide random stream: not bit-reproducible)
  auto final_a = nlohmann::json::parse(dgrl::read_file(a + "/final_eval.json"));
  auto final_b = nlohmann::json::parse(dgrl::read_file(b + "/final_eval.json"));
  for (const char* f :
       {"search_ms_per_decision", "decision_ms_per_step", "geodesic", "path_ratio"}) {
    final_a.erase(f);
    final_b.erase(f);
  }
  EXPECT_EQ(final_a, final_b);
}

}  // namespace
