#pragma once
// GraphML view of a GoalGraph, for Gephi, yEd, networkx (read_graphml) and the like.
#include <string>

#include "graph/goal_graph.h"

namespace dgrl {

// A GraphML document (xmlns http://graphml.graphdrawing.org/xmlns) with one directed <graph>:
//   node n<i> for every node i, with data code (string, code tuple text "3-17-0"), visits (long)
//     and x, y (double: the first two mean_goal dimensions; y = 0 when goal_dim is 1);
//   edge e<k> for EVERY edge k, from n<from> to n<to>, with data count (long), mean_steps
//     (double), min_steps (int), cost (double), usable (boolean: search may use it) and pruned
//     (boolean).
// Unlike graph_to_dot, which draws only usable edges, pruned and rarely seen edges are included
// (usable = false), so the element counts equal num_nodes() and num_edges() (what
// `dgrl graph stats` prints); filter on usable to see what search sees. Ids follow the graph's
// indices. Numbers are written in the C locale, as the shortest text that reads back exactly.
std::string graph_to_graphml(const GoalGraph& g);

}  // namespace dgrl
