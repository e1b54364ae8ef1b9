#pragma once
// Standalone SVG picture of a GoalGraph in goal space, over the walls of the maze it was learned
// in: nodes at their prototypes (first two mean_goal dimensions; y = 0 when goal_dim is 1),
// usable edges as arrows, an optional plan on top. Every node and edge carries a <title>, which
// browsers show on hover, so the picture explains itself without the graph file.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/maze_spec.h"
#include "graph/goal_graph.h"

namespace dgrl {

struct SvgOptions {
  int width = 800;      // px; the height follows from the goal-space aspect ratio (at most width)
  int margin = 24;      // px of blank space around the map (more than max_node_radius, so no node
                        // at the border is cut off)
  int color_group = 0;  // code group whose value colours the nodes (code[group] mod palette)
  double min_node_radius = 3;   // px, for the least visited node
  double max_node_radius = 12;  // px, for the most visited node; radius grows with sqrt(visits)
  double edge_opacity = 0.35;   // 0..1, edges are many and should not hide the nodes
  double edge_width = 1.0;      // px
  // At most this many edges are drawn, the most observed first (ties: lower edge index); 0: all.
  // A graph of many code groups has millions (G = 8 on AntMaze: 1.39M edges made a 298 MB SVG),
  // which no viewer or rsvg-convert opens in useful time, and the frequent ones are the graph's
  // skeleton. The caption says how many were drawn.
  long long max_edges = 50000;
  std::vector<int> plan;  // node indices drawn as a thick polyline on top; empty: none
  // the path the agent actually took (world points), a thin dark polyline under the plan
  std::vector<std::array<double, 2>> trajectory;
  std::optional<std::array<double, 2>> start;  // world point marked with a triangle
  std::optional<std::array<double, 2>> goal;   // world point marked with a star
  MapFeatures features;  // chasms and movable blocks drawn over the floor (GoalEnv::map_features)
  std::string title;     // caption under the map; empty: none
};

// A complete SVG document. The map shows maze->bounds() when a maze is given (so pictures of the
// same maze line up) and its wall_rects() as <rect class="wall">; without a maze, the box around
// the node prototypes and start/goal. World y points up, so it is flipped for SVG. Chasms are
// <rect class="chasm">, movable blocks <rect class="block"> at their start, both with a <title>.
// Elements:
// one <circle class="node"> per node and one <line class="edge"> per usable edge (pruned and
// rarely seen ones are left out, as search ignores them; at most max_edges), each with a <title>;
// the plan as one <polyline class="plan">, the trajectory as <polyline class="trajectory">; a
// legend of the colour group's values and the caption below the map. Numbers are written in the C
// locale. Throws dgrl::Error for a plan index that is not a node, a color_group outside the codes'
// groups, non-finite start/goal, a negative max_edges, or bad sizes.
std::string graph_to_svg(const GoalGraph& g, const MazeSpec* maze = nullptr,
                         const SvgOptions& opt = {});

}  // namespace dgrl
