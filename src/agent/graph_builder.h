#pragma once
// The goal graph a run plans over, and what is learned beside it from the same replay: the
// codes of every achieved goal, the graph's nodes and observed edges, SoRB edge costs from the
// critic (graph.edge_cost=critic), the occupancy map (planner.geometry=octomap) and the geometry
// the planner checks edges with.
#include <memory>
#include <string>
#include <vector>

#include "agent/settings.h"
#include "core/checkpoint.h"
#include "core/goal_env.h"
#include "graph/goal_graph.h"
#include "learning/goal_quantizer.h"
#include "learning/low_level.h"
#include "learning/replay_buffer.h"
#include "planning/geometry.h"

namespace dgrl {

class GraphBuilder {
 public:
  // cfg is the run's (its planner settings may change for an evaluation), env the run's env
  // (its maze and goal bounds) and quantizer the run's (the codes of the graph's nodes); all
  // must outlive the builder.
  GraphBuilder(const RunConfig& cfg, const GoalEnv& env, const GoalQuantizer& quantizer);

  const GoalGraph& graph() const { return graph_; }
  const Geometry* geometry() const { return geometry_.get(); }
  const OccupancyGrid& occupancy() const { return occupancy_; }

  // The graph from every achieved goal in replay with the quantizer's current codes, its edge
  // costs and the occupancy map (rebuilt from the same replay).
  // agent: the low level whose critic gives graph.edge_cost=critic's costs
  void rebuild(const ReplayBuffer& replay, const LowLevelAgent& agent);
  // the occupancy map from every achieved goal in replay (a checkpoint that kept none)
  void occupancy_from_replay(const ReplayBuffer& replay);
  // the geometry from planner.geometry (and the occupancy map)
  void refresh_geometry();

  // The checkpoint's "graph" and "occupancy" sections
  void save(Checkpoint& ck) const;
  // ... read back (and dropped from ck); a checkpoint from before the occupancy map was kept gets
  // one learned from `replay` (null: an exported model, which has none)
  void load(Checkpoint& ck, const std::string& path, const ReplayBuffer* replay);
  // Evaluation-time planner.KEY=VALUE settings applied to cfg (the run's config, the one this
  // builder reads): anything else is a one-line dgrl::Error naming the setting, and a refused
  // change leaves cfg as it was. A geometry=octomap asked for by a run trained without it is
  // learned from `replay` (null: an exported model, refused then, naming run_dir). Returns the
  // overrides that changed nothing.
  std::vector<std::string> override_planner(RunConfig& cfg,
                                            const std::vector<std::string>& overrides,
                                            const ReplayBuffer* replay, const std::string& run_dir);

 private:
  void set_occupancy(const std::vector<double>& visited);  // goal_dim values per point
  OccupancySettings occupancy_settings() const;

  const RunConfig& cfg_;
  const GoalEnv& env_;
  const GoalQuantizer& quantizer_;
  GoalGraph graph_;
  std::unique_ptr<Geometry> geometry_;  // planner.geometry (null for none)
  OccupancyGrid occupancy_;             // geometry=octomap: the cells replay freed (nx 0: none)
};

}  // namespace dgrl
