#include "graph/goal_graph.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/error.h"

namespace dgrl {
namespace {

using json = nlohmann::json;

constexpr const char* kFormat = "dgrl-goal-graph";
constexpr int kVersion = 1;
constexpr const char* kEdgeCostChoices = "one of {mean_steps, min_steps, unit, critic}";

bool known_edge_cost(const std::string& s) {
  return s == "mean_steps" || s == "min_steps" || s == "unit" || s == "critic";
}

// A user-supplied string shown inside an error message: control characters escaped and long
// values cut, so the message stays one readable line whatever the input held.
std::string printable(const std::string& s, size_t max_len = 40) {
  std::string out;
  for (size_t i = 0; i < s.size() && i < max_len; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > max_len) out += "...";
  return out;
}

long long edge_key(int from, int to) {
  return (static_cast<long long>(from) << 32) | static_cast<long long>(static_cast<uint32_t>(to));
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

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

// Revisions are drawn from one process-wide counter, so two graphs never share one by accident
// (a graph loaded into the object a planner points to gets a new one).
std::atomic<unsigned long long> g_revisions{0};

}  // namespace

void GoalGraph::touch() { revision_ = ++g_revisions; }

GoalGraph::GoalGraph(int goal_dim, GraphSettings settings)
    : goal_dim_(goal_dim), settings_(std::move(settings)) {
  touch();
  if (goal_dim_ < 1) {
    throw Error("graph: goal_dim: " + std::to_string(goal_dim_) + " (expected an integer >= 1)");
  }
  if (settings_.window < 1) {
    throw Error("graph.window: " + std::to_string(settings_.window) +
                " (expected an integer >= 1)");
  }
  if (settings_.min_edge_count < 0) {
    throw Error("graph.min_edge_count: " + std::to_string(settings_.min_edge_count) +
                " (expected an integer >= 0)");
  }
  if (!known_edge_cost(settings_.edge_cost)) {
    throw Error("graph.edge_cost: unknown value '" + printable(settings_.edge_cost) +
                "' (expected " + kEdgeCostChoices + ")");
  }
}

void GoalGraph::clear() {
  touch();
  nodes_.clear();
  edges_.clear();
  out_.clear();
  index_.clear();
  edge_index_.clear();
}

void GoalGraph::check_code(const CodeTuple& code, const char* where) const {
  if (code.empty()) throw Error(std::string(where) + ": empty code tuple (expected >= 1 entry)");
  for (int32_t v : code) {
    if (v < 0) {
      throw Error(std::string(where) + ": code " + dgrl::to_string(code) +
                  " has a negative entry (expected entries >= 0)");
    }
  }
  // All codes come from one quantizer, so they share a length; a mismatch means mixed data.
  if (!nodes_.empty() && code.size() != nodes_[0].code.size()) {
    throw Error(std::string(where) + ": code " + dgrl::to_string(code) + " has " +
                std::to_string(code.size()) + " entries (expected " +
                std::to_string(nodes_[0].code.size()) + " like the graph's other codes)");
  }
}

void GoalGraph::check_edge_index(int e, const char* where) const {
  if (e < 0 || e >= num_edges()) {
    throw Error(std::string(where) + ": edge index " + std::to_string(e) + " (expected [0, " +
                std::to_string(num_edges()) + "))");
  }
}

int GoalGraph::intern(const CodeTuple& code) {
  auto it = index_.find(code);
  if (it != index_.end()) return it->second;
  int id = num_nodes();
  GraphNode n;
  n.code = code;
  n.mean_goal.assign(goal_dim_, 0.0);
  nodes_.push_back(std::move(n));
  out_.emplace_back();
  index_.emplace(code, id);
  return id;
}

void GoalGraph::visit(int node, const double* goal) {
  GraphNode& n = nodes_[node];
  ++n.visits;
  // Running mean: exact for the first visit, no sum that could grow without bound.
  double inv = 1.0 / static_cast<double>(n.visits);
  for (int d = 0; d < goal_dim_; ++d) n.mean_goal[d] += (goal[d] - n.mean_goal[d]) * inv;
}

double GoalGraph::base_cost(const GraphEdge& e) const {
  if (settings_.edge_cost == "min_steps") return e.min_steps;
  if (settings_.edge_cost == "unit") return 1.0;
  return e.mean_steps;
}

void GoalGraph::observe_edge(int from, int to, int steps) {
  long long key = edge_key(from, to);
  auto it = edge_index_.find(key);
  int e;
  if (it == edge_index_.end()) {
    e = num_edges();
    GraphEdge edge;
    edge.from = from;
    edge.to = to;
    edges_.push_back(edge);
    out_[from].push_back(e);
    edge_index_.emplace(key, e);
  } else {
    e = it->second;
  }
  GraphEdge& edge = edges_[e];
  ++edge.count;
  if (edge.count == 1) {
    edge.min_steps = steps;
    edge.mean_steps = steps;
  } else {
    edge.min_steps = std::min(edge.min_steps, steps);
    edge.mean_steps += (steps - edge.mean_steps) / static_cast<double>(edge.count);
  }
  if (!edge.cost_overridden) edge.cost = base_cost(edge);
}

void GoalGraph::observe_episode(const std::vector<CodeTuple>& codes, const double* achieved) {
  if (codes.empty()) return;
  const char* where = "GoalGraph::observe_episode";
  if (achieved == nullptr) throw Error(std::string(where) + ": achieved goals are missing");
  // Validate everything first so a bad episode leaves the graph untouched.
  for (const CodeTuple& c : codes) {
    check_code(c, where);
    if (nodes_.empty() && c.size() != codes[0].size()) {
      throw Error(std::string(where) + ": codes of " + std::to_string(codes[0].size()) + " and " +
                  std::to_string(c.size()) + " entries in one episode (expected one length)");
    }
  }
  const size_t steps = codes.size();
  for (size_t i = 0; i < steps * static_cast<size_t>(goal_dim_); ++i) {
    if (!std::isfinite(achieved[i])) {
      throw Error(std::string(where) + ": achieved goal at step " + std::to_string(i / goal_dim_) +
                  " is not finite (expected finite values)");
    }
  }

  touch();
  std::vector<int> ids(steps);
  for (size_t t = 0; t < steps; ++t) {
    ids[t] = intern(codes[t]);
    visit(ids[t], achieved + t * goal_dim_);
  }
  // seen[b] == t marks b as already reached in the window after step t, so only the first
  // occurrence makes an observation and the scan is O(T * window) whatever the window.
  std::vector<long long> seen(nodes_.size(), -1);
  const long long last = static_cast<long long>(steps) - 1;
  for (long long t = 0; t < last; ++t) {
    const int a = ids[t];
    const long long reach = std::min<long long>(settings_.window, last - t);
    for (long long j = 1; j <= reach; ++j) {
      const int b = ids[t + j];
      if (b == a || seen[b] == t) continue;
      seen[b] = t;
      observe_edge(a, b, static_cast<int>(j));
    }
  }
}

int GoalGraph::add_node(const CodeTuple& code, const double* goal) {
  const char* where = "GoalGraph::add_node";
  check_code(code, where);
  if (goal == nullptr) throw Error(std::string(where) + ": goal is missing");
  for (int d = 0; d < goal_dim_; ++d) {
    if (!std::isfinite(goal[d])) {
      throw Error(std::string(where) + ": goal is not finite (expected finite values)");
    }
  }
  touch();
  int id = intern(code);
  visit(id, goal);
  return id;
}

void GoalGraph::add_edge_observation(const CodeTuple& from, const CodeTuple& to, int steps) {
  const char* where = "GoalGraph::add_edge_observation";
  int a = find(from), b = find(to);
  if (a < 0)
    throw Error(std::string(where) + ": unknown code " + dgrl::to_string(from) +
                " (expected a node added before)");
  if (b < 0)
    throw Error(std::string(where) + ": unknown code " + dgrl::to_string(to) +
                " (expected a node added before)");
  if (a == b)
    throw Error(std::string(where) + ": self-transition " + dgrl::to_string(from) +
                " (expected two different codes)");
  if (steps < 1)
    throw Error(std::string(where) + ": steps " + std::to_string(steps) +
                " (expected an integer >= 1)");
  touch();
  observe_edge(a, b, steps);
}

int GoalGraph::find(const CodeTuple& code) const {
  auto it = index_.find(code);
  return it == index_.end() ? -1 : it->second;
}

int GoalGraph::find_edge(int from, int to) const {
  if (from < 0 || from >= num_nodes() || to < 0 || to >= num_nodes()) return -1;
  auto it = edge_index_.find(edge_key(from, to));
  return it == edge_index_.end() ? -1 : it->second;
}

int GoalGraph::nearest_node(const double* goal) const {
  if (nodes_.empty() || goal == nullptr) return -1;
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_nodes(); ++i) {
    double d = 0;
    for (int k = 0; k < goal_dim_; ++k) {
      double diff = nodes_[i].mean_goal[k] - goal[k];
      d += diff * diff;
    }
    if (best < 0 || d < best_d) {
      best = i;
      best_d = d;
    }
  }
  return best;
}

bool GoalGraph::usable(int e) const {
  if (e < 0 || e >= num_edges()) return false;
  const GraphEdge& edge = edges_[e];
  return !edge.pruned && edge.count >= settings_.min_edge_count;
}

void GoalGraph::set_edge_cost(int e, double cost) {
  check_edge_index(e, "GoalGraph::set_edge_cost");
  if (!std::isfinite(cost) || cost < 0) {
    throw Error("GoalGraph::set_edge_cost: cost " + std::to_string(cost) +
                " (expected a finite value >= 0; clamp learned distances before setting them)");
  }
  touch();
  edges_[e].cost = cost;
  edges_[e].cost_overridden = true;
}

void GoalGraph::prune_edge(int e) {
  check_edge_index(e, "GoalGraph::prune_edge");
  touch();
  edges_[e].pruned = true;
}

double GoalGraph::heuristic_scale() const {
  double best = std::numeric_limits<double>::infinity();
  for (int e = 0; e < num_edges(); ++e) {
    if (!usable(e)) continue;
    double d = distance(nodes_[edges_[e].from].mean_goal, nodes_[edges_[e].to].mean_goal);
    if (!(d > 0)) continue;
    best = std::min(best, edges_[e].cost / d);
  }
  if (!std::isfinite(best)) return 0;
  // A hair below the minimum so that rounding in s * d never makes the heuristic overestimate.
  return best * (1 - 1e-12);
}

int GoalGraph::connected_components() const {
  std::vector<int> parent(nodes_.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
    return x;
  };
  int components = num_nodes();
  for (int e = 0; e < num_edges(); ++e) {
    if (!usable(e)) continue;
    int a = root(edges_[e].from), b = root(edges_[e].to);
    if (a != b) {
      parent[a] = b;
      --components;
    }
  }
  return components;
}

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
              {"edge_cost", settings_.edge_cost},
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
    settings.edge_cost = cost_kind.get<std::string>();
    if (!known_edge_cost(settings.edge_cost)) {
      fail(source, "settings.edge_cost", "unknown value '" + printable(settings.edge_cost) + "'",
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
