// AntMazeEnv's MJCF (build_mjcf: the HIRO ant, the maze's walls merged into boxes, blocks and
// chasms) and describe_protocol's one-line summary of a task; the env itself is ant_maze.cpp.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <sstream>

#include "core/error.h"
#include "envs/ant_maze.h"
#include "envs/ant_maze_detail.h"
#include "envs/mujoco_util.h"

namespace dgrl {
namespace {

using namespace ant_maze_detail;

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

void box_geom(std::ostringstream& x, const std::string& name, const Rect& r, double z0,
              double height, const char* rgba) {
  x << "    <geom name=\"" << name << "\" type=\"box\" pos=\"" << num(0.5 * (r.x_min + r.x_max))
    << " " << num(0.5 * (r.y_min + r.y_max)) << " " << num(z0 + 0.5 * height) << "\" size=\""
    << num(0.5 * (r.x_max - r.x_min)) << " " << num(0.5 * (r.y_max - r.y_min)) << " "
    << num(0.5 * height) << "\" contype=\"0\" conaffinity=\"3\" rgba=\"" << rgba << "\"/>\n";
}

}  // namespace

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

}  // namespace dgrl
