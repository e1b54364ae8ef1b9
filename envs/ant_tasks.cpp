#include "envs/ant_tasks.h"

#include <algorithm>
#include <functional>
#include <map>

#include "core/error.h"

namespace dgrl {
namespace {

// A start box of +-n around a point: HRAC's reset noise U(-0.1, 0.1) on the torso x, y
// (ant.py reset_model) for single-start tasks.
Rect around(double x, double y, double n) { return {x - n, y - n, x + n, y + n}; }

AntTask fixed(const Rect& start, const Vec& goal) { return {start, goal, goal}; }

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The centre of a cell the protocol needs; the maze file must keep it free.
std::array<double, 2> free_center(const MazeSpec& maze, const std::string& task, int row, int col) {
  if (maze.is_wall_cell(row, col)) {
    throw Error(maze.source + ": " + task + " needs cell (" + std::to_string(row) + ", " +
                std::to_string(col) +
                ") free (a start or goal of its protocol); "
                "the maze must keep the task's layout");
  }
  return maze.cell_center(row, col);
}

const char* const kHracSource = "HRAC envs/__init__.py, maze_env.py, maze_env_utils.py";
const char* const kHracDense =
    "HRAC counts success at distance < 5, ends evaluation episodes at the first success but "
    "not training episodes (train.end_on_success=false matches it)";

AntMazeProtocol hrac_base(const std::string& name) {
  AntMazeProtocol p;
  p.name = name;
  p.variant = "hrac";
  p.source = kHracSource;
  p.max_episode_steps = 500;  // HRAC EnvWithGoal: count >= 500; seed appendix C.5
  p.joint_noise = 0.1;
  p.train_start = AntStart::kEvalStart;
  return p;
}

// ---- HRAC's manipulation/navigation suite (anchors §2.2, seed appendix C.5) ----

AntTaskSetup antmaze(const std::string& variant, const MazeSpec&) {
  AntTaskSetup s;
  AntMazeProtocol& p = s.protocol;
  if (variant == "hrac") {
    p = hrac_base("antmaze");
    p.success_threshold = 5.0;
    p.sparse_reward = false;
    p.eval_tasks = {fixed(around(0, 0, 0.1), {0.0, 16.0})};
    p.train_goal = AntGoal::kBox;  // uniform in [-4, 20]^2, walls included, as HRAC samples
    p.train_goal_box = {-4, -4, 20, 20};
    p.note = kHracDense;
  } else {  // "dhrl"
    p.name = "antmaze";
    p.variant = "dhrl";
    p.source = "DHRL envs/antenv/__init__.py";
    p.success_threshold = 0.5;
    p.sparse_reward = true;
    p.max_episode_steps = 600;  // DHRL AntMaze max_steps
    p.joint_noise = 0.1;
    p.eval_tasks = {fixed(around(0, 0, 0.1), {0.0, 16.0})};
    p.train_start = AntStart::kEvalStart;
    // DHRL's rand_goal: uniform in [-4, 20]^2, rejecting x < 12 and 4 < y < 12, which is exactly
    // the inner wall (cells (2, 1), (2, 2)): free space without clearance.
    p.train_goal = AntGoal::kFree;
    p.train_goal_box = {-4, -4, 20, 20};
    p.goal_clearance = 0.0;
    p.note =
        "DHRL's sparse reward uses 0.5; its logged is_success uses distance <= 5 (protocol "
        "'hrac' has that threshold)";
  }
  return s;
}

AntTaskSetup antmaze_sparse(const std::string&, const MazeSpec& maze) {
  AntTaskSetup s;
  AntMazeProtocol& p = s.protocol;
  p = hrac_base("antmaze-sparse");
  p.success_threshold = 1.0;
  p.sparse_reward = true;
  // HRAC's start cells ('r' in Maze2) are every free cell but (4, 1) and (5, 1); each reset
  // (training and evaluation) puts the torso at a random one's centre (set_xy, no xy noise).
  for (const auto& c : maze.free_cells()) {
    if ((c[0] == 4 || c[0] == 5) && c[1] == 1) continue;
    auto ctr = maze.cell_center(c[0], c[1]);
    p.eval_tasks.push_back(fixed(around(ctr[0], ctr[1], 0.0), {2.0, 9.0}));
  }
  p.eval_order = EvalOrder::kRandom;
  p.train_goal = AntGoal::kEvalGoal;
  p.note =
      "HRAC's reward is +1 within distance 1 else 0 and its desired_goal is None (the fixed goal "
      "is hidden); here 0/-1 and desired_goal = (2, 9); episodes end at success (HRAC: at the "
      "next multiple of 10 steps)";
  return s;
}

AntTaskSetup antpush(const std::string&, const MazeSpec&) {
  AntTaskSetup s;
  // HRAC's Move.XY block at cell (2, 2), centre (0, 8): unlimited slide joints in x and y.
  s.extras.blocks = {{{{2, 2}}, true, true, false}};
  AntMazeProtocol& p = s.protocol;
  p = hrac_base("antpush");
  p.success_threshold = 5.0;
  p.sparse_reward = false;
  p.eval_tasks = {fixed(around(0, 0, 0.1), {0.0, 19.0})};
  p.train_goal = AntGoal::kEvalGoal;  // HRAC trains on the fixed goal too
  p.note = kHracDense;
  return s;
}

AntTaskSetup antfall(const std::string&, const MazeSpec& maze) {
  AntTaskSetup s;
  // HRAC's Move.YZ block at cell (2, 2), centre (8, 8), and the chasm row 3; the maze is raised
  // by maze_height * scaling = 0.5 * 8.
  s.extras.blocks = {{{{2, 2}}, false, true, true}};
  s.extras.chasm_cells = {{{3, 1}}, {{3, 2}}};
  s.extras.platform_height = 0.5 * maze.cell_size;
  AntMazeProtocol& p = s.protocol;
  p = hrac_base("antfall");
  p.goal_dim = 3;
  p.success_threshold = 5.0;
  p.sparse_reward = false;
  p.eval_tasks = {fixed(around(0, 0, 0.1), {0.0, 27.0, 4.5})};
  p.train_goal = AntGoal::kEvalGoal;
  p.note = std::string(kHracDense) + "; reward and success use (x, y, z)";
  return s;
}

// ---- RIS's ant navigation mazes (anchors §3.2, seed appendix C.6) ----

AntTaskSetup ris(const std::string& name, const Rect& start, const Rect& goal) {
  AntTaskSetup s;
  AntMazeProtocol& p = s.protocol;
  p.name = name;
  p.variant = "ris";
  p.source = "RIS multiworld ant_maze.py, train_ant.py";
  p.success_threshold = 0.5;
  p.sparse_reward = true;
  p.max_episode_steps = 600;
  p.eval_tasks = {{start, {goal.x_min, goal.y_min}, {goal.x_max, goal.y_max}}};
  p.train_start = AntStart::kFree;
  p.train_goal = AntGoal::kFree;
  p.start_clearance = 0.75;  // RIS inflates walls by the ant's radius 0.75 for sampling
  p.goal_clearance = 0.75;
  p.train_random_yaw = true;  // uniform_pos_and_rot
  p.joint_noise = 0.1;
  p.note =
      "RIS observes 31-d states (Euler angles with sin/cos) and uses the multiworld ant "
      "(gear10_dt3); this env keeps the HIRO ant and HRAC's 30-d observation; the reset joint "
      "noise is HRAC's (RIS's is not in the anchors)";
  return s;
}

// ---- OGBench's locomotion mazes (anchors §5) ----

AntTaskSetup ogbench(const std::string& name, const MazeSpec& maze, const int (&cells)[5][4]) {
  AntTaskSetup s;
  AntMazeProtocol& p = s.protocol;
  p.name = name;
  p.variant = "ogbench";
  p.source = "OGBench locomaze/maze.py, __init__.py";
  p.success_threshold = 0.5;
  p.sparse_reward = true;
  p.max_episode_steps = 1000;
  for (const auto& c : cells) {
    auto a = free_center(maze, name, c[0], c[1]);
    auto g = free_center(maze, name, c[2], c[3]);
    // OGBench's start/goal noise is not in the anchors: start +-0.1, goal at the cell centre
    // (as this project's pointmaze-large).
    p.eval_tasks.push_back(fixed(around(a[0], a[1], 0.1), {g[0], g[1]}));
  }
  p.eval_order = EvalOrder::kCycle;
  p.train_start = AntStart::kFree;
  p.train_goal = AntGoal::kFree;
  p.start_clearance = 0.75;
  p.goal_clearance = 0.75;
  p.joint_noise = 0.1;
  p.note =
      "OGBench is offline (datasets); training starts and goals uniform over free space "
      "(clearance 0.75) are this project's online choice";
  return s;
}

// ---- DHRL's AntMazeComplex (anchors §4.4; goals from DHRL envs/antenv/__init__.py) ----

AntTaskSetup antmaze_complex(const std::string& variant, const MazeSpec&) {
  AntTaskSetup s;
  AntMazeProtocol& p = s.protocol;
  p.name = "antmaze-complex";
  p.variant = variant;
  p.source = "DHRL envs/antenv/__init__.py, scripts/AntMazeComplex.sh";
  p.success_threshold = variant == "dhrl" ? 0.5 : 5.0;
  p.sparse_reward = true;
  p.max_episode_steps = 2000;
  // DHRL draws one of these four at random per evaluation episode; cycling covers them equally.
  for (const Vec& g : {Vec{40, 8}, Vec{16, 48}, Vec{40, 48}, Vec{16, 32}})
    p.eval_tasks.push_back(fixed(around(0, 0, 0.1), g));
  p.eval_order = EvalOrder::kCycle;
  p.train_start = AntStart::kEvalStart;
  // DHRL's rand_goal: uniform over the free cells' rectangles (no clearance).
  p.train_goal = AntGoal::kFree;
  p.goal_clearance = 0.0;
  p.joint_noise = 0.1;
  p.note = variant == "dhrl"
               ? "DHRL's sparse reward uses 0.5; its logged is_success uses distance <= 5 "
                 "(protocol 'dhrl-success5')"
               : "DHRL's logged is_success threshold; its sparse reward uses 0.5 (protocol "
                 "'dhrl')";
  return s;
}

struct TaskEntry {
  std::vector<std::string> protocols;  // default first
  std::function<AntTaskSetup(const std::string&, const MazeSpec&)> make;
};

const std::map<std::string, TaskEntry>& table() {
  // OGBench evaluation tasks (row, col) -> (row, col).
  static const int kMedium[5][4] = {
      {1, 1, 6, 6}, {6, 1, 1, 6}, {5, 3, 4, 2}, {6, 5, 6, 1}, {2, 6, 1, 1}};
  static const int kLarge[5][4] = {
      {1, 1, 7, 10}, {5, 4, 7, 1}, {7, 4, 1, 10}, {3, 8, 5, 4}, {1, 1, 5, 4}};
  static const int kGiant[5][4] = {
      {1, 1, 10, 14}, {1, 14, 10, 1}, {8, 14, 1, 1}, {8, 3, 5, 12}, {5, 9, 3, 8}};
  static const std::map<std::string, TaskEntry> t = {
      {"antmaze", {{"hrac", "dhrl"}, antmaze}},
      {"antmaze-sparse", {{"hrac"}, antmaze_sparse}},
      {"antpush", {{"hrac"}, antpush}},
      {"antfall", {{"hrac"}, antfall}},
      {"ant-u",
       {{"ris"},
        [](const std::string&, const MazeSpec&) {
          return ris("ant-u", {-2.5, 7.25, -2.0, 7.75}, {2.0, 7.25, 2.5, 7.75});
        }}},
      {"ant-s",
       {{"ris"},
        [](const std::string&, const MazeSpec&) {
          return ris("ant-s", {-4.75, 4.25, -4.25, 4.75}, {4.25, -4.75, 4.75, -4.25});
        }}},
      {"ant-pi",
       {{"ris"},
        [](const std::string&, const MazeSpec&) {
          return ris("ant-pi", {-2.5, 6.25, -2.0, 6.75}, {2.0, 6.25, 2.5, 6.75});
        }}},
      {"ant-omega",
       {{"ris"},
        [](const std::string&, const MazeSpec&) {
          return ris("ant-omega", {-2.5, -6.75, -2.0, -6.25}, {2.0, -6.75, 2.5, -6.25});
        }}},
      {"antmaze-medium",
       {{"ogbench"},
        [](const std::string&, const MazeSpec& m) {
          return ogbench("antmaze-medium", m, kMedium);
        }}},
      {"antmaze-large",
       {{"ogbench"},
        [](const std::string&, const MazeSpec& m) { return ogbench("antmaze-large", m, kLarge); }}},
      {"antmaze-giant",
       {{"ogbench"},
        [](const std::string&, const MazeSpec& m) { return ogbench("antmaze-giant", m, kGiant); }}},
      {"antmaze-complex", {{"dhrl", "dhrl-success5"}, antmaze_complex}},
  };
  return t;
}

}  // namespace

const std::vector<std::string>& ant_task_names() {
  static const std::vector<std::string> names = {
      "antmaze",        "antmaze-sparse", "antpush",       "antfall",
      "ant-u",          "ant-s",          "ant-pi",        "ant-omega",
      "antmaze-medium", "antmaze-large",  "antmaze-giant", "antmaze-complex"};
  return names;
}

std::vector<std::string> ant_protocols(const std::string& task) {
  auto it = table().find(task);
  return it == table().end() ? std::vector<std::string>{} : it->second.protocols;
}

AntTaskSetup ant_task_setup(const std::string& task, const std::string& protocol,
                            const MazeSpec& maze) {
  auto it = table().find(task);
  if (it == table().end())
    throw Error("unknown Ant task '" + task + "' (valid: " + joined(ant_task_names()) + ")");
  const auto& ps = it->second.protocols;
  const std::string variant = protocol.empty() ? ps.front() : protocol;
  if (std::find(ps.begin(), ps.end(), variant) == ps.end()) {
    throw Error(task + ": unknown protocol '" + protocol + "' (valid: " + joined(ps) +
                "; empty = " + ps.front() + ")");
  }
  return it->second.make(variant, maze);
}

}  // namespace dgrl
