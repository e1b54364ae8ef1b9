#include "envs/ant_maze.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <sstream>

#include "core/error.h"
#include "envs/mujoco_util.h"

namespace dgrl {
namespace {

std::string num(double v) { return mj_num(v); }

// Numbers in messages and protocol strings: 6 significant digits, so that 3.5 * 3.2 prints as
// 11.2, not as its exact double.
std::string txt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string cell_str(const std::array<int, 2>& c) {
  return "(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ")";
}

std::string vec_str(const Vec& v) {
  std::string s = "(";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + txt(v[i]);
  return s + ")";
}

// "(x, y)" for a point box, "[x0, x1]x[y0, y1]" otherwise.
std::string rect_str(const Rect& r) {
  if (r.x_min == r.x_max && r.y_min == r.y_max) return vec_str({r.x_min, r.y_min});
  return "[" + txt(r.x_min) + ", " + txt(r.x_max) + "]x[" + txt(r.y_min) + ", " + txt(r.y_max) +
         "]";
}

std::string goal_str(const Vec& lo, const Vec& hi) {
  if (lo == hi) return vec_str(lo);
  std::string s;
  for (size_t i = 0; i < lo.size(); ++i)
    s += (i ? "x[" : "[") + txt(lo[i]) + ", " + txt(hi[i]) + "]";
  return s;
}

bool is_zero(const Rect& r) { return r.x_min == 0 && r.y_min == 0 && r.x_max == 0 && r.y_max == 0; }

// The four legs of the HIRO ant: direction in the xy plane, ankle axis and ankle range (deg).
struct Leg {
  double dx, dy;
  double ax, ay;
  double lo, hi;
};
constexpr Leg kLegs[4] = {{1, 1, -1, 1, 30, 70},
                          {-1, 1, 1, 1, -70, -30},
                          {-1, -1, -1, 1, -70, -30},
                          {1, -1, 1, 1, 30, 70}};
// HIRO's actuator order: leg 4 first, then legs 1, 2, 3.
constexpr int kMotorLegs[4] = {4, 1, 2, 3};

// MuJoCo warnings that mean the step went wrong: MuJoCo resets the state itself on a bad qacc,
// and drops contacts or constraints when its buffers are full.
constexpr int kFatalWarnings[] = {mjWARN_BADQACC, mjWARN_BADQPOS, mjWARN_BADQVEL,
                                  mjWARN_CONTACTFULL, mjWARN_CNSTRFULL};

// Rectangles of cells, [row0, col0, row1, col1] inclusive, that together cover exactly the cells
// where `pred` holds, each cell once, at most `cap` cells long on each side. Greedy: from the
// first uncovered cell in row-major order, extend right, then up while the whole span is
// uncovered.
std::vector<std::array<int, 4>> cover_cells(int rows, int cols, int cap,
                                            const std::function<bool(int, int)>& pred) {
  std::vector<char> used(static_cast<size_t>(rows * cols), 0);
  auto open = [&](int i, int j) { return pred(i, j) && !used[static_cast<size_t>(i * cols + j)]; };
  std::vector<std::array<int, 4>> out;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      if (!open(i, j)) continue;
      int j1 = j;
      while (j1 + 1 < cols && j1 + 1 - j < cap && open(i, j1 + 1)) ++j1;
      int i1 = i;
      for (;;) {
        if (i1 + 1 >= rows || i1 + 1 - i >= cap) break;
        bool full = true;
        for (int k = j; k <= j1 && full; ++k) full = open(i1 + 1, k);
        if (!full) break;
        ++i1;
      }
      for (int a = i; a <= i1; ++a)
        for (int k = j; k <= j1; ++k) used[static_cast<size_t>(a * cols + k)] = 1;
      out.push_back({{i, j, i1, j1}});
    }
  }
  return out;
}

// Longest side (m) of a merged wall or platform box. MuJoCo's collision cost grows with the
// number of static geoms but also with their bounding spheres, which decide how many ant geoms
// reach the box-capsule narrow phase. Measured under random actions (one core, noisy): giant
// maze 120 -> 61 geoms at 12 m, +40% raw steps/s; U-maze merged into 40 m boxes, -20%, while
// 8 m cells there stay as they are. The covered region is the same either way.
constexpr double kMaxMergedSide = 12.0;

// World rectangle of a cell rectangle.
Rect cell_rect(const MazeSpec& maze, const std::array<int, 4>& c) {
  const double h = 0.5 * maze.cell_size;
  auto lo = maze.cell_center(c[0], c[1]);
  auto hi = maze.cell_center(c[2], c[3]);
  return {lo[0] - h, lo[1] - h, hi[0] + h, hi[1] + h};
}

void box_geom(std::ostringstream& x, const std::string& name, const Rect& r, double z0,
              double height, const char* rgba) {
  x << "    <geom name=\"" << name << "\" type=\"box\" pos=\"" << num(0.5 * (r.x_min + r.x_max))
    << " " << num(0.5 * (r.y_min + r.y_max)) << " " << num(z0 + 0.5 * height) << "\" size=\""
    << num(0.5 * (r.x_max - r.x_min)) << " " << num(0.5 * (r.y_max - r.y_min)) << " "
    << num(0.5 * height) << "\" contype=\"0\" conaffinity=\"3\" rgba=\"" << rgba << "\"/>\n";
}

}  // namespace

void AntMazeEnv::ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }
void AntMazeEnv::DataDeleter::operator()(mjData_* d) const { mj_deleteData(d); }

std::string AntMazeEnv::build_mjcf(const MazeSpec& maze, const AntMazeExtras& extras,
                                   const std::string& model_name) {
  // Collision bits: a pair collides iff (a.contype & b.conaffinity) | (b.contype & a.conaffinity).
  //   ant geoms        contype 1, conaffinity 0  (no self-collision, as in HIRO)
  //   floor            contype 0, conaffinity 1  (the ant stands on it)
  //   walls, platforms contype 0, conaffinity 3  (stop the ant and the blocks)
  //   blocks           contype 2, conaffinity 1  (pushed by the ant, stopped by walls and held up
  //                                               by platforms; never touch the floor plane)
  // The blocks have no free joint, so a block-floor contact could only add friction along its
  // slide joints (and a contact row with a zero normal Jacobian): it is left out on purpose. A
  // block that falls into a chasm stops at its z limit, level with the floor.
  const Rect b = maze.bounds();
  const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
  const double hx = 0.5 * (b.x_max - b.x_min), hy = 0.5 * (b.y_max - b.y_min);
  const double p = extras.platform_height;
  const double hz = 0.5 * maze.wall_height;
  const double s = maze.cell_size;
  const char* solimp = extras.blocks.empty() ? "0.8 0.8 0.01" : "0.995 0.995 0.01";
  std::ostringstream x;
  x << "<mujoco model=\"" << xml_escape(model_name) << "\">\n"
    << "  <compiler angle=\"degree\" inertiafromgeom=\"true\"/>\n"
    << "  <option timestep=\"" << num(kTimestep)
    << "\" integrator=\"RK4\"/>\n"
    // MuJoCo 2.2 preallocates the contact and constraint buffers; the ant has at most a few
    // dozen contacts (4 feet, knees, torso, a block against walls), far below these sizes.
    << "  <size njmax=\"400\" nconmax=\"100\"/>\n"
    << "  <default>\n"
    << "    <joint limited=\"true\" armature=\"1\" damping=\"1\"/>\n"
    << "    <geom condim=\"3\" friction=\"1 0.5 0.5\" solref=\"0.02 1\" solimp=\"" << solimp
    << "\" margin=\"0.01\" density=\"5\" contype=\"1\" conaffinity=\"0\" "
       "rgba=\"0.8 0.6 0.4 1\"/>\n"
    << "  </default>\n"
    << "  <worldbody>\n"
    << "    <light pos=\"" << num(cx) << " " << num(cy) << " " << num(p + 4 * std::max(hx, hy))
    << "\" dir=\"0 0 -1\" directional=\"true\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" pos=\"" << num(cx) << " " << num(cy)
    << " 0\" size=\"" << num(hx) << " " << num(hy)
    << " 0.1\" contype=\"0\" conaffinity=\"1\" rgba=\"0.85 0.85 0.8 1\"/>\n";
  // Walls: the wall cells merged into rectangles, then the extra walls, standing on the platform.
  // Platforms: every non-chasm cell (walls included, as HRAC), merged the same way.
  const int cap = std::max(1, static_cast<int>(kMaxMergedSide / s));
  if (p > 0) {
    auto is_chasm = [&](int i, int j) {
      return std::find(extras.chasm_cells.begin(), extras.chasm_cells.end(),
                       std::array<int, 2>{{i, j}}) != extras.chasm_cells.end();
    };
    int k = 0;
    for (const auto& c :
         cover_cells(maze.rows(), maze.cols(), cap, [&](int i, int j) { return !is_chasm(i, j); }))
      box_geom(x, "platform" + std::to_string(k++), cell_rect(maze, c), 0, p, "0.9 0.9 0.9 1");
  }
  int k = 0;
  for (const auto& c : cover_cells(maze.rows(), maze.cols(), cap,
                                   [&](int i, int j) { return maze.is_wall_cell(i, j); }))
    box_geom(x, "wall" + std::to_string(k++), cell_rect(maze, c), p, maze.wall_height,
             "0.4 0.4 0.5 1");
  for (const Rect& r : maze.extra_walls)
    box_geom(x, "wall" + std::to_string(k++), r, p, maze.wall_height, "0.4 0.4 0.5 1");
  // The torso body sits above the world origin, so qpos[0:2] is the torso's world (x, y).
  x << "    <body name=\"torso\" pos=\"0 0 " << num(kTorsoHeight + p) << "\">\n"
    << "      <camera name=\"track\" mode=\"trackcom\" pos=\"0 -8 8\" xyaxes=\"1 0 0 0 1 1\"/>\n"
    << "      <geom name=\"torso_geom\" type=\"sphere\" size=\"" << num(kTorsoRadius) << "\"/>\n"
    << "      <joint name=\"root\" type=\"free\" limited=\"false\" armature=\"0\" damping=\"0\" "
       "margin=\"0.01\"/>\n";
  for (int l = 0; l < 4; ++l) {
    const Leg& g = kLegs[l];
    const std::string n = std::to_string(l + 1);
    auto seg = [&](double len) { return num(len * g.dx) + " " + num(len * g.dy) + " 0"; };
    x << "      <body name=\"leg_" << n << "\" pos=\"0 0 0\">\n"
      << "        <geom name=\"aux_" << n << "_geom\" type=\"capsule\" size=\"0.08\" "
      << "fromto=\"0 0 0 " << seg(0.2) << "\"/>\n"
      << "        <body name=\"aux_" << n << "\" pos=\"" << seg(0.2) << "\">\n"
      << "          <joint name=\"hip_" << n << "\" type=\"hinge\" axis=\"0 0 1\" "
      << "range=\"-30 30\"/>\n"
      << "          <geom name=\"leg_" << n << "_geom\" type=\"capsule\" size=\"0.08\" "
      << "fromto=\"0 0 0 " << seg(0.2) << "\"/>\n"
      << "          <body name=\"foot_" << n << "\" pos=\"" << seg(0.2) << "\">\n"
      << "            <joint name=\"ankle_" << n << "\" type=\"hinge\" axis=\"" << num(g.ax) << " "
      << num(g.ay) << " 0\" range=\"" << num(g.lo) << " " << num(g.hi) << "\"/>\n"
      << "            <geom name=\"ankle_" << n << "_geom\" type=\"capsule\" size=\"0.08\" "
      << "fromto=\"0 0 0 " << seg(0.4) << "\"/>\n"
      << "          </body>\n"
      << "        </body>\n"
      << "      </body>\n";
  }
  x << "    </body>\n";
  // Blocks after the ant, so that the ant's joints stay qpos[0:15] / qvel[0:14].
  for (size_t bi = 0; bi < extras.blocks.size(); ++bi) {
    const AntBlock& blk = extras.blocks[bi];
    auto c = maze.cell_center(blk.cell[0], blk.cell[1]);
    const std::string n = "block_" + std::to_string(bi);
    x << "    <body name=\"" << n << "\" pos=\"" << num(c[0]) << " " << num(c[1]) << " "
      << num(p + hz) << "\">\n";
    const char* axes[3] = {"1 0 0", "0 1 0", "0 0 1"};
    const bool moves[3] = {blk.move_x, blk.move_y, blk.move_z};
    for (int a = 0; a < 3; ++a) {
      if (!moves[a]) continue;
      x << "      <joint name=\"" << n << "_"
        << "xyz"[a] << "\" type=\"slide\" axis=\"" << axes[a]
        << "\" armature=\"0\" margin=\"0.01\" ";
      if (a == 2) {
        // HRAC's range is [-platform, 0]; but the platform's contact holds the block up to the
        // 0.01 contact margin, above 0, and then contact and limit squeeze it (measured: 27 N of
        // normal force on a 1 N block, 16 N of friction against the ant). kBlockHeadroom keeps
        // the upper limit out of the way; the block cannot rise that far anyway.
        x << "damping=\"0\" limited=\"true\" range=\"" << num(-p) << " " << num(kBlockHeadroom)
          << "\"/>\n";
      } else if (blk.move_z) {
        // rests on the platform, whose friction stops it
        x << "damping=\"0\" limited=\"true\" range=\"" << num(-s) << " " << num(s) << "\"/>\n";
      } else {
        // touches nothing below, so damping stands in for floor friction
        x << "damping=\"" << num(kBlockDamping) << "\" limited=\"false\"/>\n";
      }
    }
    x << "      <geom name=\"" << n << "_geom\" type=\"box\" size=\"" << num(0.5 * s * kBlockShrink)
      << " " << num(0.5 * s * kBlockShrink) << " " << num(hz) << "\" mass=\"" << num(kBlockMass)
      << "\" contype=\"2\" conaffinity=\"1\" rgba=\"0.9 0.1 0.1 1\"/>\n"
      << "    </body>\n";
  }
  x << "  </worldbody>\n"
    << "  <actuator>\n";
  for (int leg : kMotorLegs) {
    for (const char* j : {"hip_", "ankle_"}) {
      x << "    <motor name=\"" << j << leg << "\" joint=\"" << j << leg << "\" gear=\""
        << num(kGear) << "\" ctrllimited=\"true\" ctrlrange=\"-1 1\"/>\n";
    }
  }
  x << "  </actuator>\n"
    << "</mujoco>\n";
  return x.str();
}

std::string describe_protocol(const MazeSpec& maze, const AntMazeExtras& e,
                              const AntMazeProtocol& p) {
  std::ostringstream s;
  s << p.name << ": protocol '" << p.variant << "'";
  if (!p.source.empty()) s << " (" << p.source << ")";
  s << "; maze '" << maze.name << "' (" << maze.rows() << "x" << maze.cols() << " cells of "
    << txt(maze.cell_size) << " m, walls " << txt(maze.wall_height) << " m";
  if (e.platform_height > 0) {
    s << ", floor raised " << txt(e.platform_height) << " m with chasm cells";
    for (const auto& c : e.chasm_cells) s << " " << cell_str(c);
  }
  for (const AntBlock& b : e.blocks) {
    s << ", movable block (" << txt(AntMazeEnv::kBlockMass) << " kg) at cell " << cell_str(b.cell)
      << " along " << (b.move_x ? "x" : "") << (b.move_y ? "y" : "") << (b.move_z ? "z" : "");
  }
  s << "); HIRO ant (RK4, " << txt(AntMazeEnv::kTimestep) << " s x " << AntMazeEnv::kFrameSkip
    << " = " << txt(AntMazeEnv::kTimestep * AntMazeEnv::kFrameSkip) << " s per step, 8 motors "
    << "in [-1, 1], gear " << txt(AntMazeEnv::kGear) << "); obs 30-d (qpos[0:15], qvel[0:14], "
    << "0.001 t); goal torso " << (p.goal_dim == 3 ? "xyz" : "xy") << "; train: start ";
  if (p.train_start == AntStart::kFree) {
    s << "uniform over free space (clearance " << txt(p.start_clearance) << ")";
  } else {
    s << (p.eval_tasks.size() == 1 ? "the eval start" : "a random eval task's start");
  }
  if (p.train_random_yaw) s << " with a uniform random yaw";
  s << ", goal ";
  Rect gb = is_zero(p.train_goal_box) ? maze.bounds() : p.train_goal_box;
  switch (p.train_goal) {
    case AntGoal::kEvalGoal:
      s << (p.eval_tasks.size() == 1 ? "the eval goal" : "that task's goal");
      break;
    case AntGoal::kBox:
      s << "uniform in " << rect_str(gb) << " (walls included)";
      break;
    case AntGoal::kFree:
      s << "uniform over free space in " << rect_str(gb) << " (clearance " << txt(p.goal_clearance)
        << ")";
      break;
  }
  s << "; joint noise U(+-" << txt(p.joint_noise) << ") on qpos, " << txt(p.joint_noise)
    << " N(0,1) on qvel; eval: ";
  const auto& t = p.eval_tasks;
  const char* order = p.eval_order == EvalOrder::kCycle ? "cycled" : "drawn at random";
  if (t.size() == 1) {
    s << "start " << rect_str(t[0].start) << ", goal " << goal_str(t[0].goal_low, t[0].goal_high);
  } else if (t.size() <= 8) {
    s << t.size() << " tasks " << order << ":";
    for (size_t i = 0; i < t.size(); ++i) {
      s << (i ? "," : "") << " " << rect_str(t[i].start) << "->"
        << goal_str(t[i].goal_low, t[i].goal_high);
    }
  } else {
    bool same_goal = std::all_of(t.begin(), t.end(), [&](const AntTask& k) {
      return k.goal_low == t[0].goal_low && k.goal_high == t[0].goal_high;
    });
    s << t.size() << " tasks " << order << " (starts: " << t.size() << " boxes";
    if (same_goal) s << "; goal " << goal_str(t[0].goal_low, t[0].goal_high) << " in all";
    s << ")";
  }
  s << "; success ||achieved-desired|| <= " << txt(p.success_threshold) << "; "
    << (p.sparse_reward ? "sparse reward 0/-1" : "dense reward -distance") << "; "
    << p.max_episode_steps << " steps";
  if (!p.note.empty()) s << "; " << p.note;
  return s.str();
}

void AntMazeEnv::validate() const {
  const AntMazeProtocol& p = protocol_;
  const std::string who = p.name + " (protocol '" + p.variant + "')";
  const std::string src = "maze '" + maze_.source + "'";
  if (p.goal_dim != 2 && p.goal_dim != 3)
    throw Error(who + ": goal_dim must be 2 (torso xy) or 3 (torso xyz)");
  if (!(p.success_threshold > 0)) throw Error(who + ": success_threshold must be > 0");
  if (p.max_episode_steps <= 0) throw Error(who + ": max_episode_steps must be > 0");
  if (!(p.joint_noise >= 0)) throw Error(who + ": joint_noise must be >= 0");
  if (!(p.start_clearance >= 0) || !(p.goal_clearance >= 0))
    throw Error(who + ": start_clearance and goal_clearance must be >= 0");
  if (p.eval_tasks.empty())
    throw Error(who + ": protocol has no eval task (give at least one start/goal pair)");
  if (p.goal_dim == 3 && p.train_goal != AntGoal::kEvalGoal)
    throw Error(who + ": train_goal kBox/kFree draws xy goals; use kEvalGoal with goal_dim 3");
  if (p.train_goal == AntGoal::kBox && !(p.train_goal_box.x_min < p.train_goal_box.x_max &&
                                         p.train_goal_box.y_min < p.train_goal_box.y_max))
    throw Error(who + ": train_goal kBox needs train_goal_box with x_min < x_max, y_min < y_max");

  // extras
  if (!(extras_.platform_height >= 0)) throw Error(who + ": platform_height must be >= 0");
  if (!extras_.chasm_cells.empty() && !(extras_.platform_height > 0))
    throw Error(who + ": chasm cells need platform_height > 0 (a chasm in a floor-level maze)");
  for (const auto& c : extras_.chasm_cells) {
    if (maze_.is_wall_cell(c[0], c[1]))
      throw Error(who + ": chasm cell " + cell_str(c) + " is a wall or outside the grid of " + src +
                  " (mark it '.' in the maze file)");
  }
  for (size_t i = 0; i < extras_.blocks.size(); ++i) {
    const AntBlock& b = extras_.blocks[i];
    if (maze_.is_wall_cell(b.cell[0], b.cell[1]))
      throw Error(who + ": block " + std::to_string(i) + " cell " + cell_str(b.cell) +
                  " is a wall or outside the grid of " + src + " (mark it '.' in the maze file)");
    if (!b.move_x && !b.move_y && !b.move_z)
      throw Error(who + ": block " + std::to_string(i) + " moves along no axis (set move_x/y/z)");
    if (b.move_z && !(extras_.platform_height > 0))
      throw Error(who + ": block " + std::to_string(i) +
                  " moves along z but the maze is not raised (set platform_height > 0)");
  }

  // tasks
  for (size_t i = 0; i < p.eval_tasks.size(); ++i) {
    const AntTask& t = p.eval_tasks[i];
    const std::string task = who + ": eval task " + std::to_string(i);
    if (!(t.start.x_min <= t.start.x_max && t.start.y_min <= t.start.y_max))
      throw Error(task + " start box " + rect_str(t.start) + " needs min <= max");
    for (double x : {t.start.x_min, t.start.x_max}) {
      for (double y : {t.start.y_min, t.start.y_max}) {
        if (!maze_.point_free(x, y, kTorsoRadius) || blocked_cell(x, y)) {
          throw Error(task + " start box " + rect_str(t.start) + " overlaps a wall, block or " +
                      "chasm of " + src + " (move it into free space)");
        }
      }
    }
    if (t.goal_low.size() != static_cast<size_t>(p.goal_dim) ||
        t.goal_high.size() != static_cast<size_t>(p.goal_dim))
      throw Error(task + " goal has the wrong size (goal_dim " + std::to_string(p.goal_dim) + ")");
    for (int d = 0; d < p.goal_dim; ++d) {
      if (!(t.goal_low[static_cast<size_t>(d)] <= t.goal_high[static_cast<size_t>(d)]))
        throw Error(task + " goal box needs goal_low <= goal_high");
    }
    // A goal may sit on a wall face (HRAC's AntMazeSparse goal (2, 9) does): it is reachable if
    // some point within the threshold leaves room for the torso.
    const double gx = 0.5 * (t.goal_low[0] + t.goal_high[0]);
    const double gy = 0.5 * (t.goal_low[1] + t.goal_high[1]);
    bool reachable = false;
    for (int r = 0; r <= 4 && !reachable; ++r) {
      const double rad = 0.25 * r * p.success_threshold;
      for (int a = 0; a < 16 && !reachable; ++a) {
        const double th = a * M_PI / 8;
        double x = gx + rad * std::cos(th), y = gy + rad * std::sin(th);
        reachable = maze_.point_free(x, y, kTorsoRadius) && !blocked_cell(x, y);
      }
    }
    if (!reachable) {
      throw Error(task + " goal " + goal_str(t.goal_low, t.goal_high) + " is inside a wall of " +
                  src + ": no point within the threshold " + txt(p.success_threshold) +
                  " leaves room for the torso (move the goal into free space)");
    }
  }
}

AntMazeEnv::AntMazeEnv(MazeSpec maze, AntMazeExtras extras, AntMazeProtocol protocol)
    : maze_(std::move(maze)), extras_(std::move(extras)), protocol_(std::move(protocol)) {
  validate();
  const AntMazeProtocol& p = protocol_;
  spec_.name = p.name;
  spec_.obs_dim = kObsDim;
  spec_.goal_dim = p.goal_dim;
  spec_.achieved_in_obs = 0;  // qpos[0:goal_dim]: torso x, y (and z for AntFall)
  spec_.can_flip = true;
  spec_.act_dim = kActDim;
  const Rect b = maze_.bounds();
  const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
  const double hx = 0.5 * (b.x_max - b.x_min), hy = 0.5 * (b.y_max - b.y_min);
  const double plat = extras_.platform_height;
  // Rough magnitudes, so that normalized observations are O(1): positions span the maze, the
  // torso z spans the floor to the platform top plus a metre, quaternion and joint angles are
  // O(1) already, velocities of a random-action ant stay within a few m/s or rad/s.
  const double zc = 0.5 * plat + 0.5;
  spec_.obs_offset.assign(kObsDim, 0.0);
  spec_.obs_scale.assign(kObsDim, 1.0);
  spec_.obs_offset[0] = cx;
  spec_.obs_offset[1] = cy;
  spec_.obs_offset[2] = zc;
  spec_.obs_scale[0] = hx;
  spec_.obs_scale[1] = hy;
  spec_.obs_scale[2] = zc;
  for (int i = 15; i < 18; ++i) spec_.obs_scale[static_cast<size_t>(i)] = 2.0;
  for (int i = 18; i < 21; ++i) spec_.obs_scale[static_cast<size_t>(i)] = 5.0;
  for (int i = 21; i < 29; ++i) spec_.obs_scale[static_cast<size_t>(i)] = 10.0;
  const double tmax = kTimeScale * p.max_episode_steps;
  spec_.obs_offset[29] = 0.5 * tmax;
  spec_.obs_scale[29] = 0.5 * tmax;
  spec_.goal_low = {b.x_min, b.y_min};
  spec_.goal_high = {b.x_max, b.y_max};
  if (p.goal_dim == 3) {
    spec_.goal_low.push_back(0.0);
    spec_.goal_high.push_back(plat + 1.0);
  }
  spec_.max_episode_steps = p.max_episode_steps;
  spec_.success_threshold = p.success_threshold;
  spec_.sparse_reward = p.sparse_reward;
  spec_.protocol = describe_protocol(maze_, extras_, p);

  mjcf_ = build_mjcf(maze_, extras_, p.name.empty() ? maze_.name : p.name);
  model_.reset(load_mjcf(mjcf_, p.name.empty() ? maze_.name : p.name));
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw Error(p.name + ": MuJoCo could not allocate mjData");
  for (size_t bi = 0; bi < extras_.blocks.size(); ++bi) {
    std::array<int, 3> adr{{-1, -1, -1}};
    for (int a = 0; a < 3; ++a) {
      const std::string jn = "block_" + std::to_string(bi) + "_" + "xyz"[a];
      int j = mj_name2id(model_.get(), mjOBJ_JOINT, jn.c_str());
      if (j >= 0) adr[static_cast<size_t>(a)] = model_->jnt_qposadr[j];
    }
    block_qpos_.push_back(adr);
  }
}

AntMazeEnv::~AntMazeEnv() = default;
AntMazeEnv::AntMazeEnv(AntMazeEnv&&) noexcept = default;
AntMazeEnv& AntMazeEnv::operator=(AntMazeEnv&&) noexcept = default;

int AntMazeEnv::block_qpos(int block, int axis) const {
  if (block < 0 || block >= static_cast<int>(block_qpos_.size()) || axis < 0 || axis > 2) return -1;
  return block_qpos_[static_cast<size_t>(block)][static_cast<size_t>(axis)];
}

MapFeatures AntMazeEnv::map_features() const {
  const double s = maze_.cell_size;
  const auto cell_rect = [&](const std::array<int, 2>& cell, double half) {
    auto c = maze_.cell_center(cell[0], cell[1]);
    return Rect{c[0] - half, c[1] - half, c[0] + half, c[1] + half};
  };
  MapFeatures f;
  for (const auto& cell : extras_.chasm_cells) f.chasms.push_back(cell_rect(cell, 0.5 * s));
  for (const AntBlock& b : extras_.blocks)
    f.blocks.push_back(cell_rect(b.cell, 0.5 * s * kBlockShrink));
  return f;
}

bool AntMazeEnv::blocked_cell(double x, double y) const {
  auto c = maze_.cell_of(x, y);
  for (const auto& k : extras_.chasm_cells)
    if (k == c) return true;
  for (const auto& b : extras_.blocks)
    if (b.cell == c) return true;
  return false;
}

std::array<double, 2> AntMazeEnv::sample_free(const Rect& box, double clearance, const char* what) {
  // Rejection over the box is exactly uniform over its free part (area, not cells), as RIS's
  // sampling over the free rectangles; mazes are at least ~20% free, so this ends fast and the
  // cap turns a box with no usable space into an error.
  for (int attempt = 0; attempt < 100000; ++attempt) {
    double x = rng_.uniform(box.x_min, box.x_max);
    double y = rng_.uniform(box.y_min, box.y_max);
    if (maze_.point_free(x, y, clearance) && !blocked_cell(x, y)) return {{x, y}};
  }
  throw Error(protocol_.name + ": no free space for a training " + what + " in " + rect_str(box) +
              " of maze '" + maze_.source + "' with clearance " + txt(clearance) +
              " (lower the clearance or widen the corridors)");
}

Vec AntMazeEnv::sample_box(const Vec& lo, const Vec& hi) {
  Vec g(lo.size());
  for (size_t i = 0; i < lo.size(); ++i) g[i] = rng_.uniform(lo[i], hi[i]);
  return g;
}

GoalObs AntMazeEnv::reset(uint64_t seed, ResetMode mode) {
  rng_ = Rng(seed);
  eval_episodes_ = 0;
  return start_episode(mode);
}

GoalObs AntMazeEnv::reset(ResetMode mode) { return start_episode(mode); }

GoalObs AntMazeEnv::start_episode(ResetMode mode) {
  const AntMazeProtocol& p = protocol_;
  const auto& tasks = p.eval_tasks;
  // Draw order (task, start, goal, yaw, joint noise) is fixed: the state after a seeded reset is
  // a function of the seed only.
  size_t ti = 0;
  if (mode == ResetMode::kEval && p.eval_order == EvalOrder::kCycle) {
    ti = static_cast<size_t>(eval_episodes_ % tasks.size());
  } else {
    ti = static_cast<size_t>(rng_.index(tasks.size()));
  }
  if (mode == ResetMode::kEval) ++eval_episodes_;
  const AntTask& t = tasks[ti];
  std::array<double, 2> start{};
  if (mode == ResetMode::kTrain && p.train_start == AntStart::kFree) {
    start = sample_free(maze_.bounds(), p.start_clearance, "start");
  } else {
    start[0] = rng_.uniform(t.start.x_min, t.start.x_max);
    start[1] = rng_.uniform(t.start.y_min, t.start.y_max);
  }
  if (mode == ResetMode::kEval || p.train_goal == AntGoal::kEvalGoal) {
    goal_ = sample_box(t.goal_low, t.goal_high);
  } else if (p.train_goal == AntGoal::kBox) {
    const Rect& g = p.train_goal_box;
    goal_ = sample_box({g.x_min, g.y_min}, {g.x_max, g.y_max});
  } else {
    Rect box = is_zero(p.train_goal_box) ? maze_.bounds() : p.train_goal_box;
    auto g = sample_free(box, p.goal_clearance, "goal");
    goal_ = {g[0], g[1]};
  }
  double yaw = 0;
  const bool turn = mode == ResetMode::kTrain && p.train_random_yaw;
  if (turn) yaw = rng_.uniform(-M_PI, M_PI);

  mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  const double n = p.joint_noise;
  for (int i = 0; i < kAntQpos; ++i) d->qpos[i] += rng_.uniform(-n, n);
  for (int i = 0; i < kAntQvel; ++i) d->qvel[i] += n * rng_.normal();
  d->qpos[0] = start[0];
  d->qpos[1] = start[1];
  mju_normalize4(d->qpos + 3);
  if (turn) {
    const mjtNum q_yaw[4] = {std::cos(0.5 * yaw), 0, 0, std::sin(0.5 * yaw)};
    mjtNum q[4];
    mju_mulQuat(q, q_yaw, d->qpos + 3);
    mju_copy4(d->qpos + 3, q);
  }
  mj_forward(m, d);
  steps_ = 0;
  started_ = true;
  return observe();
}

GoalObs AntMazeEnv::observe() const {
  const mjData* d = data_.get();
  GoalObs o;
  o.observation.resize(kObsDim);
  std::copy(d->qpos, d->qpos + kAntQpos, o.observation.begin());
  std::copy(d->qvel, d->qvel + kAntQvel, o.observation.begin() + kAntQpos);
  o.observation[kObsDim - 1] = kTimeScale * steps_;
  o.achieved_goal.assign(d->qpos, d->qpos + protocol_.goal_dim);
  o.desired_goal = goal_;
  return o;
}

StepResult AntMazeEnv::step(const Vec& action) {
  const std::string& name = protocol_.name;
  if (!started_) throw Error(name + ": step() before reset() (call reset first)");
  if (action.size() != static_cast<size_t>(kActDim)) {
    throw Error(name + ": action has " + std::to_string(action.size()) + " values, expected " +
                std::to_string(kActDim));
  }
  mjModel* m = model_.get();
  mjData* d = data_.get();
  for (int i = 0; i < kActDim; ++i) {
    double a = action[static_cast<size_t>(i)];
    // a NaN would propagate into the physics state and silently ruin the rest of the episode
    if (!std::isfinite(a)) throw Error(name + ": action[" + std::to_string(i) + "] is not finite");
    d->ctrl[i] = std::clamp(a, -1.0, 1.0);
  }
  int before[std::size(kFatalWarnings)];
  for (size_t w = 0; w < std::size(kFatalWarnings); ++w)
    before[w] = d->warning[kFatalWarnings[w]].number;
  for (int k = 0; k < kFrameSkip; ++k) mj_step(m, d);
  for (size_t w = 0; w < std::size(kFatalWarnings); ++w) {
    if (d->warning[kFatalWarnings[w]].number != before[w]) {
      throw Error(
          name + ": MuJoCo warning '" +
          std::string(mju_warningText(kFatalWarnings[w], d->warning[kFatalWarnings[w]].lastinfo)) +
          "' at episode step " + std::to_string(steps_ + 1) +
          " (the simulation is unstable; report the seed and actions)");
    }
  }
  ++steps_;

  StepResult r;
  r.obs = observe();
  double d2 = 0;
  for (int i = 0; i < protocol_.goal_dim; ++i) {
    double e = r.obs.achieved_goal[static_cast<size_t>(i)] - goal_[static_cast<size_t>(i)];
    d2 += e * e;
  }
  r.info.distance = std::sqrt(d2);
  r.info.is_success = r.info.distance <= protocol_.success_threshold;
  // The torso's own z axis in the world frame has z component (w^2 - x^2 - y^2 + z^2) / |q|^2
  // for its quaternion (w, x, y, z) = qpos[3:7]; below 0 the ant lies on its back.
  const double* q = d->qpos + 3;
  r.info.flipped = q[0] * q[0] + q[3] * q[3] < q[1] * q[1] + q[2] * q[2];
  r.reward = goal_reward(spec_, r.obs.achieved_goal.data(), r.obs.desired_goal.data());
  r.terminated = r.info.is_success;
  r.truncated = steps_ >= protocol_.max_episode_steps;
  return r;
}

std::string AntMazeEnv::rng_state() const { return env_rng_state(rng_, eval_episodes_); }

void AntMazeEnv::set_rng_state(const std::string& s) {
  parse_env_rng_state(s, protocol_.name, &rng_, &eval_episodes_);
}

}  // namespace dgrl
