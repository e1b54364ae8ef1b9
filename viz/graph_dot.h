#pragma once
// Graphviz DOT view of a GoalGraph, for neato (pos "x,y!" pins a node): each node sits at its
// prototype (mean achieved goal), so the picture overlays the maze it was learned in.
#include <string>

#include "graph/goal_graph.h"

namespace dgrl {

// A `digraph` with one line per node (label = code tuple text, pos = "x,y!" from the first two
// mean_goal dimensions, y = 0 when goal_dim is 1, and a `visits` attribute) and one line per
// usable edge (label = cost). Pruned and rarely seen edges are left out, as search ignores them.
// Numbers are written in the C locale whatever the process locale is.
std::string graph_to_dot(const GoalGraph& g);

}  // namespace dgrl
