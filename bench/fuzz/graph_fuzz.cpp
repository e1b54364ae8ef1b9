// libFuzzer harness: goal-graph JSON. A graph that loads must survive search and round-trip to
// the same JSON.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_main.h"
#include "graph/goal_graph.h"
#include "graph/search.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  dgrl::expect_clean_rejection([&] {
    dgrl::GoalGraph g = dgrl::GoalGraph::from_json(text, "fuzz.json");
    std::string once = g.to_json();
    if (dgrl::GoalGraph::from_json(once, "round trip").to_json() != once) std::abort();
    g.connected_components();
    g.heuristic_scale();
    if (g.num_nodes() > 0) {
      dgrl::dijkstra(g, 0, g.num_nodes() - 1);
      dgrl::astar(g, 0, g.num_nodes() - 1);
    }
  });
  return 0;
}
