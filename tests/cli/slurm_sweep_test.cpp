// dgrl sweep --backend slurm against a real one-node Slurm cluster (scripts/slurm-local.sh,
// which .ci/run starts): a sweep goes in as a job array, one task is preempted mid-run with
// `scontrol requeue`, and every run still finishes with the metrics of an uninterrupted run.
// Skipped, with the reason, when no cluster answers (SLURM_CONF unset or sinfo failing).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <thread>

#include "core/fs.h"

namespace {

namespace fs = std::filesystem;

std::string sh(const std::string& cmd, int* code = nullptr) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int ws = pclose(p);
  if (code) *code = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128;
  return out;
}

std::string dgrl() { return std::string(DGRL_BINARY_DIR) + "/bin/dgrl"; }

const std::vector<std::string> kTiny = {"total_steps=1600",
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

// metrics.csv's columns that do not measure time
std::string learning_columns(const std::string& dir) {
  std::istringstream in(dgrl::read_file(dir + "/metrics.csv"));
  std::string line, header, out;
  std::getline(in, header);
  std::vector<bool> keep;
  {
    std::istringstream h(header);
    std::string c;
    while (std::getline(h, c, ',')) keep.push_back(c.rfind("time/", 0) != 0);
  }
  in.clear();
  in.seekg(0);
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string c;
    for (size_t i = 0; std::getline(cells, c, ','); ++i)
      if (i < keep.size() && keep[i]) out += c + ",";
    out += "\n";
  }
  return out;
}

long long checkpoint_step(const std::string& dir) {
  const std::string latest = dir + "/checkpoints/latest";
  if (!dgrl::file_exists(latest)) return -1;
  const std::string name = dgrl::read_file(latest);
  return name.size() > 17 ? std::atoll(name.substr(5, 12).c_str()) : -1;
}

TEST(SlurmSweep, APreemptedTaskRequeuesAndEveryRunMatchesAnUninterruptedOne) {
  if (!std::getenv("SLURM_CONF") || sh("sinfo -h").empty() ||
      sh("sinfo -h").find("error") != std::string::npos)
    GTEST_SKIP() << "no Slurm cluster answers (start one: eval $(scripts/slurm-local.sh start))";
  const std::string base = (fs::temp_directory_path() / "dgrl_slurm_sweep").string();
  fs::remove_all(base);
  fs::create_directories(base);
  const std::string sweep = base + "/sweep.yaml";
  std::string overrides;
  for (const auto& o : kTiny) overrides += (overrides.empty() ? "\"" : ", \"") + o + "\"";
  dgrl::write_file_atomic(sweep, "config: " + std::string(DGRL_SOURCE_DIR) +
                                     "/configs/pointmaze_u.yaml\nout: " + base +
                                     "/runs\nseeds: [0, 1]\noverrides: [" + overrides + "]\n");
  int code = 0;
  std::string out = sh(dgrl() + " sweep " + sweep + " --backend slurm", &code);
  ASSERT_EQ(code, 0) << out;
  ASSERT_NE(out.find("submitted job array"), std::string::npos) << out;
  const std::string job = dgrl::read_file(base + "/runs/slurm/job_id");
  const std::string script = dgrl::read_file(base + "/runs/slurm/sweep.sbatch");
  EXPECT_NE(script.find("#SBATCH --requeue"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --signal=B:USR1@"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --array=0,1"), std::string::npos) << script;

  // preempt seed 0's task once it has a checkpoint and before it ends
  const std::string run0 = base + "/runs/seed-0";
  const auto t0 = std::chrono::steady_clock::now();
  bool preempted = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::minutes(5)) {
    if (checkpoint_step(run0) >= 400 && !dgrl::file_exists(run0 + "/final_eval.json")) {
      const std::string id = dgrl::read_file(base + "/runs/slurm/job_id");
      std::string j = id.substr(0, id.find('\n'));
      sh("scontrol requeue " + j + "_0", &code);
      ASSERT_EQ(code, 0);
      // a requeued job waits ~2 minutes before it is eligible again; start it now
      std::this_thread::sleep_for(std::chrono::seconds(2));
      sh("scontrol update JobId=" + j + "_0 StartTime=now");
      preempted = true;
      break;
    }
    if (dgrl::file_exists(run0 + "/final_eval.json")) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_TRUE(preempted) << "seed 0 finished before it could be preempted, or never started";
  out = sh(dgrl() + " sweep " + sweep + " --status", &code);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("seed-0"), std::string::npos) << out;

  // waits for the array (submitting nothing new: both runs are still queued), then summarizes
  out = sh("timeout 600 " + dgrl() + " sweep " + sweep + " --backend slurm --wait", &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(out.find("submitted"), std::string::npos) << out;
  EXPECT_NE(out.find("0 without a final evaluation"), std::string::npos) << out;
  EXPECT_NE(dgrl::read_file(run0 + ".log").find("resum"), std::string::npos)
      << "seed 0 was not resumed: " << dgrl::read_file(run0 + ".log");
  out = sh(dgrl() + " sweep " + sweep + " --status");
  EXPECT_NE(out.find("2 finished"), std::string::npos) << out;

  // the same runs trained here without any interruption
  for (const char* seed : {"0", "1"}) {
    const std::string ref = base + "/ref-" + seed;
    std::string args;
    for (const auto& o : kTiny) args += " " + o;
    sh(dgrl() + " train " + std::string(DGRL_SOURCE_DIR) + "/configs/pointmaze_u.yaml" + args +
           " seed=" + seed + " --out " + ref,
       &code);
    ASSERT_EQ(code, 0);
    EXPECT_EQ(learning_columns(base + "/runs/seed-" + seed), learning_columns(ref)) << seed;
  }
  (void)job;
}

}  // namespace
