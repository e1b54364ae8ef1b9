#include "envs/png.h"

#include <png.h>

#include <cstring>

#include "core/error.h"
#include "core/fs.h"
#include "envs/frame_checks.h"

namespace dgrl {

// PNG (libpng's simplified API: no setjmp)

void write_png(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height) {
  check_frame_size(path, width, height);
  if (rgb.size() != static_cast<size_t>(width) * height * 3) {
    throw Error(path + ": write_png got " + std::to_string(rgb.size()) + " bytes for a " +
                std::to_string(width) + "x" + std::to_string(height) + " RGB image (expected " +
                std::to_string(static_cast<size_t>(width) * height * 3) + ")");
  }
  png_image img;
  std::memset(&img, 0, sizeof(img));
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(width);
  img.height = static_cast<png_uint_32>(height);
  img.format = PNG_FORMAT_RGB;
  // encoded in memory first, then written atomically: an interrupted write leaves no cut PNG
  png_alloc_size_t bytes = 0;
  std::string buf;
  bool ok = png_image_write_to_memory(&img, nullptr, &bytes, 0, rgb.data(), width * 3, nullptr);
  if (ok) {
    buf.resize(bytes);
    ok = png_image_write_to_memory(&img, buf.data(), &bytes, 0, rgb.data(), width * 3, nullptr);
    buf.resize(bytes);
  }
  if (!ok) {
    const std::string msg = img.message;
    png_image_free(&img);
    throw Error(path + ": cannot encode the PNG (" + msg + ")");
  }
  write_file_atomic(path, buf);
}

std::vector<uint8_t> read_png(const std::string& path, int* width, int* height) {
  png_image img;
  std::memset(&img, 0, sizeof(img));
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) {
    throw Error(path + ": cannot read the PNG (" + std::string(img.message) + ")");
  }
  img.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> rgb(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, rgb.data(), 0, nullptr)) {
    const std::string msg = img.message;
    png_image_free(&img);
    throw Error(path + ": cannot decode the PNG (" + msg + ")");
  }
  *width = static_cast<int>(img.width);
  *height = static_cast<int>(img.height);
  return rgb;
}

}  // namespace dgrl
