#pragma once
// GoalGraph: the finite directed graph induced by the quantizer on replay data.
//   nodes: code tuples seen in replay, with a visit count and the mean achieved goal (the node's
//          goal-space prototype);
//   edges: a -> b when, within one episode, the agent's code was a at step t and b != a at some
//          step t + j with 1 <= j <= window (only the first time b appears in that window counts);
//          an edge keeps its count and its min and mean step gap j.
// Edge cost (what search minimises) is chosen by GraphSettings::edge_cost (graph.edge_cost):
//   mean_steps: the mean observed gap (default; robust to one lucky transition),
//   min_steps:  the smallest observed gap,
//   unit:       1 per edge (hop count),
//   critic:     SoRB's learned distance: the trainer replaces each edge's cost, after every
//               rebuild, by the low-level critic's steps-to-go estimate from a stored
//               observation of the source node to the target node's prototype
//               (LowLevelAgent::distance_batch); mean_steps until then.
// set_edge_cost() lets a caller replace a cost, e.g. by a learned distance (SoRB-style -V).
// The graph is built from plain records (code tuples, doubles), never tensors.
#include <string>
#include <unordered_map>
#include <vector>

#include "core/code_tuple.h"
#include "core/enum_names.h"

namespace dgrl {

enum class EdgeCost { kMeanSteps, kMinSteps, kUnit, kCritic };
// the names table of graph.edge_cost (also the word the graph's JSON keeps)
inline const EnumNames<EdgeCost>& edge_cost_names() {
  static const EnumNames<EdgeCost> names = {{EdgeCost::kMeanSteps, "mean_steps", "mean steps"},
                                            {EdgeCost::kMinSteps, "min_steps", "min steps"},
                                            {EdgeCost::kUnit, "unit", "unit"},
                                            {EdgeCost::kCritic, "critic", "critic (SoRB)"}};
  return names;
}

struct GraphSettings {
  int window = 5;                             // k: max step gap that makes an edge
  EdgeCost edge_cost = EdgeCost::kMeanSteps;  // mean_steps | min_steps | unit | critic
  int min_edge_count = 1;                     // edges seen fewer times are ignored by search
};

struct GraphNode {
  CodeTuple code;
  long long visits = 0;           // achieved goals that mapped to this code
  std::vector<double> mean_goal;  // goal_dim, running mean of those achieved goals
};

struct GraphEdge {
  int from = -1, to = -1;
  long long count = 0;           // observations of this transition
  int min_steps = 0;             // smallest step gap seen
  double mean_steps = 0;         // mean step gap
  double cost = 0;               // search cost (see edge_cost)
  bool pruned = false;           // pruned edges are kept for statistics but ignored by search
  bool cost_overridden = false;  // set_edge_cost() was called: observations keep `cost` as is
};

class GoalGraph {
 public:
  // Throws dgrl::Error for goal_dim < 1, window < 1, min_edge_count < 0 or an unknown edge_cost.
  explicit GoalGraph(int goal_dim = 2, GraphSettings settings = {});

  // One episode: codes[t] is the code of the achieved goal at step t (t = 0..T), achieved is
  // (T + 1) x goal_dim row-major. Every code must be non-empty with non-negative entries and the
  // same length as the codes already in the graph, and every achieved value finite; otherwise
  // throws dgrl::Error and leaves the graph unchanged. An empty episode is a no-op.
  void observe_episode(const std::vector<CodeTuple>& codes, const double* achieved);
  // Removes every node and edge; keeps goal_dim and settings.
  void clear();
  // Records one visit of `code` at `goal` (goal_dim values), exactly as a one-step episode would,
  // and returns the node's index. For tests and for importing graphs built elsewhere.
  int add_node(const CodeTuple& code, const double* goal);
  // Records one observation of the transition from -> to with step gap `steps` (>= 1; not checked
  // against window). Both codes must already be nodes and must differ; throws dgrl::Error if not.
  void add_edge_observation(const CodeTuple& from, const CodeTuple& to, int steps);

  int goal_dim() const { return goal_dim_; }
  const GraphSettings& settings() const { return settings_; }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int num_edges() const { return static_cast<int>(edges_.size()); }
  const GraphNode& node(int i) const { return nodes_[i]; }
  const GraphEdge& edge(int e) const { return edges_[e]; }
  const std::vector<GraphNode>& nodes() const { return nodes_; }
  const std::vector<GraphEdge>& edges() const { return edges_; }
  // edge indices leaving node i
  const std::vector<int>& out_edges(int i) const { return out_[i]; }
  // node index of a code tuple, or -1
  int find(const CodeTuple& code) const;
  // edge index of a -> b, or -1
  int find_edge(int from, int to) const;
  // node whose prototype (mean goal) is nearest to goal (goal_dim values), or -1 if empty
  int nearest_node(const double* goal) const;
  // true if search may use edge e (not pruned, seen at least min_edge_count times)
  bool usable(int e) const;

  // Replaces edge e's cost (finite, >= 0: search needs non-negative costs; throws dgrl::Error
  // otherwise). Later observations of the edge update its statistics but keep this cost.
  void set_edge_cost(int e, double cost);
  // Marks edge e pruned: search ignores it from now on (e.g. after a failed traversal).
  void prune_edge(int e);
  // Scale s such that s * ||mean_goal(a) - mean_goal(b)|| <= cost(a -> b) for every usable edge,
  // so s times the Euclidean distance to the goal is an admissible A* heuristic. Zero-length
  // edges are skipped; 0 when no usable edge has positive length (A* then equals Dijkstra). O(E).
  double heuristic_scale() const;
  // Weakly connected components over usable edges; an isolated node is its own component.
  int connected_components() const;
  // Changes with every change to the graph (and differs between graphs that were built apart),
  // so that a structure derived from it (SearchIndex) can tell whether it is still current. A
  // copy shares its source's revision until either changes.
  unsigned long long revision() const { return revision_; }

  // JSON text with settings, nodes and edges; load checks the format and throws dgrl::Error
  // naming `source` and the field on bad input.
  std::string to_json() const;
  static GoalGraph from_json(const std::string& text, const std::string& source);

 private:
  int goal_dim_;
  GraphSettings settings_;
  std::vector<GraphNode> nodes_;
  std::vector<GraphEdge> edges_;
  std::vector<std::vector<int>> out_;
  std::unordered_map<CodeTuple, int, CodeTupleHash> index_;
  std::unordered_map<long long, int> edge_index_;  // key from * 2^32 + to
  unsigned long long revision_ = 0;

  void touch();  // a fresh revision, before a change

  int intern(const CodeTuple& code);
  double base_cost(const GraphEdge& e) const;
  void visit(int node, const double* goal);
  void observe_edge(int from, int to, int steps);
  void check_code(const CodeTuple& code, const char* where) const;
  void check_edge_index(int e, const char* where) const;
};

}  // namespace dgrl
