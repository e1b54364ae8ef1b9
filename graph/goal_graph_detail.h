#pragma once
// What goal_graph.cpp and goal_graph_json.cpp share: the file format's name and version, the edge
// cost names, the edge index key and how user strings appear inside error messages. Private to
// graph/ (not installed, not included elsewhere).
#include <cstdint>
#include <string>

namespace dgrl::graph_detail {

constexpr const char* kFormat = "dgrl-goal-graph";
constexpr int kVersion = 1;
constexpr const char* kEdgeCostChoices = "one of {mean_steps, min_steps, unit, critic}";

// A user-supplied string shown inside an error message: control characters escaped and long
// values cut, so the message stays one readable line whatever the input held.
inline std::string printable(const std::string& s, size_t max_len = 40) {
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

inline long long edge_key(int from, int to) {
  return (static_cast<long long>(from) << 32) | static_cast<long long>(static_cast<uint32_t>(to));
}

}  // namespace dgrl::graph_detail
