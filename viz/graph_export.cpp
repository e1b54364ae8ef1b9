#include "viz/graph_export.h"

#include <charconv>
#include <locale>
#include <sstream>

#include "core/code_tuple.h"
#include "core/xml.h"

namespace dgrl {
namespace {

// Shortest round-trip text; std::to_chars never looks at the locale.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

const char* boolean(bool b) { return b ? "true" : "false"; }

}  // namespace

std::string graph_to_graphml(const GoalGraph& g) {
  std::ostringstream os;
  os.imbue(std::locale::classic());  // integers too: no digit grouping from a global locale
  os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\"\n"
        "    xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
        "    xsi:schemaLocation=\"http://graphml.graphdrawing.org/xmlns "
        "http://graphml.graphdrawing.org/xmlns/1.0/graphml.xsd\">\n";
  struct Key {
    const char* id;
    const char* domain;
    const char* type;
  };
  const Key keys[] = {{"code", "node", "string"},    {"visits", "node", "long"},
                      {"x", "node", "double"},       {"y", "node", "double"},
                      {"count", "edge", "long"},     {"mean_steps", "edge", "double"},
                      {"min_steps", "edge", "int"},  {"cost", "edge", "double"},
                      {"usable", "edge", "boolean"}, {"pruned", "edge", "boolean"}};
  for (const Key& k : keys) {
    os << "  <key id=\"" << k.id << "\" for=\"" << k.domain << "\" attr.name=\"" << k.id
       << "\" attr.type=\"" << k.type << "\"/>\n";
  }
  os << "  <graph id=\"goal_graph\" edgedefault=\"directed\">\n";
  for (int i = 0; i < g.num_nodes(); ++i) {
    const GraphNode& n = g.node(i);
    const double x = n.mean_goal.empty() ? 0.0 : n.mean_goal[0];
    const double y = n.mean_goal.size() < 2 ? 0.0 : n.mean_goal[1];
    os << "    <node id=\"n" << i << "\">"
       << "<data key=\"code\">" << xml_escape(to_string(n.code)) << "</data>"
       << "<data key=\"visits\">" << n.visits << "</data>"
       << "<data key=\"x\">" << num(x) << "</data>"
       << "<data key=\"y\">" << num(y) << "</data></node>\n";
  }
  for (int e = 0; e < g.num_edges(); ++e) {
    const GraphEdge& edge = g.edge(e);
    os << "    <edge id=\"e" << e << "\" source=\"n" << edge.from << "\" target=\"n" << edge.to
       << "\">"
       << "<data key=\"count\">" << edge.count << "</data>"
       << "<data key=\"mean_steps\">" << num(edge.mean_steps) << "</data>"
       << "<data key=\"min_steps\">" << edge.min_steps << "</data>"
       << "<data key=\"cost\">" << num(edge.cost) << "</data>"
       << "<data key=\"usable\">" << boolean(g.usable(e)) << "</data>"
       << "<data key=\"pruned\">" << boolean(edge.pruned) << "</data></edge>\n";
  }
  os << "  </graph>\n</graphml>\n";
  return os.str();
}

}  // namespace dgrl
