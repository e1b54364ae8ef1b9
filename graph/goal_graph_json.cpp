// GoalGraph's JSON file: to_json and from_json, whose errors name the source, the field and
// what was expected (goal_graph.h documents the format).
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "graph/goal_graph.h"
#include "graph/goal_graph_detail.h"

namespace dgrl {
namespace {

using json = nlohmann::json;
using graph_detail::edge_key;
using graph_detail::kEdgeCostChoices;
using graph_detail::kFormat;
using graph_detail::kVersion;
using graph_detail::printable;

// ---- from_json helpers: each names the source and the field, and says what was expected. ----

[[noreturn]] void fail(const std::string& source, const std::string& field,
                       const std::string& problem, const std::string& expected) {
  throw Error(source + ": " + field + ": " + problem + " (expected " + expected + ")");
}

std::string describe(const json& v) { return std::string("is ") + v.type_name(); }

const json& member(const json& obj, const char* key, const std::string& source,
                   const std::string& path, const std::string& expected) {
  auto it = obj.find(key);
  std::string field = path.empty() ? key : path + "." + key;
  if (it == obj.end()) fail(source, field, "missing", expected);
  return *it;
}

long long get_int(const json& v, const std::string& source, const std::string& field, long long lo,
                  long long hi) {
  std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v.is_number_integer()) fail(source, field, describe(v), expected);
  long long x;
  if (v.is_number_unsigned()) {
    uint64_t u = v.get<uint64_t>();
    if (u > static_cast<uint64_t>(hi)) fail(source, field, "is " + std::to_string(u), expected);
    x = static_cast<long long>(u);
  } else {
    x = v.get<int64_t>();
  }
  if (x < lo || x > hi) fail(source, field, "is " + std::to_string(x), expected);
  return x;
}

double get_double(const json& v, const std::string& source, const std::string& field, double lo,
                  const std::string& expected) {
  if (!v.is_number()) fail(source, field, describe(v), expected);
  double x = v.get<double>();
  // Overflowing literals such as 1e999 parse to infinity.
  if (!std::isfinite(x)) fail(source, field, "is not finite", expected);
  if (x < lo) fail(source, field, "is " + json(x).dump(), expected);
  return x;
}

bool get_bool(const json& v, const std::string& source, const std::string& field) {
  if (!v.is_boolean()) fail(source, field, describe(v), "true or false");
  return v.get<bool>();
}

const json& get_array(const json& v, const std::string& source, const std::string& field,
                      const std::string& expected) {
  if (!v.is_array()) fail(source, field, describe(v), expected);
  return v;
}

const json& get_object(const json& v, const std::string& source, const std::string& field,
                       const std::string& expected) {
  if (!v.is_object()) fail(source, field, describe(v), expected);
  return v;
}

// An element of the file's "edges" array, read while parsing: every field but the node indices is
// checked here; from and to are kept as read and checked once the nodes (written after the edges)
// are known.
struct PendingEdge {
  json from, to;
  GraphEdge edge;
};

PendingEdge read_edge(const json& je, const std::string& source, const std::string& path) {
  constexpr long long kIntMax = std::numeric_limits<int>::max();
  constexpr long long kLongMax = std::numeric_limits<long long>::max();
  get_object(je, source, path,
             "an object with from, to, count, min_steps, mean_steps, cost, pruned");
  PendingEdge p;
  const std::string node_range = "a node index";
  p.from = member(je, "from", source, path, node_range);
  p.to = member(je, "to", source, path, node_range);
  GraphEdge& e = p.edge;
  e.count = get_int(member(je, "count", source, path, "an integer >= 1"), source, path + ".count",
                    1, kLongMax);
  e.min_steps = static_cast<int>(get_int(member(je, "min_steps", source, path, "an integer >= 1"),
                                         source, path + ".min_steps", 1, kIntMax));
  // The mean of gaps >= min_steps; the slack absorbs rounding in the running mean.
  const double mean_lo = e.min_steps * (1 - 1e-9);
  e.mean_steps = get_double(member(je, "mean_steps", source, path, "a number"), source,
                            path + ".mean_steps", mean_lo, "a finite number >= min_steps");
  e.cost = get_double(member(je, "cost", source, path, "a number"), source, path + ".cost", 0,
                      "a finite number >= 0");
  e.pruned =
      get_bool(member(je, "pruned", source, path, "true or false"), source, path + ".pruned");
  auto over = je.find("cost_overridden");  // optional: files written by hand may omit it
  if (over != je.end()) e.cost_overridden = get_bool(*over, source, path + ".cost_overridden");
  return p;
}

}  // namespace

std::string GoalGraph::to_json() const {
  // Written element by element rather than as one document: a DOM holds roughly 1 KB per edge
  // (an 8-key object), and a graph of many code groups has millions of edges (G = 8 on AntMaze:
  // 1.39M), all of it at every checkpoint. The text is byte for byte what dumping the whole
  // document compactly gives (keys in the same sorted order; checked on that graph), and doubles
  // carry enough digits to read back bit-identical.
  std::string out = "{\"edges\":[";
  out.reserve(static_cast<size_t>(edges_.size()) * 130 + static_cast<size_t>(nodes_.size()) * 80);
  for (size_t e = 0; e < edges_.size(); ++e) {
    const GraphEdge& ed = edges_[e];
    if (e > 0) out += ',';
    out += json{{"from", ed.from},
                {"to", ed.to},
                {"count", ed.count},
                {"min_steps", ed.min_steps},
                {"mean_steps", ed.mean_steps},
                {"cost", ed.cost},
                {"pruned", ed.pruned},
                {"cost_overridden", ed.cost_overridden}}
               .dump();
  }
  out += "],\"format\":" + json(kFormat).dump() + ",\"goal_dim\":" + std::to_string(goal_dim_) +
         ",\"nodes\":[";
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const GraphNode& n = nodes_[i];
    if (i > 0) out += ',';
    out += json{{"code", n.code}, {"visits", n.visits}, {"mean_goal", n.mean_goal}}.dump();
  }
  out += "],\"settings\":" +
         json{{"window", settings_.window},
              {"edge_cost", enum_name(edge_cost_names(), settings_.edge_cost)},
              {"min_edge_count", settings_.min_edge_count}}
             .dump() +
         ",\"version\":" + std::to_string(kVersion) + "}\n";
  return out;
}

GoalGraph GoalGraph::from_json(const std::string& text, const std::string& source) {
  constexpr long long kIntMax = std::numeric_limits<int>::max();
  constexpr long long kLongMax = std::numeric_limits<long long>::max();
  // The top-level "edges" array is read element by element while parsing, each element checked
  // and dropped from the document at once: a whole-file DOM holds ~1 KB per edge, and graphs of
  // many code groups have millions of edges (G = 8 on AntMaze: 1.39M; opening that run took 2.7 GB
  // with the graph parsed as one document). The rest of the file (nodes, settings) is small.
  std::vector<PendingEdge> pending;
  std::string top_key;    // the last key seen at the top level
  bool in_edges = false;  // inside the top-level "edges" array
  size_t edge_count = 0;  // elements of that array seen so far
  auto on_event = [&](int depth, json::parse_event_t event, json& parsed) {
    using E = json::parse_event_t;
    if (depth == 1) {
      if (event == E::key) top_key = parsed.get<std::string>();
      if (event == E::array_start && top_key == "edges") {
        in_edges = true;
        pending.clear();  // a repeated key: the last value counts, as in a parsed document
        edge_count = 0;
      }
      if (event == E::array_end) in_edges = false;
      return true;
    }
    if (!in_edges || depth != 2) return true;
    // one whole element: an object, or a value or array where an object belongs
    if (event == E::object_end || event == E::value || event == E::array_end) {
      pending.push_back(read_edge(parsed, source, "edges[" + std::to_string(edge_count++) + "]"));
      return false;
    }
    return true;
  };
  json root;
  try {
    root = json::parse(text, on_event);
  } catch (const json::parse_error& e) {
    // nlohmann's message carries line and column; drop its "[json.exception...] " tag.
    std::string what = e.what();
    size_t tag = what.find("] ");
    if (tag != std::string::npos) what = what.substr(tag + 2);
    std::string clean;
    for (char c : what) clean += (c == '\n' || c == '\r') ? ' ' : c;
    throw Error(source + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + clean +
                " (expected a " + kFormat + " JSON file)");
  } catch (const json::exception& e) {
    // e.g. out_of_range.406 for a number literal too large for a double.
    throw Error(source + ": invalid JSON: " + printable(e.what(), 200) + " (expected a " + kFormat +
                " JSON file)");
  }

  try {
    get_object(root, source, "(top level)", std::string("a ") + kFormat + " JSON object");
    const json& format = member(root, "format", source, "", std::string("\"") + kFormat + "\"");
    if (!format.is_string() || format.get<std::string>() != kFormat) {
      std::string got = format.is_string() ? "is '" + printable(format.get<std::string>()) + "'"
                                           : describe(format);
      fail(source, "format", got, std::string("\"") + kFormat + "\"");
    }
    const json& version = member(root, "version", source, "", "1");
    if (!version.is_number_integer() || version.get<int64_t>() != kVersion ||
        (version.is_number_unsigned() && version.get<uint64_t>() != kVersion)) {
      std::string got = version.is_number() ? "is " + version.dump() : describe(version);
      fail(
          source, "version", got,
          std::to_string(kVersion) + ": this build reads only version " + std::to_string(kVersion));
    }
    const int goal_dim = static_cast<int>(get_int(
        member(root, "goal_dim", source, "", "an integer >= 1"), source, "goal_dim", 1, kIntMax));

    GraphSettings settings;
    const json& js = get_object(member(root, "settings", source, "", "an object"), source,
                                "settings", "an object with window, edge_cost, min_edge_count");
    settings.window =
        static_cast<int>(get_int(member(js, "window", source, "settings", "an integer >= 1"),
                                 source, "settings.window", 1, kIntMax));
    const json& cost_kind = member(js, "edge_cost", source, "settings", kEdgeCostChoices);
    if (!cost_kind.is_string())
      fail(source, "settings.edge_cost", describe(cost_kind), kEdgeCostChoices);
    const std::string cost_word = cost_kind.get<std::string>();
    if (!find_enum(edge_cost_names(), cost_word, &settings.edge_cost)) {
      fail(source, "settings.edge_cost", "unknown value '" + printable(cost_word) + "'",
           kEdgeCostChoices);
    }
    settings.min_edge_count = static_cast<int>(
        get_int(member(js, "min_edge_count", source, "settings", "an integer >= 0"), source,
                "settings.min_edge_count", 0, kIntMax));

    GoalGraph g(goal_dim, settings);

    const json& nodes = get_array(member(root, "nodes", source, "", "an array"), source, "nodes",
                                  "an array of nodes");
    for (size_t i = 0; i < nodes.size(); ++i) {
      const std::string path = "nodes[" + std::to_string(i) + "]";
      const json& jn = get_object(nodes[i], source, path, "an object with code, visits, mean_goal");
      GraphNode n;
      const json& code = get_array(member(jn, "code", source, path, "an array of integers"), source,
                                   path + ".code", "an array of integers >= 0");
      if (code.empty()) fail(source, path + ".code", "is empty", "at least one entry");
      for (size_t k = 0; k < code.size(); ++k) {
        n.code.push_back(
            static_cast<int32_t>(get_int(code[k], source, path + ".code[" + std::to_string(k) + "]",
                                         0, std::numeric_limits<int32_t>::max())));
      }
      if (i > 0 && n.code.size() != g.nodes_[0].code.size()) {
        fail(source, path + ".code", "has " + std::to_string(n.code.size()) + " entries",
             std::to_string(g.nodes_[0].code.size()) + " like nodes[0].code");
      }
      if (g.index_.count(n.code)) {
        fail(source, path + ".code",
             "repeats code " + dgrl::to_string(n.code) + " of nodes[" +
                 std::to_string(g.index_.at(n.code)) + "]",
             "each code once");
      }
      n.visits = get_int(member(jn, "visits", source, path, "an integer >= 1"), source,
                         path + ".visits", 1, kLongMax);
      const std::string dims = std::to_string(goal_dim) + " finite numbers (goal_dim)";
      const json& mean = get_array(member(jn, "mean_goal", source, path, "an array"), source,
                                   path + ".mean_goal", "an array of " + dims);
      if (mean.size() != static_cast<size_t>(goal_dim)) {
        fail(source, path + ".mean_goal", "has " + std::to_string(mean.size()) + " entries", dims);
      }
      for (size_t k = 0; k < mean.size(); ++k) {
        n.mean_goal.push_back(
            get_double(mean[k], source, path + ".mean_goal[" + std::to_string(k) + "]",
                       -std::numeric_limits<double>::infinity(), "a finite number"));
      }
      g.index_.emplace(n.code, static_cast<int>(i));
      g.nodes_.push_back(std::move(n));
      g.out_.emplace_back();
    }

    get_array(member(root, "edges", source, "", "an array"), source, "edges", "an array of edges");
    const long long n_nodes = g.num_nodes();
    g.edges_.reserve(pending.size());
    for (size_t i = 0; i < pending.size(); ++i) {
      const std::string path = "edges[" + std::to_string(i) + "]";
      GraphEdge e = pending[i].edge;
      if (n_nodes == 0) fail(source, path, "refers to a node but there are no nodes", "no edges");
      e.from = static_cast<int>(get_int(pending[i].from, source, path + ".from", 0, n_nodes - 1));
      e.to = static_cast<int>(get_int(pending[i].to, source, path + ".to", 0, n_nodes - 1));
      if (e.from == e.to) fail(source, path, "is a self-loop", "from != to");
      if (g.edge_index_.count(edge_key(e.from, e.to))) {
        fail(source, path,
             "repeats the edge " + std::to_string(e.from) + " -> " + std::to_string(e.to),
             "each edge once");
      }
      const int id = g.num_edges();
      g.edge_index_.emplace(edge_key(e.from, e.to), id);
      g.out_[e.from].push_back(id);
      g.edges_.push_back(e);
    }
    g.touch();
    return g;
  } catch (const json::exception& e) {
    // Backstop: every access above is type-checked first, but a library error must still come
    // out as a dgrl::Error and never as a crash.
    throw Error(source + ": malformed graph file: " + printable(e.what(), 200) + " (expected a " +
                kFormat + " JSON file)");
  }
}

}  // namespace dgrl
