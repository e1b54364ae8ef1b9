#include "viz/graph_dot.h"

#include <locale>
#include <sstream>

#include "core/code_tuple.h"

namespace dgrl {
namespace {

// A DOT double-quoted string: only '"' and '\' need escaping; newlines become spaces so every
// statement stays on its own line.
std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Short, locale-independent number text ("2.5", "1e+06").
std::string num(double v) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

std::string graph_to_dot(const GoalGraph& g) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << "digraph goal_graph {\n";
  os << "  node [shape=circle];\n";
  for (int i = 0; i < g.num_nodes(); ++i) {
    const GraphNode& n = g.node(i);
    const double x = n.mean_goal.empty() ? 0.0 : n.mean_goal[0];
    const double y = n.mean_goal.size() < 2 ? 0.0 : n.mean_goal[1];
    os << "  n" << i << " [label=" << quote(to_string(n.code))
       << ", pos=" << quote(num(x) + "," + num(y) + "!") << ", visits=" << n.visits << "];\n";
  }
  for (int e = 0; e < g.num_edges(); ++e) {
    if (!g.usable(e)) continue;
    const GraphEdge& edge = g.edge(e);
    os << "  n" << edge.from << " -> n" << edge.to << " [label=" << quote(num(edge.cost)) << "];\n";
  }
  os << "}\n";
  return os.str();
}

}  // namespace dgrl
