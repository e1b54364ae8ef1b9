#pragma once
// A run directory on disk, and nothing of what trains in it:
//   RUN_DIR/config.yaml            resolved config (every key, with its doc)
//   RUN_DIR/metrics.csv            one row per evaluation (agent/logger.h)
//   RUN_DIR/graph.json             the goal graph at the latest checkpoint
//   RUN_DIR/checkpoints/ckpt_<step>.bin, RUN_DIR/checkpoints/latest
//   RUN_DIR/history.json           who trained which stretch (build, BLAS kernels, host, time)
//   RUN_DIR/final_eval.json        the final evaluation (written when the run completes)
//   RUN_DIR/plans.jsonl            its episodes' plans: one JSON line per episode with every
//                                  search's path as code tuples and their goal-space prototypes
//   RUN_DIR/eval_<hl>.json         `dgrl eval --high-level hl` results (for `dgrl compare`)
//   RUN_DIR/tb/events.out.tfevents.* the metrics rows as TensorBoard scalars (same tags), when
//                                  a TensorBoard writer is plugged in (as `dgrl train` does)
//   RUN_DIR/guard.log              non-finite values caught and what was done (only if any)
//   RUN_DIR/.lock                  held by the one `dgrl train` writing the run (RunLock)
// Every file is written atomically (core/fs.h), so readers (`dgrl eval`, `export`, `graph`,
// `report`) never see half a file and need no lock.
#include <memory>
#include <string>
#include <vector>

#include "agent/settings.h"
#include "core/checkpoint.h"

namespace dgrl {

// What a checkpoint remembers of the config: "key=value" of the keys the run's config.yaml sets,
// so a config.yaml edited after the run started is caught, while keys added by a later dgrl
// version (absent from an older run's file, so at their defaults) do not orphan older runs.
// total_steps may change on resume (to extend a run) and is left out; a retired key the file
// lists counts at its kept value (ConfigSchema::retire), as it did when the checkpoint was written.
std::string config_hash(const RunConfig& cfg, std::vector<std::string> keys);
// every config key of this dgrl version
std::vector<std::string> all_config_keys(const RunConfig& cfg);

class RunStore {
 public:
  explicit RunStore(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  // A new run: the directory, checkpoints/ and config.yaml. Throws dgrl::Error if it already
  // holds a run (a run is never overwritten).
  void create(const std::string& config_yaml) const;
  void write_config(const std::string& config_yaml) const;
  // The run's config.yaml and the keys it sets; "not a run directory" when it has none.
  RunConfig read_config(std::vector<std::string>* keys) const;

  // whether a checkpoint file was ever completed (`latest`, or a ckpt_*.bin it did not name yet)
  bool has_checkpoint() const;
  // Writes ckpt_<step>.bin, points `latest` at it, copies its graph to graph.json and keeps the
  // newest `keep` checkpoint files.
  void write_checkpoint(const Checkpoint& ck, int keep) const;
  // The checkpoint file `name` in checkpoints/ (kept as it is if damaged), or with an empty
  // name the one `latest` names, falling back to the newest older one that reads cleanly if it
  // is damaged (with a warning on stderr). *path receives the file that was read.
  Checkpoint read_checkpoint(const std::string& name, std::string* path) const;
  // ckpt_*.bin in checkpoints/, oldest first
  std::vector<std::string> checkpoint_files() const;
  static std::string checkpoint_name(long long step);

  // Appends one entry to history.json for a stretch of training that begins now ("start" or
  // "resume"): step, the build (core/build_info.h), BLAS kernels, host and time, so a run
  // trained by several binaries says which trained what. A damaged file is kept aside.
  void record_history(const char* event, long long step) const;
  void append_guard_log(const std::string& line) const;
  // A run killed before its first checkpoint starts again: its partial metrics.csv and
  // TensorBoard files go (config.yaml and history.json stay).
  void clear_logs() const;

  // Writes an exported model into out_dir (new; built aside and renamed into place, so a
  // failure leaves nothing): config.yaml as the run has it, model.json, the run's
  // final_eval.json and metrics.csv, and `ck` as its one checkpoint.
  void export_model(const std::string& out_dir, const Checkpoint& ck,
                    const std::string& model_json) const;

 private:
  std::string dir_;
};

// One writer per run directory: an exclusive flock(2) on RUN_DIR/.lock, released by the kernel
// when the process ends however it ends, with the holder's PID written into the file so that a
// second writer can name it.
class RunLock {
 public:
  // Takes the lock, waiting up to wait_seconds (0: not at all) for another holder to let go;
  // throws dgrl::Error naming the holder's PID when it cannot. Creates the directory if needed.
  static std::unique_ptr<RunLock> acquire(const std::string& run_dir, double wait_seconds = 0);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  RunLock() = default;
  int fd_ = -1;
};

}  // namespace dgrl
