#include "envs/grid_picture.h"

#include <algorithm>
#include <cmath>

namespace dgrl {

Picture::Picture(int w, int h, Rgb fill) : width(w), height(h) {
  rgb.resize(static_cast<size_t>(w) * h * 3);
  for (size_t i = 0; i < rgb.size(); i += 3) std::copy(fill.begin(), fill.end(), rgb.begin() + i);
}

void Picture::fill_rect(int x0, int y0, int w, int h, Rgb c) {
  const int xa = std::max(0, x0), xb = std::min(width, x0 + w);
  const int ya = std::max(0, y0), yb = std::min(height, y0 + h);
  for (int y = ya; y < yb; ++y)
    for (int x = xa; x < xb; ++x) {
      uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
}

void Picture::fill_disc(double cx, double cy, double r, Rgb c) {
  const int xa = std::max(0, static_cast<int>(std::floor(cx - r)));
  const int xb = std::min(width, static_cast<int>(std::ceil(cx + r)) + 1);
  const int ya = std::max(0, static_cast<int>(std::floor(cy - r)));
  const int yb = std::min(height, static_cast<int>(std::ceil(cy + r)) + 1);
  for (int y = ya; y < yb; ++y)
    for (int x = xa; x < xb; ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      if (dx * dx + dy * dy <= r * r) fill_rect(x, y, 1, 1, c);
    }
}

void Picture::fill_triangle(const std::array<double, 6>& v, Rgb c) {
  const double xmin = std::min({v[0], v[2], v[4]}), xmax = std::max({v[0], v[2], v[4]});
  const double ymin = std::min({v[1], v[3], v[5]}), ymax = std::max({v[1], v[3], v[5]});
  auto edge = [](double ax, double ay, double bx, double by, double px, double py) {
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  };
  for (int y = std::max(0, static_cast<int>(ymin));
       y < std::min(height, static_cast<int>(ymax) + 1); ++y)
    for (int x = std::max(0, static_cast<int>(xmin));
         x < std::min(width, static_cast<int>(xmax) + 1); ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const double e0 = edge(v[0], v[1], v[2], v[3], px, py);
      const double e1 = edge(v[2], v[3], v[4], v[5], px, py);
      const double e2 = edge(v[4], v[5], v[0], v[1], px, py);
      // inside whichever way round the corners are given
      if ((e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0))
        fill_rect(x, y, 1, 1, c);
    }
}

Rgb Picture::at(int x, int y) const {
  const uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
  return {{p[0], p[1], p[2]}};
}

}  // namespace dgrl
