#include "agent/run_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/build_info.h"
#include "core/error.h"
#include "core/fs.h"
#include "tuning/blas.h"
#include "tuning/machine.h"

namespace dgrl {

std::string config_hash(const RunConfig& cfg, std::vector<std::string> keys) {
  RunConfig c = cfg;
  ConfigSchema schema = make_schema(&c);
  std::sort(keys.begin(), keys.end());
  std::string text;
  for (const auto& k : keys) {
    if (k == "total_steps") continue;
    if (schema.has(k)) {
      text += k + "=" + schema.get(k) + "\n";
    } else if (const std::string* kept = schema.retired_value(k)) {
      // a run whose config.yaml lists a retired key hashed it at that value when it was written
      text += k + "=" + *kept + "\n";
    }
  }
  return "v2:" + std::to_string(fnv1a64(text));
}

std::vector<std::string> all_config_keys(const RunConfig& cfg) {
  RunConfig c = cfg;
  return make_schema(&c).keys();
}

void RunStore::create(const std::string& config_yaml) const {
  if (file_exists(path("checkpoints/latest")) || file_exists(path("metrics.csv")))
    throw Error(dir_ + ": already holds a run (use `dgrl train --resume " + dir_ +
                "` to continue it, or choose another --out)");
  make_dirs(path("checkpoints"));
  write_config(config_yaml);
}

void RunStore::write_config(const std::string& config_yaml) const {
  write_file_atomic(path("config.yaml"), config_yaml);
}

RunConfig RunStore::read_config(std::vector<std::string>* keys) const {
  const std::string cfg_path = path("config.yaml");
  if (!file_exists(cfg_path))
    throw Error(dir_ + ": not a run directory (no config.yaml; create one with `dgrl train`)");
  RunConfig cfg = load_config(cfg_path, {});
  if (keys) *keys = ConfigSchema::keys_in_yaml(read_file(cfg_path), cfg_path);
  return cfg;
}

std::string RunStore::checkpoint_name(long long step) {
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt_%012lld.bin", step);
  return name;
}

std::vector<std::string> RunStore::checkpoint_files() const {
  const std::string cdir = path("checkpoints");
  std::vector<std::string> all;
  if (!std::filesystem::is_directory(cdir)) return all;
  for (const auto& e : std::filesystem::directory_iterator(cdir)) {
    std::string f = e.path().filename().string();
    if (f.rfind("ckpt_", 0) == 0 && f.size() > 4 && f.substr(f.size() - 4) == ".bin")
      all.push_back(f);
  }
  std::sort(all.begin(), all.end());  // names sort by step
  return all;
}

bool RunStore::has_checkpoint() const {
  return file_exists(path("checkpoints/latest")) || !checkpoint_files().empty();
}

void RunStore::write_checkpoint(const Checkpoint& ck, int keep) const {
  const std::string name = checkpoint_name(ck.step), cdir = path("checkpoints");
  dgrl::write_checkpoint(cdir + "/" + name, ck);
  write_file_atomic(cdir + "/latest", name + "\n");
  write_file_atomic(path("graph.json"), ck.sections.at("graph"));
  // rotate: keep the newest `keep` files; the new one is already durable and named by
  // `latest`, so a failure before this point leaves the older ones in place
  std::vector<std::string> all = checkpoint_files();
  for (size_t i = 0; i + keep < all.size(); ++i) std::filesystem::remove(cdir + "/" + all[i]);
}

Checkpoint RunStore::read_checkpoint(const std::string& chosen, std::string* path_read) const {
  const std::string cdir = path("checkpoints");
  std::string name = chosen;
  if (name.empty()) {
    const std::string latest = cdir + "/latest";
    if (file_exists(latest)) {
      name = read_file(latest);
      while (!name.empty() && (name.back() == '\n' || name.back() == ' ')) name.pop_back();
    } else if (std::vector<std::string> files = checkpoint_files(); !files.empty()) {
      name = files.back();  // killed between a checkpoint's write and `latest`'s
    } else {
      throw Error(dir_ +
                  ": no checkpoint yet (checkpoints/latest is missing); start the run again");
    }
  } else if (!file_exists(cdir + "/" + name)) {
    std::string have;
    for (const auto& f : checkpoint_files()) have += (have.empty() ? "" : ", ") + f;
    throw Error(cdir + "/" + name + ": no such checkpoint (have: " + have + ")");
  }
  std::string file = cdir + "/" + name;
  Checkpoint ck;
  try {
    ck = dgrl::read_checkpoint(file);
  } catch (const Error& bad) {
    if (!chosen.empty()) throw;  // an explicitly chosen checkpoint is not swapped for another
    // A damaged newest checkpoint (truncated, flipped bytes) falls back to the newest older one
    // that reads cleanly; the damaged file is left as it is for inspection.
    std::vector<std::string> files = checkpoint_files();
    bool found = false;
    for (auto it = files.rbegin(); it != files.rend() && !found; ++it) {
      if (*it >= name) continue;
      try {
        ck = dgrl::read_checkpoint(cdir + "/" + *it);
      } catch (const Error&) {
        continue;
      }
      std::fprintf(stderr, "dgrl: warning: %s; using %s (step %lld) instead\n", bad.what(),
                   it->c_str(), ck.step);
      file = cdir + "/" + *it;
      found = true;
    }
    if (!found)
      throw Error(std::string(bad.what()) + "; no older checkpoint in " + cdir +
                  " reads cleanly either: train the run again from its config.yaml");
  }
  if (path_read) *path_read = file;
  return ck;
}

void RunStore::record_history(const char* event, long long step) const {
  const std::string file = path("history.json");
  nlohmann::json h = nlohmann::json::array();
  if (file_exists(file)) {
    h = nlohmann::json::parse(read_file(file), nullptr, /*allow_exceptions=*/false);
    if (!h.is_array()) {
      // informational only: training goes on, and the damaged file is kept beside the new one
      std::filesystem::rename(file, file + ".damaged");
      std::fprintf(stderr, "%s: not a JSON list; kept as history.json.damaged, starting anew\n",
                   file.c_str());
      h = nlohmann::json::array();
    }
  }
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
  const std::time_t now = std::time(nullptr);
  char utc[32];
  std::strftime(utc, sizeof utc, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  h.push_back({{"event", event},
               {"step", step},
               {"dgrl", build_version()},
               {"commit", build_commit()},
               {"dirty", build_dirty()},
               {"blas", blas_kernels().describe()},
               {"host", host},
               {"cpu", cpu_description()},
               {"utc", utc}});
  write_file_atomic(file, h.dump(2) + "\n");
}

void RunStore::append_guard_log(const std::string& line) const {
  append_line(path("guard.log"), line);
}

void RunStore::clear_logs() const {
  std::error_code ec;
  std::filesystem::remove(path("metrics.csv"), ec);
  std::filesystem::remove_all(path("tb"), ec);
}

void RunStore::export_model(const std::string& out_dir, const Checkpoint& ck,
                            const std::string& model_json) const {
  if (out_dir.empty()) throw Error("command line: dgrl export needs --out MODEL_DIR");
  if (std::filesystem::exists(out_dir))
    throw Error(out_dir + ": already exists (choose a new --out; an export never overwrites)");
  const std::string name = checkpoint_name(ck.step);
  // built beside its destination and renamed into place, so a failure leaves no half a model
  const std::string tmp = out_dir + ".tmp-export";
  std::error_code ec;
  std::filesystem::remove_all(tmp, ec);
  try {
    make_dirs(tmp + "/checkpoints");
    write_file_atomic(tmp + "/config.yaml", read_file(path("config.yaml")));
    dgrl::write_checkpoint(tmp + "/checkpoints/" + name, ck);
    write_file_atomic(tmp + "/checkpoints/latest", name + "\n");
    for (const char* f : {"final_eval.json", "metrics.csv"})
      if (file_exists(path(f))) write_file_atomic(tmp + "/" + f, read_file(path(f)));
    write_file_atomic(tmp + "/model.json", model_json);
    std::filesystem::rename(tmp, out_dir, ec);
    if (ec) throw Error(out_dir + ": cannot be created (" + ec.message() + ")");
  } catch (...) {
    std::filesystem::remove_all(tmp, ec);  // no half a model is left behind
    throw;
  }
}

std::unique_ptr<RunLock> RunLock::acquire(const std::string& run_dir, double wait_seconds) {
  make_dirs(run_dir);
  const std::string file = run_dir + "/.lock";
  // not truncated on open: the holder's PID stays readable until this process holds the lock
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(file + ": cannot open the run's lock file: " + std::strerror(errno));
  std::unique_ptr<RunLock> lock(new RunLock);
  lock->fd_ = fd;
  const auto t0 = std::chrono::steady_clock::now();
  while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK && errno != EINTR)
      throw Error(file + ": cannot lock the run directory: " + std::strerror(errno));
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (waited >= wait_seconds) {
      std::string pid = read_file(file);
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      const std::string holder = pid.empty() ? "another process" : "process " + pid;
      throw Error(run_dir + ": " + holder + " is training in this run directory (" + file +
                  " is locked" +
                  (wait_seconds > 0
                       ? ", still after " + std::to_string(static_cast<long long>(wait_seconds)) +
                             " s of --wait-lock"
                       : "") +
                  "); wait for it to end or stop it, then `dgrl train --resume " + run_dir + "`");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::string me = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
    throw Error(file + ": cannot write this process's PID: " + std::strerror(errno));
  return lock;
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

}  // namespace dgrl
