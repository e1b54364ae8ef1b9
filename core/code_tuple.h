#pragma once
// A discrete goal: one code index per quantizer group, G entries, each in [0, L).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dgrl {

using CodeTuple = std::vector<int32_t>;

struct CodeTupleHash {
  size_t operator()(const CodeTuple& c) const {
    uint64_t h = 1469598103934665603ull;
    for (int32_t v : c) h = (h ^ static_cast<uint32_t>(v)) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};

// "3-17-0" style text form, used in logs, graph files and SVG titles.
inline std::string to_string(const CodeTuple& c) {
  std::string s;
  for (size_t i = 0; i < c.size(); ++i) s += (i ? "-" : "") + std::to_string(c[i]);
  return s;
}

}  // namespace dgrl
