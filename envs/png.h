#pragma once
// PNG files of RGB frames (libpng).
#include <cstdint>
#include <string>
#include <vector>

namespace dgrl {

// 8-bit RGB PNG through libpng; throws dgrl::Error naming the path on failure.
void write_png(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height);
// Reads any PNG as 8-bit RGB (rows top-down); throws dgrl::Error naming the path on failure.
std::vector<uint8_t> read_png(const std::string& path, int* width, int* height);

}  // namespace dgrl
