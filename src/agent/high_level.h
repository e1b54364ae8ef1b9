#pragma once
// High levels: what the low level is asked to reach at each step, and how that choice learns.
//   none:    the episode goal itself (the flat agent);
//   graph:   the next code on a shortest path through the goal graph (planning/graph_planner.h);
//   learned: HRAC's manager (learning/hrac.h), a new relative subgoal every k steps;
//   ris:     RIS's pi_H (learning/ris_agent.h), reported, while the low level chases the goal.
// The trainer and the evaluator drive every kind through one lifecycle, so that neither knows
// which one runs: reset(obs) at an episode's start, subgoal(obs) before each step, observe(step)
// after each training step, update(tick, rng) at the schedule's points, metrics() for the log;
// and the trainer keeps what a high level learned through it too: save/load of its checkpoint
// sections, save_policy for `dgrl export`, restart after a graph rebuild or a rollback, and
// for_evaluation, the same kind over the same learned state for an evaluation.
//
// RIS's pi_H is a term of the low level's own loss: it is trained inside RISAgent::update, by the
// low level's batch and optimizer step, and it never picks what the low level chases (RIS acts
// on the episode goal and uses pi_H's imagined subgoals only for the actor's target). So the ris
// high level is a thin one: the episode goal as the subgoal, pi_H's subgoal for it in
// metrics(), nothing to update or save (the learner's checkpoint section holds pi_H).
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agent/settings.h"
#include "core/checkpoint.h"
#include "core/goal_env.h"
#include "graph/goal_graph.h"
#include "learning/hrac.h"
#include "learning/low_level.h"
#include "learning/ris_agent.h"
#include "planning/graph_planner.h"

namespace dgrl {

// HighLevelKind, its names table and parse_high_level are in agent/settings.h (the config's).

// One training step as the high level sees it: the action taken, the env reward, the next
// observation, whether the task ended (success) and whether this was the episode's last step.
struct HighLevelStep {
  const Vec& action;
  double reward;
  const GoalObs& next;
  bool terminal;
  bool episode_end;
};

// Where in the training loop update() is called (agent/update_schedule.h decides when):
//   kStep: after env step `step` (train.update_schedule=step);
//   kEpisodeEnd: after an episode of `episode_steps` steps went to replay (=episode);
//   kBetweenEpisodes: between episodes, for work on a cadence of its own (adjacency training).
// The high level owns its cadence within these points (HRAC: every hrac.k steps).
struct UpdateTick {
  enum Point { kStep, kEpisodeEnd, kBetweenEpisodes } point = kStep;
  long long step = 0;
  int episode_steps = 0;
};

// What one update() call did. nonfinite names a NaN/Inf loss: the call stopped there and the
// caller throws NonFinite (agent/train_state.h).
struct HighLevelUpdate {
  int updates = 0;         // manager TD3 update calls made (no-ops before hrac.batch_size data)
  bool adjacency = false;  // whether its adjacency network was trained
  ManagerStats stats;      // after the last of them (the adjacency loss alone when only that ran)
  std::string nonfinite;
};

// What a high level is built over: the run's parts, each of which must outlive it.
struct HighLevelParts {
  const EnvSpec* spec = nullptr;
  const GoalGraph* graph = nullptr;
  const LowLevelAgent* agent = nullptr;
  const GoalQuantizer* quantizer = nullptr;  // graph: the codes of the agent's and goal's goals
  const PlannerSettings* planner = nullptr;  // graph: the planner settings (as of now)
  const Geometry* geometry = nullptr;        // graph: checks the planner's edges (may be null)
  const HRACSettings* hrac = nullptr;        // learned: the manager's settings
  uint64_t seed = 0;                         // learned: the run seed its networks derive from
  // training: the exploration stream, which makes a learned high level explore and train;
  // null: an evaluation's high level
  Rng* explore = nullptr;
};

class HighLevel {
 public:
  virtual ~HighLevel() = default;
  virtual HighLevelKind kind() const = 0;
  std::string name() const { return high_level_name(kind()); }
  // new episode
  virtual void reset(const GoalObs& obs) = 0;
  // subgoal for the current observation
  virtual Subgoal subgoal(const GoalObs& obs) = 0;
  // Training only, after every env step. A learned high level records its data here.
  virtual void observe(const HighLevelStep& /*step*/) {}
  // Training only: the high level's own learning at this point of the loop (none by default:
  // the graph is rebuilt by the trainer's graph builder, as it is shared with the evaluator).
  virtual HighLevelUpdate update(const UpdateTick& /*tick*/, Rng& /*rng*/) { return {}; }
  // named values for the logger (Logger::record), as of now
  virtual std::vector<std::pair<std::string, double>> metrics() const { return {}; }
  // true when the high level learns from observe(), so it must see every training step
  // (random warm-up steps included)
  virtual bool learns() const { return false; }
  // planner statistics and the current plan (graph-node indices), when the high level plans
  virtual const PlannerStats* stats() const { return nullptr; }
  virtual const std::vector<int>* plan() const { return nullptr; }

  // What it learned, as checkpoints keep it: its own sections of ck (learned: "manager", the
  // name checkpoints have always used), exact for resume, or the policy alone for `dgrl
  // export`; load() reads them back (a missing one is a one-line error naming path).
  virtual void save(Checkpoint& /*ck*/) const {}
  virtual void save_policy(Checkpoint& /*ck*/) const {}
  virtual void load(const Checkpoint& /*ck*/, const std::string& /*path*/) {}
  // The goal graph was rebuilt or loaded, or the run rolled back: what it derived from the old
  // graph and geometry (a planner's search index, pruned edges, statistics) is dropped and parts
  // (the geometry of now) taken anew, as a high level built afresh would have them; what it
  // learned stays. Called between episodes.
  virtual void restart(const HighLevelParts& /*parts*/) {}
  // The same kind over the same learned state for an evaluation over parts (the planner
  // settings and geometry of now): it never explores, records or trains, and it refers to this
  // one's learned state, so it must not outlive it.
  virtual std::unique_ptr<HighLevel> for_evaluation(const HighLevelParts& parts) const;
};

// the name callers outside agent/ (evaluator, Python module, CLI) were written against
using HighLevelController = HighLevel;

class FlatController : public HighLevel {
 public:
  HighLevelKind kind() const override { return HighLevelKind::kNone; }
  void reset(const GoalObs&) override {}
  Subgoal subgoal(const GoalObs& obs) override;
};

class GraphController : public HighLevel {
 public:
  // graph and quantizer (the codes of the goal and of the agent's achieved goal) must outlive the
  // controller; the graph must not change during an episode
  GraphController(const GoalGraph& graph, const GoalQuantizer& quantizer, PlannerSettings settings,
                  const Geometry* geometry = nullptr);
  HighLevelKind kind() const override { return HighLevelKind::kGraph; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
  std::vector<std::pair<std::string, double>> metrics() const override;
  const PlannerStats* stats() const override { return &planner_->stats(); }
  const std::vector<int>* plan() const override { return &planner_->path(); }
  const GraphPlanner& planner() const { return *planner_; }
  // a new planner over the graph of now, with parts' planner settings and geometry
  void restart(const HighLevelParts& parts) override;

 private:
  const GoalGraph& graph_;
  const GoalQuantizer& quantizer_;
  std::optional<GraphPlanner> planner_;  // always set; optional so that restart() can replace it
};

// HRAC's manager as the high level. Every k steps it proposes a subgoal relative to the achieved
// goal, which the low level chases as the absolute goal ag + g for the next k steps (HIRO's goal
// transition keeps ag + g fixed). With explore (training) the proposals get the manager's
// exploration noise, observe() sends each k-step segment and each episode's trajectory to the
// manager, and update() trains it: hrac.updates_per_proposal TD3 updates every hrac.k steps (or
// ceil(steps / k) proposals' worth at an episode's end) and the adjacency network when it is due.
// Without explore (evaluation) proposals are deterministic and nothing is recorded or trained.
class LearnedController : public HighLevel {
 public:
  // The trainer's: it owns the manager. low: the low level the manager's off-policy correction
  // relabels with.
  LearnedController(std::unique_ptr<HRACManager> manager, const LowLevelAgent& low, Rng* explore);
  // An evaluation's, over another's manager (LearnedController::for_evaluation)
  LearnedController(const HRACManager& manager, const LowLevelAgent& low);
  HighLevelKind kind() const override { return HighLevelKind::kLearned; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
  void observe(const HighLevelStep& step) override;
  HighLevelUpdate update(const UpdateTick& tick, Rng& rng) override;
  std::vector<std::pair<std::string, double>> metrics() const override;
  bool learns() const override { return explore_ != nullptr; }
  // the checkpoint's "manager" section: the manager's networks, targets, optimizers and replay
  void save(Checkpoint& ck) const override;
  void save_policy(Checkpoint& ck) const override;
  void load(const Checkpoint& ck, const std::string& path) override;
  std::unique_ptr<HighLevel> for_evaluation(const HighLevelParts& parts) const override;
  const HRACManager& manager() const { return manager_; }

 private:
  void flush();                                       // hands the open segment to the manager
  void train(int n, Rng& rng, HighLevelUpdate& out);  // n TD3 updates, stopping at a NaN
  std::unique_ptr<HRACManager> owned_;  // the trainer's manager (null in an evaluation's view)
  // Owned, or an evaluation's view of the trainer's: a view never reaches a method that changes
  // the manager, since each is behind explore_, which a view lacks.
  HRACManager& manager_;
  const LowLevelAgent& low_;
  Rng* explore_;
  int t_ = 0;     // steps since the episode's start
  Vec target_;    // absolute subgoal being chased
  Vec last_obs_;  // observation the latest subgoal() saw (the one acted on)
  ManagerSegment seg_;
  std::vector<double> trajectory_;  // achieved goals of the episode (training)
  int trajectory_len_ = 0;
  ManagerStats last_;  // the latest update's, for metrics()
};

// RIS's high level: the low level chases the episode goal, as RIS's does; subgoal() also asks
// pi_H (RISAgent::predict_subgoal) for the subgoal it imagines between the agent and the goal,
// which metrics() reports. pi_H learns inside the low level's update, so there is nothing to
// update, save or load here.
class RISHighLevel : public HighLevel {
 public:
  // low must be a RISAgent with low.algo=ris (else a one-line dgrl::Error)
  explicit RISHighLevel(const LowLevelAgent& low);
  HighLevelKind kind() const override { return HighLevelKind::kRIS; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
  // ris/subgoal: pi_H's latest subgoal's distance from the achieved goal, and its mean over the
  // episode's steps so far
  std::vector<std::pair<std::string, double>> metrics() const override;
  // pi_H's subgoal for the latest subgoal() (world units)
  const Vec& imagined() const { return imagined_; }

 private:
  const RISAgent& ris_;
  Vec imagined_;
  double last_distance_ = 0, sum_distance_ = 0;
  long long steps_ = 0;
};

// The registry: the high level of `kind` over parts, owning its learned state (learned: a new
// HRAC manager from parts.hrac and parts.seed); parts.explore makes it train. ris needs a RIS
// low level. dgrl::Error (one line) for parts a kind lacks.
std::unique_ptr<HighLevel> make_high_level(HighLevelKind kind, const HighLevelParts& parts);
// The high level `kind` for an evaluation of a run whose trainer holds `trained` (may be null):
// trained's own kind over its learned state (for_evaluation), a kind that learns nothing
// (graph, none, ris) built over parts, and learned without a trained manager a one-line error.
std::unique_ptr<HighLevel> make_evaluation_high_level(HighLevelKind kind,
                                                      const HighLevelParts& parts,
                                                      const HighLevel* trained);

}  // namespace dgrl
