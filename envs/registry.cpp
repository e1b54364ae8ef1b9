#include "envs/registry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

#include "core/error.h"
#include "envs/ant_gather.h"
#include "envs/ant_maze.h"
#include "envs/ant_tasks.h"
#include "envs/grid_tasks.h"
#include "envs/point_maze.h"
#include "envs/sawyer_push.h"

#ifndef DGRL_MAZE_DIR
#error "DGRL_MAZE_DIR must be defined by envs/CMakeLists.txt"
#endif

namespace dgrl {
namespace {

std::string valid_names() {
  std::string s;
  for (const auto& n : env_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

MazeSpec task_maze(const std::string& task, const EnvOptions& options) {
  return load_maze(options.maze_file.empty() ? maze_dir() + "/" + task + ".yaml"
                                             : options.maze_file);
}

// pointmaze-u's protocols, its default first (see make_pointmaze_u)
const std::vector<std::string>& pointmaze_u_protocols() {
  static const std::vector<std::string> names = {"hrac", "corridor", "holdout"};
  return names;
}

// HRAC's U-maze: start at the S cell's centre (0, 0), goal at the G cell's centre (0, 8).
// Taking both from the maze file keeps an overriding maze file meaningful. Protocols:
//   hrac      (default) training goals uniform over free space, eval from S to G
//   corridor  the same training goals; eval from the far end of G's row to five goals in the
//             G cell (its centre and 1 m off it diagonally), a straight run that a flat agent
//             can make: the in-distribution reference of holdout
//   holdout   corridor's eval, but no training goal in the G cell (the seed's Theorem 1: goals
//             from outside the training distribution). The G cell is a whole cell of the maze,
//             so every eval goal is at least 1 m from every goal trained on.
std::unique_ptr<GoalEnv> make_pointmaze_u(const EnvOptions& options) {
  MazeSpec maze = task_maze("pointmaze-u", options);
  if (maze.goal_cells.empty()) {
    throw Error(maze.source +
                ": pointmaze-u takes its eval goal from the first 'G' cell; "
                "the grid has none (mark one)");
  }
  const auto& names = pointmaze_u_protocols();
  const std::string& name = options.protocol.empty() ? names[0] : options.protocol;
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string valid;
    for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + n;
    throw Error("pointmaze-u: unknown protocol '" + name + "' (valid: " + valid +
                "; empty = " + names[0] + ")");
  }
  PointMazeProtocol p;
  p.name = "pointmaze-u";
  p.success_threshold = 0.5;
  p.max_episode_steps = 300;
  p.sparse_reward = true;
  const auto& g = maze.goal_cells[0];
  const auto gc = maze.cell_center(g[0], g[1]);
  if (name == "hrac") {
    p.eval_tasks = {{maze.cell_center(maze.start_cell[0], maze.start_cell[1]), gc}};
  } else {
    // the free cell of G's row farthest from G with free cells all the way between
    int far = g[1];
    for (int dir : {-1, 1})
      for (int c = g[1] + dir; c >= 0 && c < maze.cols() && !maze.is_wall_cell(g[0], c); c += dir)
        if (std::abs(c - g[1]) > std::abs(far - g[1])) far = c;
    if (far == g[1])
      throw Error(maze.source + ": pointmaze-u protocol " + name +
                  " needs a free cell beside the G cell in its row");
    const auto start = maze.cell_center(g[0], far);
    const double off = 0.25 * maze.cell_size;
    for (const auto& d :
         std::vector<std::array<double, 2>>{{0, 0}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}})
      p.eval_tasks.push_back({start, {{gc[0] + d[0] * off, gc[1] + d[1] * off}}});
    if (name == "holdout") {
      const double h = 0.5 * maze.cell_size;
      p.held_out_goals = {GoalBox{{gc[0] - h, gc[1] - h}, {gc[0] + h, gc[1] + h}}};
    }
  }
  return std::make_unique<PointMazeEnv>(std::move(maze), std::move(p));
}

// OGBench pointmaze-large-navigate: its five evaluation tasks (row, col) -> (row, col), success
// within 1.0 of the goal (OGBench's point threshold) and a 1000-step limit.
std::unique_ptr<GoalEnv> make_pointmaze_large(const EnvOptions& options) {
  MazeSpec maze = task_maze("pointmaze-large", options);
  const int cells[5][4] = {{1, 1, 7, 10}, {5, 4, 7, 1}, {7, 4, 1, 10}, {3, 8, 5, 4}, {1, 1, 5, 4}};
  PointMazeProtocol p;
  p.name = "pointmaze-large";
  p.success_threshold = 1.0;
  p.max_episode_steps = 1000;
  p.sparse_reward = true;
  for (const auto& c : cells) {
    for (int k : {0, 2}) {
      if (maze.is_wall_cell(c[k], c[k + 1])) {
        throw Error(maze.source + ": pointmaze-large task cell (" + std::to_string(c[k]) + ", " +
                    std::to_string(c[k + 1]) +
                    ") is a wall (the maze must keep OGBench's "
                    "large layout)");
      }
    }
    p.eval_tasks.push_back({maze.cell_center(c[0], c[1]), maze.cell_center(c[2], c[3])});
  }
  return std::make_unique<PointMazeEnv>(std::move(maze), std::move(p));
}

// The Ant tasks: maze file plus the per-task table of envs/ant_tasks.cpp (blocks, chasm and the
// named protocols).
std::unique_ptr<GoalEnv> make_ant(const std::string& name, const EnvOptions& options) {
  MazeSpec maze = task_maze(name, options);
  AntTaskSetup s = ant_task_setup(name, options.protocol, maze);
  return std::make_unique<AntMazeEnv>(std::move(maze), std::move(s.extras), std::move(s.protocol));
}

}  // namespace

std::unique_ptr<GoalEnv> make_env(const std::string& name, const EnvOptions& options) {
  const auto& ants = ant_task_names();
  if (std::find(ants.begin(), ants.end(), name) != ants.end()) return make_ant(name, options);
  const auto& grids = grid_task_names();
  if (std::find(grids.begin(), grids.end(), name) != grids.end())
    return make_grid_task(name, options);
  if (name == "antgather") {
    // HRAC's AntGather: its walled square is generated from the activity range (no maze file)
    // and it has one protocol (envs/ant_gather.h)
    if (!options.maze_file.empty() || !options.protocol.empty())
      throw Error("antgather: takes no maze file and no protocol (leave both empty)");
    return std::make_unique<AntGatherEnv>();
  }
  if (name == SawyerPushEnv::kName) {
    // RIS's visual push (envs/sawyer_push.h): its MJCF is generated, its protocols built in
    if (!options.maze_file.empty()) throw Error(name + ": takes no maze file (leave it empty)");
    SawyerPushSettings s;
    if (!options.protocol.empty()) s.protocol = options.protocol;
    return std::make_unique<SawyerPushEnv>(s);
  }
  if (name != "pointmaze-u" && name != "pointmaze-large")
    throw Error("unknown env '" + name + "' (valid: " + valid_names() + ")");
  if (name == "pointmaze-u") return make_pointmaze_u(options);
  if (!options.protocol.empty()) {
    throw Error(name + ": has a single protocol, got protocol '" + options.protocol +
                "' (leave it empty)");
  }
  return make_pointmaze_large(options);
}

std::vector<std::string> env_names() {
  std::vector<std::string> names = {"pointmaze-u", "pointmaze-large"};
  const auto& ants = ant_task_names();
  names.insert(names.end(), ants.begin(), ants.end());
  names.push_back("antgather");
  const auto& grids = grid_task_names();
  names.insert(names.end(), grids.begin(), grids.end());
  names.push_back(SawyerPushEnv::kName);
  return names;
}

std::vector<std::string> env_protocols(const std::string& name) {
  if (name == "pointmaze-u") return pointmaze_u_protocols();
  if (name == SawyerPushEnv::kName) return SawyerPushEnv::protocols();
  auto grid = grid_task_protocols(name);
  return grid.empty() ? ant_protocols(name) : grid;
}

std::string maze_dir() {
  const char* env = std::getenv("DGRL_MAZE_DIR");
  if (env != nullptr && env[0] != '\0') return env;
  return DGRL_MAZE_DIR;
}

}  // namespace dgrl
