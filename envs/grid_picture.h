#pragma once
// The grid worlds (KeyChest, MiniGrid KeyCorridor, the visual mazes) draw themselves in plain C++:
// they are not MuJoCo models, so envs/renderer.h cannot draw them, and at a few dozen cells a
// rasterised top-down picture needs no GL. `dgrl render` and the Python module's render() find
// this interface next to GoalEnv with dynamic_cast, as they find MujocoEnv.
#include <array>
#include <cstdint>
#include <vector>

namespace dgrl {

using Rgb = std::array<uint8_t, 3>;

// An RGB picture, rows top-down, width * height * 3 bytes (the layout of write_png and of
// Renderer frames).
struct Picture {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;

  Picture() = default;
  Picture(int w, int h, Rgb fill);
  // Pixels outside the picture are skipped, so shapes may overhang its border.
  void fill_rect(int x0, int y0, int w, int h, Rgb c);
  // A disc of radius r (pixels) centred at (cx, cy) (pixel units, pixel centres at +0.5).
  void fill_disc(double cx, double cy, double r, Rgb c);
  // A filled triangle (pixel units), for the MiniGrid agent's arrow.
  void fill_triangle(const std::array<double, 6>& xy, Rgb c);
  Rgb at(int x, int y) const;
};

class GridPictureEnv {
 public:
  virtual ~GridPictureEnv() = default;
  // A top-down picture of the current state (after a reset), cell_px pixels per cell, 1..64.
  virtual Picture picture(int cell_px) const = 0;
  // Seconds a step lasts in a video of the env (a grid world has no physical time).
  virtual double frame_seconds() const { return 0.1; }
};

}  // namespace dgrl
