#include "agent/trainer.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "agent/high_level.h"
#include "core/build_info.h"
#include "core/checkpoint.h"
#include "core/error.h"
#include "core/fs.h"
#include "envs/registry.h"
#include "planning/motion_planner.h"
#include "tuning/blas.h"
#include "tuning/machine.h"
#include "viz/tensorboard.h"

namespace dgrl {

const std::vector<std::string> kMetricColumns = {"step",
                                                 "episodes",
                                                 "rollout/success_rate",
                                                 "eval/success_rate",
                                                 "eval/mean_steps",
                                                 "eval/final_distance",
                                                 "eval/mean_return",
                                                 "train/critic_loss",
                                                 "train/actor_loss",
                                                 "train/q_mean",
                                                 "vq/commit",
                                                 "vq/recon",
                                                 "vq/used_codes",
                                                 "vq/perplexity",
                                                 "graph/nodes",
                                                 "graph/edges",
                                                 "graph/components",
                                                 "plan/replans_per_episode",
                                                 "time/elapsed_s",
                                                 "time/steps_per_s",
                                                 "time/env_s",
                                                 "time/update_s",
                                                 "time/plan_s",
                                                 "time/graph_s",
                                                 "time/eval_s"};

const std::vector<std::string> kManagerMetricColumns = {"hl/critic_loss", "hl/actor_loss",
                                                        "hl/adjacency_constraint",
                                                        "hl/correction_kept", "hl/adjacency_loss"};
// with planner.explore_random_steps: the share of training steps since the last row (warm-up
// steps included) that the planner's explore phase took at random
const std::vector<std::string> kExploreMetricColumns = {"train/random_share"};
// on envs whose body can flip (EnvSpec::can_flip): the share of training episodes since the last
// row, and of that row's evaluation episodes, that ended with the body upside down
const std::vector<std::string> kFlipMetricColumns = {"rollout/flipped_rate", "eval/flipped_rate"};

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// What a checkpoint remembers of the config: "key=value" of the keys the run's config.yaml sets,
// so a config.yaml edited after the run started is caught, while keys added by a later dgrl
// version (absent from an older run's file, so at their defaults) do not orphan older runs.
// total_steps may change on resume (to extend a run) and is left out.
std::string config_hash(const RunConfig& cfg, std::vector<std::string> keys) {
  RunConfig c = cfg;
  ConfigSchema schema = make_schema(&c);
  std::sort(keys.begin(), keys.end());
  std::string text;
  for (const auto& k : keys)
    if (k != "total_steps" && schema.has(k)) text += k + "=" + schema.get(k) + "\n";
  return "v2:" + std::to_string(fnv1a64(text));
}

// The hash of checkpoints written before config_hash above: the resolved config.yaml text, which
// then held exactly the keys the file sets.
std::string legacy_config_hash(const RunConfig& cfg, const std::vector<std::string>& keys) {
  RunConfig c = cfg;
  c.train.total_steps = 0;
  return std::to_string(fnv1a64(make_schema(&c).to_yaml(keys)));
}

std::vector<std::string> all_keys(const RunConfig& cfg) {
  RunConfig c = cfg;
  return make_schema(&c).keys();
}

std::string fmt(double v) {
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

std::unique_ptr<GoalEnv> build_env(const RunConfig& cfg) {
  EnvOptions o;
  o.maze_file = cfg.maze_file;
  o.protocol = cfg.env_protocol;
  return make_env(cfg.env, o);
}

LowLevelSettings effective_low(const RunConfig& cfg) {
  LowLevelSettings l = cfg.low;
  // the graph needs codes, so the quantizer is trained whenever the planner may be used
  if (cfg.high_level == "graph") l.train_quantizer = true;
  return l;
}

// planner.geometry names: map (older name maze) and octomap (older name occupancy)
bool uses_map(const std::string& g) { return g == "map" || g == "maze"; }
bool uses_octomap(const std::string& g) { return g == "octomap" || g == "occupancy"; }

bool stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

// Thrown inside Trainer::run when a guard sees a NaN or Inf; handled there (stop or roll back).
struct NonFinite {
  std::string what;
  long long step;
};

// Index of the first non-finite value, or -1.
int first_nonfinite(const Vec& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return static_cast<int>(i);
  return -1;
}

void check_step_finite(const StepResult& r, long long step) {
  auto fail = [&](const char* name, const Vec& v, int i) {
    throw NonFinite{
        std::string(name) + "[" + std::to_string(i) + "] = " + fmt(v[i]) + " from the environment",
        step};
  };
  if (int i = first_nonfinite(r.obs.observation); i >= 0) fail("observation", r.obs.observation, i);
  if (int i = first_nonfinite(r.obs.achieved_goal); i >= 0)
    fail("achieved_goal", r.obs.achieved_goal, i);
  if (!std::isfinite(r.reward))
    throw NonFinite{"reward = " + fmt(r.reward) + " from the environment", step};
}

// A metrics row (in the run's column order) as TensorBoard scalars: every column but the step.
std::vector<std::pair<std::string, double>> row_scalars(const std::vector<std::string>& columns,
                                                        const std::vector<double>& row) {
  std::vector<std::pair<std::string, double>> out;
  for (size_t i = 1; i < row.size() && i < columns.size(); ++i)
    out.emplace_back(columns[i], row[i]);
  return out;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}

std::vector<std::string> checkpoint_files(const std::string& cdir) {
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

}  // namespace

std::string EvalResult::to_json() const {
  nlohmann::json j = {{"env", env},
                      {"high_level", high_level},
                      {"protocol", protocol},
                      {"protocol_name", protocol_name},
                      {"episodes", episodes},
                      {"success_rate", success_rate},
                      {"mean_steps", mean_steps},
                      {"mean_final_distance", mean_final_distance},
                      {"mean_return", mean_return},
                      {"replans_per_episode", replans_per_episode},
                      {"search_ms_per_decision", search_ms_per_decision},
                      {"searches", searches},
                      {"searches_limited", searches_limited},
                      {"decision_ms_per_step", decision_ms_per_step},
                      {"path_ratio", path_ratio},
                      {"subgoal_distance", subgoal_distance},
                      {"geodesic", geodesic},
                      {"geometry", geometry},
                      {"eval_seed", eval_seed},
                      {"adaptation", adaptation},
                      {"stochastic", stochastic},
                      {"dgrl", build_version()},
                      {"cpu", cpu_description()}};
  if (can_flip) j["flipped_rate"] = flipped_rate;
  return j.dump(2);
}

Trainer::Trainer(const RunConfig& cfg, const std::string& run_dir, bool fresh)
    : cfg_(cfg),
      dir_(run_dir),
      graph_(2, cfg.graph),
      explore_rng_(derive_seed(cfg.seed, "explore")),
      sample_rng_(derive_seed(cfg.seed, "sampling")) {
  hash_keys_ = all_keys(cfg_);  // a new run's config.yaml sets every key; open() narrows this
  env_ = build_env(cfg_);
  const EnvSpec& spec = env_->spec();
  graph_ = GoalGraph(spec.goal_dim, cfg_.graph);
  replay_ = std::make_unique<ReplayBuffer>(spec, cfg_.replay);
  agent_ = make_low_level(spec, effective_low(cfg_), cfg_.seed);
  if (cfg_.high_level == "learned")
    manager_ = std::make_unique<HRACManager>(spec, cfg_.hrac, cfg_.seed);
  // a throwaway planner validates the planner settings now rather than at the first episode
  GraphPlanner{graph_, cfg_.planner};
  set_motion_seed(derive_seed(cfg_.seed, "motion"));  // OMPL's process-wide seed (first wins)
  refresh_geometry();  // the map now; an occupancy map once replay holds visits
  env_->reset(derive_seed(cfg_.seed, "env"), ResetMode::kTrain);
  next_eval_ = cfg_.train.eval_interval;
  next_ckpt_ = cfg_.train.checkpoint_interval;
  next_graph_ = std::max(cfg_.train.graph_interval, cfg_.train.warmup_steps);
  metric_columns_ = kMetricColumns;
  if (manager_)
    metric_columns_.insert(metric_columns_.end(), kManagerMetricColumns.begin(),
                           kManagerMetricColumns.end());
  if (cfg_.high_level == "graph" && cfg_.planner.explore_random_steps > 0)
    metric_columns_.insert(metric_columns_.end(), kExploreMetricColumns.begin(),
                           kExploreMetricColumns.end());
  if (spec.can_flip)
    metric_columns_.insert(metric_columns_.end(), kFlipMetricColumns.begin(),
                           kFlipMetricColumns.end());
  if (!fresh) return;
  if (file_exists(dir_ + "/checkpoints/latest") || file_exists(dir_ + "/metrics.csv"))
    throw Error(dir_ + ": already holds a run (use `dgrl train --resume " + dir_ +
                "` to continue it, or choose another --out)");
  make_dirs(dir_ + "/checkpoints");
  write_file_atomic(dir_ + "/config.yaml", config_to_yaml(cfg_));
  std::string header;
  for (size_t i = 0; i < metric_columns_.size(); ++i) header += (i ? "," : "") + metric_columns_[i];
  write_file_atomic(dir_ + "/metrics.csv", header + "\n");
  open_tensorboard(true);
}

Trainer::Trainer(const RunConfig& cfg, const std::string& run_dir) : Trainer(cfg, run_dir, true) {}
Trainer::~Trainer() = default;

std::unique_ptr<Trainer> Trainer::open(const std::string& run_dir, const std::string& checkpoint) {
  std::string cfg_path = run_dir + "/config.yaml";
  if (!file_exists(cfg_path))
    throw Error(run_dir + ": not a run directory (no config.yaml; create one with `dgrl train`)");
  RunConfig cfg = load_config(cfg_path, {});
  std::unique_ptr<Trainer> t(new Trainer(cfg, run_dir, false));
  t->hash_keys_ = ConfigSchema::keys_in_yaml(read_file(cfg_path), cfg_path);
  t->load_latest(checkpoint);
  return t;
}

std::unique_ptr<Trainer> Trainer::resume(const std::string& run_dir, long long total_steps) {
  auto t = open(run_dir);
  if (t->exported_)
    throw Error(run_dir +
                ": an exported model (dgrl export) holds no replay buffer or optimizer "
                "state; it can be evaluated, not resumed (resume the run it came from)");
  if (total_steps > 0 && total_steps != t->cfg_.train.total_steps) {
    t->cfg_.train.total_steps = total_steps;
    write_file_atomic(run_dir + "/config.yaml", config_to_yaml(t->cfg_));
    t->hash_keys_ = all_keys(t->cfg_);  // the rewritten file sets every key of this version
  }
  t->truncate_logs();
  return t;
}

void Trainer::open_tensorboard(bool fresh) {
  const std::string tb_dir = dir_ + "/tb";
  if (fresh || tb_file_.empty()) {
    tb_ = std::make_unique<EventWriter>(tb_dir);
    tb_file_ = tb_->filename();
    tb_t0_ = unix_time_now();
  } else {
    tb_ = std::make_unique<EventWriter>(tb_dir, tb_file_);
  }
}

void Trainer::record_history(const char* event) {
  const std::string path = dir_ + "/history.json";
  nlohmann::json h = nlohmann::json::array();
  if (file_exists(path)) {
    h = nlohmann::json::parse(read_file(path), nullptr, /*allow_exceptions=*/false);
    if (!h.is_array()) {
      // informational only: training goes on, and the damaged file is kept beside the new one
      std::filesystem::rename(path, path + ".damaged");
      std::fprintf(stderr, "%s: not a JSON list; kept as history.json.damaged, starting anew\n",
                   path.c_str());
      h = nlohmann::json::array();
    }
  }
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
  const std::time_t now = std::time(nullptr);
  char utc[32];
  std::strftime(utc, sizeof utc, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  h.push_back({{"event", event},
               {"step", step_},
               {"dgrl", build_version()},
               {"commit", build_commit()},
               {"dirty", build_dirty()},
               {"blas", blas_kernels().describe()},
               {"host", host},
               {"cpu", cpu_description()},
               {"utc", utc}});
  write_file_atomic(path, h.dump(2) + "\n");
}

void Trainer::truncate_logs() {
  // Drop metric rows written after the checkpoint, so the resumed run appends exactly once, and
  // any partial row (a write cut short by a kill or a full disk has fewer columns).
  std::string csv = read_file(dir_ + "/metrics.csv");
  std::istringstream in(csv);
  std::string line, kept;
  bool first = true;
  // The file's header is the run's column list: a run started by an older dgrl keeps the columns
  // it began with (e.g. HRAC runs from before the hl/ columns), so its rows stay aligned.
  if (std::getline(in, line) && !line.empty()) {
    std::vector<std::string> header = split_csv_line(line);
    // the columns this config writes (set by the constructor); the file may hold fewer
    const std::vector<std::string> expected = metric_columns_;
    for (const auto& c : header) {
      if (std::find(expected.begin(), expected.end(), c) == expected.end())
        throw Error(dir_ + "/metrics.csv: unknown column '" + c +
                    "' in the header (restore the file's first line from another run of the "
                    "same agent)");
    }
    if (header.empty() || header[0] != "step")
      throw Error(dir_ +
                  "/metrics.csv: the header must start with 'step' (restore its first "
                  "line from another run of the same agent)");
    metric_columns_ = header;
  }
  in.clear();
  in.seekg(0);
  const auto columns = static_cast<long>(metric_columns_.size());
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (!first) {
      if (std::count(line.begin(), line.end(), ',') + 1 != columns) continue;
      long long s = std::atoll(line.substr(0, line.find(',')).c_str());
      if (s > step_) continue;
    }
    first = false;
    kept += line + "\n";
  }
  write_file_atomic(dir_ + "/metrics.csv", kept);

  // the TensorBoard file, rebuilt from the kept rows (a run from before tb/ existed gets one)
  tb_.reset();
  if (tb_file_.empty()) {
    open_tensorboard(true);
    tb_.reset();
  }
  std::string events = tfrecord(encode_file_version_event(tb_t0_));
  std::istringstream rows(kept);
  std::getline(rows, line);  // header
  while (std::getline(rows, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::atof(cell.c_str()));
    const size_t elapsed = static_cast<size_t>(
        std::find(metric_columns_.begin(), metric_columns_.end(), "time/elapsed_s") -
        metric_columns_.begin());
    if (row.size() != metric_columns_.size()) continue;
    const double t = elapsed < row.size() ? row[elapsed] : 0;
    events += tfrecord(encode_scalars_event(row_scalars(metric_columns_, row),
                                            static_cast<int64_t>(row[0]), tb_t0_ + t));
  }
  make_dirs(dir_ + "/tb");
  write_file_atomic(dir_ + "/tb/" + tb_file_, events);
  open_tensorboard(false);
}

void Trainer::load_latest(const std::string& chosen) {
  const std::string cdir = dir_ + "/checkpoints";
  std::string name = chosen;
  if (name.empty()) {
    std::string latest = cdir + "/latest";
    if (!file_exists(latest))
      throw Error(dir_ +
                  ": no checkpoint yet (checkpoints/latest is missing); start the run again");
    name = read_file(latest);
    while (!name.empty() && (name.back() == '\n' || name.back() == ' ')) name.pop_back();
  } else if (!file_exists(cdir + "/" + name)) {
    std::string have;
    for (const auto& f : checkpoint_files(cdir)) have += (have.empty() ? "" : ", ") + f;
    throw Error(cdir + "/" + name + ": no such checkpoint (have: " + have + ")");
  }
  std::string path = cdir + "/" + name;
  Checkpoint ck;
  try {
    ck = read_checkpoint(path);
  } catch (const Error& bad) {
    if (!chosen.empty()) throw;  // an explicitly chosen checkpoint is not swapped for another
    // A damaged newest checkpoint (truncated, flipped bytes) falls back to the newest older one
    // that reads cleanly; the damaged file is left as it is for inspection.
    std::vector<std::string> files = checkpoint_files(cdir);
    bool found = false;
    for (auto it = files.rbegin(); it != files.rend() && !found; ++it) {
      if (*it >= name) continue;
      try {
        ck = read_checkpoint(cdir + "/" + *it);
      } catch (const Error&) {
        continue;
      }
      std::fprintf(stderr, "dgrl: warning: %s; using %s (step %lld) instead\n", bad.what(),
                   it->c_str(), ck.step);
      path = cdir + "/" + *it;
      found = true;
    }
    if (!found)
      throw Error(std::string(bad.what()) + "; no older checkpoint in " + cdir +
                  " reads cleanly either: train the run again from its config.yaml");
  }
  if (ck.config_hash != config_hash(cfg_, hash_keys_) &&
      ck.config_hash != legacy_config_hash(cfg_, hash_keys_))
    throw Error(path + ": checkpoint was written with another config than " + dir_ +
                "/config.yaml (was config.yaml edited after the run started? restore it, or start "
                "a new run with the edited config)");
  // an exported model (dgrl export) has no replay: it is opened for evaluation only
  exported_ = ck.sections.count("model") > 0;
  for (const char* s : {"learner", "replay", "graph", "state"})
    if (!ck.sections.count(s) && !(exported_ && std::string(s) == "replay"))
      throw Error(path + ": checkpoint has no '" + std::string(s) + "' section");
  checkpoint_file_ = path.substr(path.rfind('/') + 1);
  loaded_hash_ = ck.config_hash;
  agent_->load(ck.sections["learner"], path);
  if (manager_) {
    if (!ck.sections.count("manager"))
      throw Error(path + ": checkpoint has no 'manager' section (high_level=learned)");
    manager_->load(ck.sections["manager"], path);
  }
  // each large section is dropped once read, so a load holds the checkpoint about once
  if (!exported_) replay_->deserialize(ck.sections["replay"], path);
  ck.sections.erase("replay");
  graph_ = GoalGraph::from_json(ck.sections["graph"], path);
  ck.sections.erase("graph");
  // the occupancy map as of the last graph rebuild; checkpoints written before it was kept get
  // one learned from their replay
  occupancy_ = OccupancyGrid{};
  if (ck.sections.count("occupancy"))
    occupancy_ = OccupancyGrid::from_json(ck.sections["occupancy"], path);
  else if (uses_octomap(cfg_.planner.geometry) && !exported_)
    occupancy_from_replay();
  refresh_geometry();
  nlohmann::json st;
  try {
    st = nlohmann::json::parse(ck.sections["state"]);
    step_ = st.at("step");
    episodes_ = st.at("episodes");
    update_credit_ = st.at("update_credit");
    next_eval_ = st.at("next_eval");
    next_ckpt_ = st.at("next_ckpt");
    next_graph_ = st.at("next_graph");
    roll_episodes_ = st.at("roll_episodes");
    roll_successes_ = st.at("roll_successes");
    roll_steps_ = st.value("roll_steps", 0LL);
    roll_random_steps_ = st.value("roll_random_steps", 0LL);
    roll_flipped_ = st.value("roll_flipped", 0LL);
    rollbacks_ = st.value("rollbacks", 0);
    tb_file_ = st.value("tb_file", std::string());
    tb_t0_ = st.value("tb_t0", 0.0);
    explore_rng_.set_state(st.at("explore_rng"));
    sample_rng_.set_state(st.at("sample_rng"));
    env_->set_rng_state(st.at("env_rng"));
    const auto& u = st.at("last_update");
    last_update_.critic_loss = u.at(0);
    last_update_.actor_loss = u.at(1);
    last_update_.q_mean = u.at(2);
    last_update_.vq_commit = u.at(3);
    last_update_.vq_recon = u.at(4);
    // absent from checkpoints written before the hl/ columns existed
    const auto lm = st.value("last_manager", std::vector<double>(5, 0.0));
    if (lm.size() != 5) throw Error(path + ": checkpoint state field last_manager needs 5 numbers");
    last_manager_.critic_loss = lm[0];
    last_manager_.actor_loss = lm[1];
    last_manager_.adj_loss = lm[2];
    last_manager_.correction_kept = lm[3];
    last_manager_.adjacency_loss = lm[4];
    const auto& tm = st.at("time");
    t_env_ = tm.at(0);
    t_update_ = tm.at(1);
    t_plan_ = tm.at(2);
    t_graph_ = tm.at(3);
    t_eval_ = tm.at(4);
    t_total_ = tm.at(5);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": checkpoint state section is corrupted (" + std::string(e.what()) + ")");
  }
}

std::string Trainer::state_section() const {
  nlohmann::json st = {
      {"step", step_},
      {"episodes", episodes_},
      {"update_credit", update_credit_},
      {"next_eval", next_eval_},
      {"next_ckpt", next_ckpt_},
      {"next_graph", next_graph_},
      {"roll_episodes", roll_episodes_},
      {"roll_successes", roll_successes_},
      {"roll_steps", roll_steps_},
      {"roll_random_steps", roll_random_steps_},
      {"roll_flipped", roll_flipped_},
      {"rollbacks", rollbacks_},
      {"tb_file", tb_file_},
      {"tb_t0", tb_t0_},
      {"explore_rng", explore_rng_.state()},
      {"sample_rng", sample_rng_.state()},
      {"env_rng", env_->rng_state()},
      {"last_update",
       {last_update_.critic_loss, last_update_.actor_loss, last_update_.q_mean,
        last_update_.vq_commit, last_update_.vq_recon}},
      {"last_manager",
       {last_manager_.critic_loss, last_manager_.actor_loss, last_manager_.adj_loss,
        last_manager_.correction_kept, last_manager_.adjacency_loss}},
      {"time", {t_env_, t_update_, t_plan_, t_graph_, t_eval_, t_total_}}};
  return st.dump();
}

void Trainer::checkpoint() {
  Checkpoint ck;
  ck.step = step_;
  ck.config_hash = config_hash(cfg_, hash_keys_);
  ck.sections["learner"] = agent_->save();
  if (manager_) ck.sections["manager"] = manager_->save();
  ck.sections["replay"] = replay_->serialize();
  ck.sections["graph"] = graph_.to_json();
  if (occupancy_.nx > 0) ck.sections["occupancy"] = occupancy_.to_json();
  ck.sections["state"] = state_section();
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt_%012lld.bin", step_);
  std::string cdir = dir_ + "/checkpoints";
  if (tb_) tb_->flush();
  write_checkpoint(cdir + "/" + name, ck);
  write_file_atomic(cdir + "/latest", std::string(name) + "\n");
  write_file_atomic(dir_ + "/graph.json", ck.sections["graph"]);
  // rotate: keep the newest keep_checkpoints files; the new one is already durable and named
  // by `latest`, so a failure before this point leaves the older ones in place
  std::vector<std::string> all = checkpoint_files(cdir);
  for (size_t i = 0; i + cfg_.train.keep_checkpoints < all.size(); ++i)
    std::filesystem::remove(cdir + "/" + all[i]);
}

void Trainer::export_model(const std::string& out_dir) const {
  if (out_dir.empty()) throw Error("command line: dgrl export needs --out MODEL_DIR");
  if (std::filesystem::exists(out_dir))
    throw Error(out_dir + ": already exists (choose a new --out; an export never overwrites)");
  Checkpoint ck;
  ck.step = step_;
  // the hash the loaded checkpoint was checked against: the export copies config.yaml as it is
  ck.config_hash = loaded_hash_.empty() ? config_hash(cfg_, hash_keys_) : loaded_hash_;
  ck.sections["learner"] = agent_->save_policy();
  if (manager_) ck.sections["manager"] = manager_->save_policy();
  ck.sections["graph"] = graph_.to_json();
  if (occupancy_.nx > 0) ck.sections["occupancy"] = occupancy_.to_json();
  ck.sections["state"] = state_section();
  const nlohmann::json model = {{"source", dir_},
                                {"source_checkpoint", checkpoint_file_},
                                {"step", step_},
                                {"dgrl", build_version()},
                                {"commit", build_commit()}};
  ck.sections["model"] = model.dump();
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt_%012lld.bin", step_);
  // built beside its destination and renamed into place, so a failure leaves no half a model
  const std::string tmp = out_dir + ".tmp-export";
  std::error_code ec;
  std::filesystem::remove_all(tmp, ec);
  try {
    make_dirs(tmp + "/checkpoints");
    write_file_atomic(tmp + "/config.yaml", read_file(dir_ + "/config.yaml"));
    write_checkpoint(tmp + "/checkpoints/" + name, ck);
    write_file_atomic(tmp + "/checkpoints/latest", std::string(name) + "\n");
    for (const char* f : {"final_eval.json", "metrics.csv"})
      if (file_exists(dir_ + "/" + f)) write_file_atomic(tmp + "/" + f, read_file(dir_ + "/" + f));
    write_file_atomic(tmp + "/model.json", model.dump(2) + "\n");
    std::filesystem::rename(tmp, out_dir, ec);
    if (ec) throw Error(out_dir + ": cannot be created (" + ec.message() + ")");
  } catch (...) {
    std::filesystem::remove_all(tmp, ec);  // no half a model is left behind
    throw;
  }
}

void Trainer::rebuild_graph() {
  if (exported_)
    throw Error(dir_ + ": an exported model has no replay buffer to rebuild its graph from");
  graph_.clear();
  std::vector<CodeTuple> codes;
  std::vector<double> visited;
  const int gd = env_->spec().goal_dim;
  const bool critic = cfg_.graph.edge_cost == "critic";
  const int od = env_->spec().obs_dim;
  std::vector<float> node_obs;  // critic costs: one stored observation per node (its last visit)
  for (int i = 0; i < replay_->num_episodes(); ++i) {
    int T = replay_->episode_steps(i);
    const double* ag = replay_->episode_achieved(i);
    agent_->encode_batch(ag, T + 1, &codes);
    graph_.observe_episode(codes, ag);
    if (uses_octomap(cfg_.planner.geometry)) visited.insert(visited.end(), ag, ag + (T + 1) * gd);
    if (critic) {
      node_obs.resize(static_cast<size_t>(graph_.num_nodes()) * od);
      const double* o = replay_->episode_obs(i);
      for (int t = 0; t <= T; ++t) {
        const size_t n = static_cast<size_t>(graph_.find(codes[t]));
        for (int k = 0; k < od; ++k) node_obs[n * od + k] = static_cast<float>(o[t * od + k]);
      }
    }
  }
  if (critic && graph_.num_edges() > 0) {
    // SoRB: an edge costs what the critic expects it to take, so search prefers edges the low
    // level can actually traverse over ones seen once by luck
    const int E = graph_.num_edges();
    std::vector<float> obs(static_cast<size_t>(E) * od), goals(static_cast<size_t>(E) * gd), d(E);
    for (int e = 0; e < E; ++e) {
      const GraphEdge& ed = graph_.edge(e);
      std::copy(&node_obs[static_cast<size_t>(ed.from) * od],
                &node_obs[static_cast<size_t>(ed.from + 1) * od],
                &obs[static_cast<size_t>(e) * od]);
      for (int k = 0; k < gd; ++k)
        goals[e * gd + k] = static_cast<float>(graph_.node(ed.to).mean_goal[k]);
    }
    agent_->distance_batch(obs.data(), goals.data(), E, d.data());
    for (int e = 0; e < E; ++e)
      graph_.set_edge_cost(e,
                           std::isfinite(d[e]) ? std::max(1e-3, static_cast<double>(d[e])) : 1e4);
  }
  // the occupancy map is learned from the same replay, so it is rebuilt with the graph
  if (uses_octomap(cfg_.planner.geometry) && !visited.empty()) {
    set_occupancy(visited);
    refresh_geometry();
  }
  // the geometry proposes edges between components the replay never connected
  if (geometry_ && cfg_.planner.bridge_distance > 0)
    bridge_components(graph_, *geometry_, cfg_.planner.bridge_distance, cfg_.graph.window);
}

OccupancySettings Trainer::occupancy_settings() const {
  OccupancySettings os;
  os.resolution = cfg_.planner.occupancy_resolution;
  os.radius = cfg_.planner.geometry_radius;
  return os;
}

void Trainer::set_occupancy(const std::vector<double>& visited) {
  Rect b;
  if (const MazeSpec* m = env_->maze()) {
    b = m->bounds();
  } else {
    const EnvSpec& s = env_->spec();
    b = {s.goal_low[0], s.goal_low[1], s.goal_high[0], s.goal_high[1]};
  }
  const int gd = env_->spec().goal_dim;
  occupancy_ = occupancy_grid(visited.data(), static_cast<int>(visited.size() / gd), gd, b,
                              occupancy_settings());
}

void Trainer::occupancy_from_replay() {
  std::vector<double> visited;
  const int gd = env_->spec().goal_dim;
  for (int i = 0; i < replay_->num_episodes(); ++i) {
    const double* ag = replay_->episode_achieved(i);
    visited.insert(visited.end(), ag, ag + (replay_->episode_steps(i) + 1) * gd);
  }
  if (!visited.empty()) set_occupancy(visited);
}

void Trainer::refresh_geometry() {
  geometry_.reset();
  if (uses_map(cfg_.planner.geometry)) {
    if (!env_->maze())
      throw Error("planner.geometry=" + cfg_.planner.geometry + ": env " + cfg_.env +
                  " has no maze; use planner.geometry=octomap or none");
    geometry_ = maze_geometry(*env_->maze(), cfg_.planner.geometry_radius);
  } else if (uses_octomap(cfg_.planner.geometry) && occupancy_.nx > 0) {
    geometry_ = occupancy_geometry(occupancy_, occupancy_settings());
  }
}

std::vector<std::string> Trainer::override_planner(const std::vector<std::string>& overrides) {
  if (overrides.empty()) return {};
  RunConfig c = cfg_;
  ConfigSchema schema = make_schema(&c);
  std::vector<std::string> unchanged;
  for (const std::string& o : overrides) {
    const size_t eq = o.find('=');
    if (o.rfind("planner.", 0) != 0 || eq == std::string::npos)
      throw Error("command line: '" + o +
                  "': only planner.KEY=VALUE may be changed for an evaluation (the rest shaped "
                  "the learned state; train a new run to change it)");
    const std::string key = o.substr(0, eq);
    // compared in the schema's own text form, so "1", "1.0" and "true" read alike
    const std::string before = schema.has(key) ? schema.get(key) : "";
    schema.set(key, o.substr(eq + 1), "command line");
    if (schema.get(key) == before) unchanged.push_back(o);
  }
  GraphPlanner{graph_, c.planner};  // validates the new settings
  const bool learn_map = uses_octomap(c.planner.geometry) && occupancy_.nx == 0;
  if (learn_map && exported_)
    throw Error(dir_ +
                ": planner.geometry=octomap needs an occupancy map, and this exported "
                "model has none (nor a replay to learn one from); evaluate the run it came "
                "from, or export a run trained with geometry=octomap");
  cfg_.planner = c.planner;
  // an occupancy map asked for only now is learned from this checkpoint's replay
  if (learn_map) occupancy_from_replay();
  refresh_geometry();
  if (geometry_ && cfg_.planner.bridge_distance > 0)
    bridge_components(graph_, *geometry_, cfg_.planner.bridge_distance, cfg_.graph.window);
  return unchanged;
}

std::unique_ptr<HighLevelController> Trainer::make_controller(const std::string& name) {
  return make_high_level(name, graph_, *agent_, cfg_.planner, geometry_.get(), manager_.get());
}

EvalResult Trainer::evaluate(const std::string& high_level, int episodes,
                             std::vector<EpisodeTrace>* traces, const StepHook& on_step,
                             const EvalOptions& options) {
  RunConfig ecfg = cfg_;
  const std::string& protocol = options.protocol;
  if (!protocol.empty()) ecfg.env_protocol = protocol;
  auto env = build_env(ecfg);
  if (env->spec().obs_dim != env_->spec().obs_dim || env->spec().goal_dim != env_->spec().goal_dim)
    throw Error("protocol " + protocol + " of " + cfg_.env +
                " has other observation or goal sizes than the run's; choose another");
  // built now so that an unknown name or a missing manager fails before any episode
  auto hl = make_controller(high_level);
  EvalResult r;
  r.env = cfg_.env;
  r.high_level = high_level;
  r.protocol = env->spec().protocol;
  r.protocol_name = ecfg.env_protocol.empty() ? "default" : ecfg.env_protocol;
  r.episodes = episodes;
  r.can_flip = env->spec().can_flip;
  r.eval_seed = options.seed >= 0 ? options.seed : eval_seed(cfg_);
  r.adaptation = options.adapt;
  r.stochastic = options.stochastic < 0 ? cfg_.train.eval_stochastic : options.stochastic == 1;
  r.geometry = uses_map(cfg_.planner.geometry)       ? "map"
               : uses_octomap(cfg_.planner.geometry) ? "octomap"
                                                     : "none";
  // the geodesic oracle sees the true walls (evaluation only; the agent never does)
  std::unique_ptr<Geometry> oracle;
  if (env->maze() && env->spec().goal_dim >= 2)
    oracle = maze_geometry(*env->maze(), cfg_.planner.geometry_radius);
  double ratio_sum = 0, geodesic_sum = 0, decision_s = 0, subgoal_sum = 0;
  int ratio_n = 0, geodesic_n = 0;
  const uint64_t base = derive_seed(static_cast<uint64_t>(r.eval_seed), "eval");
  // drawn only by recover_steps and by sampled actions, from the evaluation's own stream
  Rng recover_rng(derive_seed(static_cast<uint64_t>(r.eval_seed), "eval-recover"));
  Rng action_rng(derive_seed(static_cast<uint64_t>(r.eval_seed), "eval-actions"));
  const int ad = env->spec().act_dim;
  Vec action(ad);
  int successes = 0, flipped = 0;
  long long total_steps = 0;
  double total_dist = 0, total_return = 0;
  PlannerStats planner_total;  // summed over the episodes' high levels
  auto add_stats = [&](const HighLevelController& c) {
    if (const PlannerStats* ps = c.stats()) {
      planner_total.searches += ps->searches;
      planner_total.replans += ps->replans;
      planner_total.limited += ps->limited;
      planner_total.search_seconds += ps->search_seconds;
    }
  };
  for (int ep = 0; ep < episodes; ++ep) {
    // Seed once, then continue the stream: a seeded reset restarts a multi-task protocol's task
    // cycle, so episode i runs task i mod n.
    GoalObs obs = ep == 0 ? env->reset(base, ResetMode::kEval) : env->reset(ResetMode::kEval);
    // every episode from the same planner state, unless adapting (the first one is built above)
    if (ep > 0 && !options.adapt) {
      add_stats(*hl);
      hl = make_controller(high_level);
    }
    hl->reset(obs);
    StepResult res;
    int t = 0;
    bool success = false;
    double dist = 0, path = 0, geodesic = 0;
    if (oracle) {
      const std::array<double, 2> a{obs.achieved_goal[0], obs.achieved_goal[1]},
          g{obs.desired_goal[0], obs.desired_goal[1]};
      const std::array<long long, 4> key{std::llround(2 * a[0]), std::llround(2 * a[1]),
                                         std::llround(2 * g[0]), std::llround(2 * g[1])};
      auto it = geodesic_cache_.find(key);
      if (it == geodesic_cache_.end())
        it = geodesic_cache_.emplace(key, geodesic_length(*oracle, a, g)).first;
      geodesic = it->second;
      if (geodesic > 0) {
        geodesic_sum += geodesic;
        ++geodesic_n;
      }
    }
    EpisodeTrace* trace = nullptr;
    long long searches_seen = 0;
    if (traces) {
      traces->emplace_back();
      trace = &traces->back();
      trace->start = obs.achieved_goal;
      trace->goal = obs.desired_goal;
      if (const PlannerStats* ps = hl->stats()) searches_seen = ps->searches;
    }
    while (true) {
      auto td = Clock::now();
      Subgoal sg = hl->subgoal(obs);
      decision_s += since(td);
      double d2 = 0;
      for (size_t k = 0; k < sg.goal.size() && k < obs.achieved_goal.size(); ++k)
        d2 += (sg.goal[k] - obs.achieved_goal[k]) * (sg.goal[k] - obs.achieved_goal[k]);
      subgoal_sum += std::sqrt(d2);
      if (trace && hl->stats() && hl->stats()->searches != searches_seen) {
        searches_seen = hl->stats()->searches;
        if (const std::vector<int>* plan = hl->plan(); plan && !plan->empty())
          trace->plans.push_back(*plan);
      }
      if (hl->act_at_random()) {
        // the planner's recovery from a stall (planner.recover_steps), from its own stream
        for (auto& a : action) a = recover_rng.uniform(-1.0, 1.0);
      } else if (!r.stochastic ||
                 !agent_->act_sample(obs.observation.data(), sg, action_rng, action.data())) {
        agent_->act(obs.observation.data(), sg, action.data());
      }
      res = env->step(action);
      total_return += res.reward;
      ++t;
      if (!success)
        path += std::hypot(res.obs.achieved_goal[0] - obs.achieved_goal[0],
                           res.obs.achieved_goal.size() > 1
                               ? res.obs.achieved_goal[1] - obs.achieved_goal[1]
                               : 0.0);
      obs = res.obs;
      dist = res.info.distance;
      if (res.info.is_success && !success && geodesic > 0) {
        ratio_sum += path / geodesic;
        ++ratio_n;
      }
      if (res.info.is_success) success = true;
      if (trace) trace->achieved.push_back(obs.achieved_goal);
      if (on_step) on_step(*env, sg, ep, t);
      if (res.terminated || res.truncated) break;
    }
    if (trace) {
      trace->success = success;
      trace->end_observation = obs.observation;
    }
    successes += success;
    flipped += res.info.flipped;
    total_steps += t;
    total_dist += dist;
  }
  r.success_rate = static_cast<double>(successes) / episodes;
  r.flipped_rate = static_cast<double>(flipped) / episodes;
  r.mean_steps = static_cast<double>(total_steps) / episodes;
  r.mean_final_distance = total_dist / episodes;
  r.mean_return = total_return / episodes;
  r.path_ratio = ratio_n ? ratio_sum / ratio_n : 0;
  r.geodesic = geodesic_n ? geodesic_sum / geodesic_n : 0;
  r.decision_ms_per_step = total_steps ? 1e3 * decision_s / total_steps : 0;
  r.subgoal_distance = total_steps ? subgoal_sum / total_steps : 0;
  if (hl->stats()) {
    add_stats(*hl);
    const PlannerStats& ps = planner_total;
    r.replans_per_episode = static_cast<double>(ps.replans) / episodes;
    r.search_ms_per_decision = ps.searches ? 1e3 * ps.search_seconds / ps.searches : 0;
    r.searches = ps.searches;
    r.searches_limited = ps.limited;
  }
  return r;
}

void Trainer::eval_and_log() {
  auto t0 = Clock::now();
  EvalResult r = evaluate(cfg_.high_level, cfg_.train.eval_episodes);
  t_eval_ += since(t0);
  VQStats vs = agent_->vq_stats();
  int used = 0;
  double perp = 0;
  for (size_t g = 0; g < vs.used_codes.size(); ++g) {
    used += vs.used_codes[g];
    perp += vs.perplexity[g] / vs.used_codes.size();
  }
  double roll = roll_episodes_ ? static_cast<double>(roll_successes_) / roll_episodes_ : 0;
  std::vector<double> row = {static_cast<double>(step_),
                             static_cast<double>(episodes_),
                             roll,
                             r.success_rate,
                             r.mean_steps,
                             r.mean_final_distance,
                             r.mean_return,
                             last_update_.critic_loss,
                             last_update_.actor_loss,
                             last_update_.q_mean,
                             last_update_.vq_commit,
                             last_update_.vq_recon,
                             static_cast<double>(used),
                             perp,
                             static_cast<double>(graph_.num_nodes()),
                             static_cast<double>(graph_.num_edges()),
                             static_cast<double>(graph_.connected_components()),
                             r.replans_per_episode,
                             t_total_,
                             t_total_ > 0 ? step_ / t_total_ : 0,
                             t_env_,
                             t_update_,
                             t_plan_,
                             t_graph_,
                             t_eval_};
  const std::vector<double> hl_values = {last_manager_.critic_loss, last_manager_.actor_loss,
                                         last_manager_.adj_loss, last_manager_.correction_kept,
                                         last_manager_.adjacency_loss};
  // the values in the run's column order (its metrics.csv header)
  std::vector<double> out;
  for (const auto& c : metric_columns_) {
    auto b = std::find(kMetricColumns.begin(), kMetricColumns.end(), c);
    if (b != kMetricColumns.end()) {
      out.push_back(row[static_cast<size_t>(b - kMetricColumns.begin())]);
      continue;
    }
    auto h = std::find(kManagerMetricColumns.begin(), kManagerMetricColumns.end(), c);
    if (h != kManagerMetricColumns.end()) {
      out.push_back(hl_values[static_cast<size_t>(h - kManagerMetricColumns.begin())]);
      continue;
    }
    if (c == kFlipMetricColumns[0]) {
      out.push_back(roll_episodes_ ? static_cast<double>(roll_flipped_) / roll_episodes_ : 0);
    } else if (c == kFlipMetricColumns[1]) {
      out.push_back(r.flipped_rate);
    } else if (c == kExploreMetricColumns[0]) {
      out.push_back(roll_steps_ ? static_cast<double>(roll_random_steps_) / roll_steps_ : 0);
    } else {
      throw Error(dir_ + "/metrics.csv: no value for column '" + c + "'");  // header checked
    }
  }
  std::string line;
  for (size_t i = 0; i < out.size(); ++i) line += (i ? "," : "") + fmt(out[i]);
  append_line(dir_ + "/metrics.csv", line);
  if (tb_) tb_->add_scalars(row_scalars(metric_columns_, out), step_, tb_t0_ + t_total_);
  roll_episodes_ = roll_successes_ = roll_steps_ = roll_random_steps_ = roll_flipped_ = 0;

  double rate = t_total_ > 0 ? step_ / t_total_ : 0;
  double eta = rate > 0 ? (cfg_.train.total_steps - step_) / rate : 0;
  std::fprintf(stderr,
               "%s[%s] step %lld/%lld  %.0f steps/s  eval success %.2f  rollout %.2f  graph %d "
               "nodes  ETA %.0fs%s",
               stderr_is_tty() ? "\r\033[K" : "", cfg_.env.c_str(), step_, cfg_.train.total_steps,
               rate, r.success_rate, roll, graph_.num_nodes(), eta, stderr_is_tty() ? "" : "\n");
  std::fflush(stderr);
}

void Trainer::recover(const std::string& what, long long step) {
  const TrainSettings& ts = cfg_.train;
  std::string msg = dir_ + ": step " + std::to_string(step) + ": non-finite " + what;
  append_line(dir_ + "/guard.log", msg);
  const std::string resume = "; fix the cause and `dgrl train --resume " + dir_ + "`";
  if (ts.on_nonfinite == "stop")
    throw RunStopped(msg +
                     "; training stopped (train.on_nonfinite=stop), the last checkpoint is "
                     "intact" +
                     resume + ", or set train.on_nonfinite=rollback");
  if (rollbacks_ >= ts.max_rollbacks)
    throw RunStopped(msg + "; training stopped after " + std::to_string(rollbacks_) +
                     " rollbacks (train.max_rollbacks)" + resume);
  if (!file_exists(dir_ + "/checkpoints/latest"))
    throw RunStopped(msg + "; training stopped: no checkpoint to roll back to yet" + resume);
  const int n = rollbacks_ + 1;
  load_latest();
  rollbacks_ = n;
  // Fresh streams, so the rolled-back run does not replay the exact data that led to the fault.
  explore_rng_ = Rng(derive_seed(cfg_.seed, "explore/rollback" + std::to_string(n)));
  sample_rng_ = Rng(derive_seed(cfg_.seed, "sampling/rollback" + std::to_string(n)));
  truncate_logs();
  std::string note = msg + "; rolled back to the checkpoint at step " + std::to_string(step_) +
                     " (rollback " + std::to_string(n) + " of " + std::to_string(ts.max_rollbacks) +
                     ")";
  append_line(dir_ + "/guard.log", note);
  std::fprintf(stderr, "%sdgrl: %s\n", stderr_is_tty() ? "\n" : "", note.c_str());
}

std::string Trainer::plans_jsonl(const std::vector<EpisodeTrace>& traces) const {
  std::string out;
  for (size_t i = 0; i < traces.size(); ++i) {
    const EpisodeTrace& tr = traces[i];
    nlohmann::json plans = nlohmann::json::array();
    for (const auto& plan : tr.plans) {
      nlohmann::json p = nlohmann::json::array();
      for (int n : plan)
        if (n >= 0 && n < graph_.num_nodes())
          p.push_back(
              {{"node", n}, {"code", graph_.node(n).code}, {"goal", graph_.node(n).mean_goal}});
      plans.push_back(p);
    }
    // where the episode ended and how close it came: a failure's story without a picture
    const Vec& end = tr.achieved.empty() ? tr.start : tr.achieved.back();
    auto to_goal = [&](const Vec& a) {
      double d2 = 0;
      for (size_t k = 0; k < a.size() && k < tr.goal.size(); ++k)
        d2 += (a[k] - tr.goal[k]) * (a[k] - tr.goal[k]);
      return std::sqrt(d2);
    };
    double closest = to_goal(tr.start);
    for (const Vec& a : tr.achieved) closest = std::min(closest, to_goal(a));
    nlohmann::json line = {{"episode", i},
                           {"start", tr.start},
                           {"goal", tr.goal},
                           {"success", tr.success},
                           {"steps", tr.achieved.size()},
                           {"end", end},
                           {"closest_distance", closest},
                           {"end_observation", tr.end_observation},
                           {"plans", plans}};
    out += line.dump() + "\n";
  }
  return out;
}

void Trainer::write_final(const EvalResult& r) {
  write_file_atomic(dir_ + "/final_eval.json", r.to_json() + "\n");
}

RunSummary Trainer::run(long long stop_after_steps) {
  // before any step: it has no replay or optimizer state to go on from
  if (exported_)
    throw Error(dir_ + ": an exported model is not trained on (resume the run it came from)");
  const TrainSettings& ts = cfg_.train;
  const EnvSpec& spec = env_->spec();
  const int ad = spec.act_dim;
  auto hl = make_high_level(cfg_.high_level, graph_, *agent_, cfg_.planner, geometry_.get(),
                            manager_.get(), &explore_rng_);
  const long long started_at = step_;
  if (step_ < ts.total_steps) record_history(step_ == 0 ? "start" : "resume");
  EpisodeRecord ep;
  Vec action(ad);
  Batch batch;
  auto run_t0 = Clock::now();
  double total_at_start = t_total_;
  const bool per_episode = ts.update_schedule == "episode";
  // n low-level updates, in whole updates: the fraction is carried to the next call
  auto update_low = [&](double n) {
    update_credit_ += n;
    while (update_credit_ >= 1.0) {
      replay_->sample(cfg_.low.td3.batch_size, sample_rng_, &batch);
      if (agent_->wants_candidates()) replay_->sample_candidates(sample_rng_, &batch);
      last_update_ = agent_->update(batch, sample_rng_);
      if (!last_update_.nonfinite.empty())
        throw NonFinite{
            last_update_.nonfinite + " in low-level update " + std::to_string(agent_->updates() + 1),
            step_};
      update_credit_ -= 1.0;
    }
  };
  auto update_manager = [&](int n) {
    for (int u = 0; u < n; ++u) {
      const ManagerStats ms = manager_->update(*agent_, sample_rng_);
      if (!ms.nonfinite.empty())
        throw NonFinite{
            ms.nonfinite + " in manager update " + std::to_string(manager_->updates() + 1), step_};
      last_manager_ = ms;
    }
  };

  while (step_ < ts.total_steps) {
    try {
      // one training episode
      GoalObs obs = env_->reset(ResetMode::kTrain);
      hl->reset(obs);
      ep.clear();
      ep.desired = obs.desired_goal;
      ep.obs.insert(ep.obs.end(), obs.observation.begin(), obs.observation.end());
      ep.achieved.insert(ep.achieved.end(), obs.achieved_goal.begin(), obs.achieved_goal.end());
      bool success = false, flipped = false;  // flipped: where the episode ended
      const bool step_goals = cfg_.replay.goal_source == "subgoal";
      Vec step_goal;  // the goal the low level is asked to reach (stored with goal_source=subgoal)
      while (true) {
        step_goal = obs.desired_goal;  // same size every step: no allocation after the first
        if (step_ < ts.warmup_steps) {
          // a learned high level records every step, the random ones included
          if (hl->learns()) step_goal = hl->subgoal(obs).goal;
          for (auto& a : action) a = explore_rng_.uniform(-1.0, 1.0);
        } else {
          auto tp = Clock::now();
          Subgoal sg = hl->subgoal(obs);
          step_goal = sg.goal;
          t_plan_ += since(tp);
          if (hl->act_at_random()) {
            // the planner's explore phase at the edge of the graph (planner.explore_random_steps)
            // or its recovery from a stall (planner.recover_steps); train/random_share counts both
            for (auto& a : action) a = explore_rng_.uniform(-1.0, 1.0);
            ++roll_random_steps_;
          } else {
            // a stochastic learner (SAC, RIS) explores by sampling its own policy; a deterministic
            // one (TD3) with Gaussian noise
            const bool sampled =
                agent_->act_sample(obs.observation.data(), sg, explore_rng_, action.data());
            if (!sampled) agent_->act(obs.observation.data(), sg, action.data());
            if (explore_rng_.uniform() < ts.random_eps) {
              for (auto& a : action) a = explore_rng_.uniform(-1.0, 1.0);
            } else if (!sampled) {
              for (auto& a : action)
                a = std::clamp(a + ts.explore_noise * explore_rng_.normal(), -1.0, 1.0);
            }
          }
        }
        auto te = Clock::now();
        StepResult res = env_->step(action);
        t_env_ += since(te);
        if (ts.fault_nan_step > 0 && step_ + 1 == ts.fault_nan_step && !fault_fired_) {
          fault_fired_ = true;
          res.obs.observation[0] = std::numeric_limits<double>::quiet_NaN();
        }
        check_step_finite(res, step_ + 1);
        ++step_;
        ++roll_steps_;
        const bool episode_end =
            (res.terminated && ts.end_on_success) || res.truncated || step_ >= ts.total_steps;
        hl->observe(action, res.reward, res.obs, res.terminated, episode_end);
        obs = res.obs;
        ep.actions.insert(ep.actions.end(), action.begin(), action.end());
        if (step_goals)
          ep.step_goals.insert(ep.step_goals.end(), step_goal.begin(), step_goal.end());
        ep.obs.insert(ep.obs.end(), obs.observation.begin(), obs.observation.end());
        ep.achieved.insert(ep.achieved.end(), obs.achieved_goal.begin(), obs.achieved_goal.end());
        ++ep.steps;
        success = success || res.info.is_success;
        flipped = res.info.flipped;

        if (!per_episode && step_ >= ts.warmup_steps && replay_->transitions() > 0) {
          auto tu = Clock::now();
          update_low(ts.updates_per_step);
          if (manager_ && step_ % cfg_.hrac.k == 0) update_manager(cfg_.hrac.updates_per_proposal);
          t_update_ += since(tu);
        }
        if (episode_end) break;
      }
      replay_->add(ep);
      if (per_episode && step_ >= ts.warmup_steps) {
        // HRAC's train.py: the controller as many times as the episode had steps, then the
        // manager ceil(steps / k) times
        auto tu = Clock::now();
        update_low(ts.updates_per_step * ep.steps);
        if (manager_)
          update_manager(((ep.steps + cfg_.hrac.k - 1) / cfg_.hrac.k) *
                         cfg_.hrac.updates_per_proposal);
        t_update_ += since(tu);
      }
      ++episodes_;
      ++roll_episodes_;
      roll_successes_ += success;
      roll_flipped_ += flipped;
      t_total_ = total_at_start + since(run_t0);

      // periodic work happens between episodes, so a checkpoint never splits an episode
      if (manager_ && manager_->adjacency_due()) {
        auto ta = Clock::now();
        ManagerStats as = manager_->train_adjacency(sample_rng_);
        if (!as.nonfinite.empty()) throw NonFinite{as.nonfinite, step_};
        last_manager_.adjacency_loss = as.adjacency_loss;
        t_update_ += since(ta);
      }
      if (step_ >= next_graph_) {
        auto tg = Clock::now();
        rebuild_graph();
        // a rebuilt occupancy map replaces the geometry the controller points to
        hl = make_high_level(cfg_.high_level, graph_, *agent_, cfg_.planner, geometry_.get(),
                             manager_.get(), &explore_rng_);
        t_graph_ += since(tg);
        while (next_graph_ <= step_) next_graph_ += ts.graph_interval;
      }
      if (step_ >= next_eval_) {
        eval_and_log();
        while (next_eval_ <= step_) next_eval_ += ts.eval_interval;
      }
      t_total_ = total_at_start + since(run_t0);
      bool stop_now = stop_after_steps > 0 && step_ - started_at >= stop_after_steps;
      if (step_ >= next_ckpt_ || step_ >= ts.total_steps || stop_now) {
        while (next_ckpt_ <= step_) next_ckpt_ += ts.checkpoint_interval;
        checkpoint();
      }
      if (stop_now && step_ < ts.total_steps) {
        RunSummary s;
        s.steps = step_;
        s.wall_seconds = t_total_;
        return s;
      }
    } catch (const NonFinite& nf) {
      recover(nf.what, nf.step);
      hl = make_high_level(cfg_.high_level, graph_, *agent_, cfg_.planner, geometry_.get(),
                           manager_.get(), &explore_rng_);
      total_at_start = t_total_;
      run_t0 = Clock::now();
    }
  }
  if (stderr_is_tty()) std::fprintf(stderr, "\n");
  RunSummary s;
  s.steps = step_;
  std::vector<EpisodeTrace> traces;
  s.final_eval = evaluate(cfg_.high_level, ts.final_eval_episodes, &traces);
  write_file_atomic(dir_ + "/plans.jsonl", plans_jsonl(traces));
  t_total_ = total_at_start + since(run_t0);
  s.wall_seconds = t_total_;
  write_final(s.final_eval);
  return s;
}

}  // namespace dgrl
