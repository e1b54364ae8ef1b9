#include "envs/minigrid_world.h"

#include <cmath>

#include "core/error.h"

namespace dgrl {

std::string mg_color_name(uint8_t color) {
  static const char* names[] = {"red", "green", "blue", "purple", "yellow", "grey"};
  return color < 6 ? names[color] : "colour" + std::to_string(color);
}

std::string mg_type_name(uint8_t type) {
  static const char* names[] = {"unseen", "empty", "wall", "floor", "door", "key",
                                "ball",   "box",   "goal", "lava",  "agent"};
  return type < 11 ? names[type] : "type" + std::to_string(type);
}

bool mg_can_overlap(const MgCell& c) {
  return (c.type == kMgDoor && c.state == kMgOpen) || c.type == kMgFloor || c.type == kMgGoal ||
         c.type == kMgLava;
}

bool mg_can_pickup(const MgCell& c) {
  return c.type == kMgKey || c.type == kMgBall || c.type == kMgBox;
}

bool mg_see_behind(const MgCell& c) {
  if (c.type == kMgWall) return false;
  if (c.type == kMgDoor) return c.state == kMgOpen;
  return true;
}

Rgb mg_rgb(uint8_t color) {
  // MiniGrid's COLORS
  static const Rgb rgb[] = {{{255, 0, 0}},    {{0, 255, 0}},   {{0, 0, 255}},
                            {{112, 39, 195}}, {{255, 255, 0}}, {{100, 100, 100}}};
  return color < 6 ? rgb[color] : Rgb{{255, 255, 255}};
}

void MiniGridWorld::wall_rect(int x, int y, int w, int h) {
  for (int i = 0; i < w; ++i) {
    at(x + i, y) = kMgWallCell;
    at(x + i, y + h - 1) = kMgWallCell;
  }
  for (int j = 0; j < h; ++j) {
    at(x, y + j) = kMgWallCell;
    at(x + w - 1, y + j) = kMgWallCell;
  }
}

MgStepEvents MiniGridWorld::step(int action) {
  MgStepEvents ev;
  ++step_count;
  const auto f = front();
  // the agent never stands on the outer wall, so its front cell is inside; outside reads as wall
  MgCell outside = kMgWallCell;
  MgCell& fwd = inside(f[0], f[1]) ? at(f[0], f[1]) : outside;
  switch (action) {
    case kMgLeft:
      dir = (dir + 3) % 4;
      break;
    case kMgRight:
      dir = (dir + 1) % 4;
      break;
    case kMgForward:
      if (fwd.type == kMgEmpty || mg_can_overlap(fwd)) {
        agent_x = f[0];
        agent_y = f[1];
      }
      ev.reached_goal = fwd.type == kMgGoal;
      ev.entered_lava = fwd.type == kMgLava;
      break;
    case kMgPickup:
      if (mg_can_pickup(fwd) && carrying.type == kMgEmpty) {
        carrying = fwd;
        fwd = MgCell{};
        ev.picked_up = true;
      }
      break;
    case kMgDrop:
      if (fwd.type == kMgEmpty && carrying.type != kMgEmpty && &fwd != &outside) {
        fwd = carrying;
        carrying = MgCell{};
      }
      break;
    case kMgToggle:
      if (fwd.type == kMgDoor) {
        if (fwd.state == kMgLocked) {
          if (carrying.type == kMgKey && carrying.color == fwd.color) fwd.state = kMgOpen;
        } else {
          fwd.state = fwd.state == kMgOpen ? kMgClosed : kMgOpen;
        }
      } else if (fwd.type == kMgBox) {
        fwd = MgCell{};  // a box's contents replace it; generated boxes hold nothing
      }
      break;
    case kMgDone:
      break;
    default:
      throw Error("minigrid: unknown action " + std::to_string(action) + " (valid: 0..6)");
  }
  return ev;
}

void MiniGridWorld::observe(uint8_t* out) const {
  constexpr int V = kMgView;
  // get_view_exts: the view square's top-left world cell for each direction
  int tx = 0, ty = 0;
  switch (dir) {
    case 0:
      tx = agent_x;
      ty = agent_y - V / 2;
      break;
    case 1:
      tx = agent_x - V / 2;
      ty = agent_y;
      break;
    case 2:
      tx = agent_x - V + 1;
      ty = agent_y - V / 2;
      break;
    default:
      tx = agent_x - V / 2;
      ty = agent_y - V + 1;
  }
  MgCell g[V][V];  // g[i][j]: column i, row j, as Grid.get(i, j)
  for (int j = 0; j < V; ++j)
    for (int i = 0; i < V; ++i) g[i][j] = inside(tx + i, ty + j) ? at(tx + i, ty + j) : kMgWallCell;
  // rotate_left dir + 1 times: new(j, V - 1 - i) = old(i, j)
  for (int r = 0; r <= dir; ++r) {
    MgCell t[V][V];
    for (int i = 0; i < V; ++i)
      for (int j = 0; j < V; ++j) t[j][V - 1 - i] = g[i][j];
    for (int i = 0; i < V; ++i)
      for (int j = 0; j < V; ++j) g[i][j] = t[i][j];
  }
  // process_vis from the agent's view cell (V / 2, V - 1), row by row towards the far edge
  bool mask[V][V] = {};
  mask[V / 2][V - 1] = true;
  for (int j = V - 1; j >= 0; --j) {
    for (int i = 0; i < V - 1; ++i) {
      if (!mask[i][j] || !mg_see_behind(g[i][j])) continue;
      mask[i + 1][j] = true;
      if (j > 0) {
        mask[i + 1][j - 1] = true;
        mask[i][j - 1] = true;
      }
    }
    for (int i = V - 1; i >= 1; --i) {
      if (!mask[i][j] || !mg_see_behind(g[i][j])) continue;
      mask[i - 1][j] = true;
      if (j > 0) {
        mask[i - 1][j - 1] = true;
        mask[i][j - 1] = true;
      }
    }
  }
  g[V / 2][V - 1] = carrying;  // the agent sees what it carries (empty: nothing)
  for (int i = 0; i < V; ++i)
    for (int j = 0; j < V; ++j) {
      uint8_t* o = out + (i * V + j) * 3;
      if (!mask[i][j]) {
        o[0] = kMgUnseen;
        o[1] = 0;
        o[2] = 0;
      } else if (g[i][j].type == kMgEmpty) {
        o[0] = kMgEmpty;
        o[1] = 0;
        o[2] = 0;
      } else {
        o[0] = g[i][j].type;
        o[1] = g[i][j].color;
        o[2] = g[i][j].type == kMgDoor ? g[i][j].state : 0;
      }
    }
}

std::array<int, 2> MiniGridWorld::view_coords(int x, int y) const {
  const int dx = kMgDirVec[dir][0], dy = kMgDirVec[dir][1];
  const int rx = -dy, ry = dx;
  const int tx = agent_x + dx * (kMgView - 1) - rx * (kMgView / 2);
  const int ty = agent_y + dy * (kMgView - 1) - ry * (kMgView / 2);
  const int lx = x - tx, ly = y - ty;
  return {{rx * lx + ry * ly, -(dx * lx + dy * ly)}};
}

Picture MiniGridWorld::picture(int cell_px) const {
  if (cell_px < 1 || cell_px > 64)
    throw Error("minigrid: picture cell size " + std::to_string(cell_px) + " px is outside 1..64");
  const int p = cell_px;
  const Rgb line{{100, 100, 100}};
  Picture pic(width * p, height * p, {0, 0, 0});
  auto rect = [&](int x, int y, double x0, double x1, double y0, double y1, Rgb c) {
    const int a = static_cast<int>(std::lround(x0 * p)), b = static_cast<int>(std::lround(x1 * p));
    const int u = static_cast<int>(std::lround(y0 * p)), v = static_cast<int>(std::lround(y1 * p));
    pic.fill_rect(x * p + a, y * p + u, b - a, v - u, c);
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      // MiniGrid's tile: grid lines on the top and left edges, then the object
      pic.fill_rect(x * p, y * p, p, 1, line);
      pic.fill_rect(x * p, y * p, 1, p, line);
      const MgCell& c = at(x, y);
      const Rgb col = mg_rgb(c.color);
      const Rgb dark{{static_cast<uint8_t>(col[0] * 0.45), static_cast<uint8_t>(col[1] * 0.45),
                      static_cast<uint8_t>(col[2] * 0.45)}};
      switch (c.type) {
        case kMgWall:
        case kMgGoal:
          rect(x, y, 0, 1, 0, 1, col);
          break;
        case kMgLava:
          rect(x, y, 0, 1, 0, 1, {{255, 128, 0}});
          break;
        case kMgFloor:
          rect(x, y, 0.031, 1, 0.031, 1, dark);
          break;
        case kMgDoor:
          if (c.state == kMgOpen) {
            rect(x, y, 0.88, 1, 0, 1, col);
          } else if (c.state == kMgLocked) {
            rect(x, y, 0, 1, 0, 1, col);
            rect(x, y, 0.06, 0.94, 0.06, 0.94, dark);
            rect(x, y, 0.52, 0.75, 0.50, 0.56, col);  // the key slot
          } else {
            rect(x, y, 0, 1, 0, 1, col);
            rect(x, y, 0.04, 0.96, 0.04, 0.96, {{0, 0, 0}});
            rect(x, y, 0.08, 0.92, 0.08, 0.92, col);
            rect(x, y, 0.12, 0.88, 0.12, 0.88, {{0, 0, 0}});
            pic.fill_disc((x + 0.75) * p, (y + 0.5) * p, 0.08 * p, col);
          }
          break;
        case kMgKey:
          rect(x, y, 0.50, 0.63, 0.31, 0.88, col);
          rect(x, y, 0.38, 0.50, 0.59, 0.66, col);
          rect(x, y, 0.38, 0.50, 0.81, 0.88, col);
          pic.fill_disc((x + 0.56) * p, (y + 0.28) * p, 0.19 * p, col);
          pic.fill_disc((x + 0.56) * p, (y + 0.28) * p, 0.064 * p, {{0, 0, 0}});
          break;
        case kMgBall:
          pic.fill_disc((x + 0.5) * p, (y + 0.5) * p, 0.31 * p, col);
          break;
        case kMgBox:
          rect(x, y, 0.12, 0.88, 0.12, 0.88, col);
          rect(x, y, 0.18, 0.82, 0.18, 0.82, {{0, 0, 0}});
          rect(x, y, 0.16, 0.84, 0.47, 0.53, col);
          break;
        default:
          break;
      }
    }
  if (inside(agent_x, agent_y)) {
    // MiniGrid's agent triangle, pointing along dir (rotated about the tile centre)
    const double pts[3][2] = {{0.12, 0.19}, {0.87, 0.50}, {0.12, 0.81}};
    const double th = 0.5 * M_PI * dir, cs = std::cos(th), sn = std::sin(th);
    std::array<double, 6> v{};
    for (int k = 0; k < 3; ++k) {
      const double ux = pts[k][0] - 0.5, uy = pts[k][1] - 0.5;
      v[2 * k] = (agent_x + 0.5 + cs * ux - sn * uy) * p;
      v[2 * k + 1] = (agent_y + 0.5 + sn * ux + cs * uy) * p;
    }
    pic.fill_triangle(v, {{255, 0, 0}});
  }
  return pic;
}

}  // namespace dgrl
