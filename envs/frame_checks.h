#pragma once
// Checks that the renderer, the PNG and video writers and the image-observation env share.
#include <string>

#include "core/error.h"

namespace dgrl {

// The cameras RenderSettings::camera names: "top" | "track" | "model:NAME" (a camera the model
// defines, by its name).
inline bool valid_render_camera(const std::string& c) {
  return c == "top" || c == "track" || (c.rfind("model:", 0) == 0 && c.size() > 6);
}

// Throws dgrl::Error naming `who` unless the frame is 1..4096 pixels wide and high.
inline void check_frame_size(const std::string& who, int w, int h) {
  if (w < 1 || h < 1 || w > 4096 || h > 4096) {
    throw Error(who + ": frame size " + std::to_string(w) + "x" + std::to_string(h) +
                " is out of range (width and height must be 1..4096)");
  }
}

}  // namespace dgrl
