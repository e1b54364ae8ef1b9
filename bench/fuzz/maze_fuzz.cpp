// libFuzzer harness: maze files (YAML -> MazeSpec validation). A spec that parses must answer its
// geometry queries without crashing.
#include <cstdint>
#include <string>

#include "core/maze_spec.h"
#include "fuzz_main.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  dgrl::expect_clean_rejection([&] {
    dgrl::MazeSpec m = dgrl::parse_maze(text, "fuzz.yaml");
    m.wall_rects();
    m.free_cells();
    dgrl::Rect b = m.bounds();
    m.point_free(0.5 * (b.x_min + b.x_max), 0.5 * (b.y_min + b.y_max), 0.1);
    m.cell_of(b.x_min, b.y_max);
  });
  return 0;
}
