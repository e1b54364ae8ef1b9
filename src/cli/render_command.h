#pragma once
// dgrl render and dgrl bench render (src/cli/render.cpp). Each returns the process exit code and
// throws dgrl::Error for bad input (main turns it into one line and exit code 2).
#include <cstdint>
#include <string>

namespace CLI {
class App;
}

namespace dgrl::cli {

// dgrl render ENV|RUN_DIR --out FILE.png|FILE.mp4 [--episodes N] [--camera top|track]
//             [--width W --height H] [--fps F] [--seed S] [--high-level graph|none]
// ENV (a task name, see dgrl envs): uniform random actions from Rng(seed), episodes from the
// task's evaluation start and goal (the first reset seeded with `seed`). RUN_DIR (a directory
// holding config.yaml): its latest checkpoint with Trainer::evaluate (the documented evaluation
// protocol, deterministic actions), the subgoal being chased drawn magenta when it differs from
// the goal. The goal is drawn green in both. A PNG is the state after the LAST step of the FIRST
// episode (so only that episode is run); an MP4 holds every step of `episodes` episodes (plus
// each episode's reset state for an ENV), at `fps` frames/s (0: real time, 1 / env step).
struct RenderCommand {
  std::string target;  // task name or run directory
  std::string out;     // FILE.png or FILE.mp4
  int episodes = 1;
  std::string camera = "top";  // top | track (envs/renderer.h RenderSettings)
  int width = 480, height = 480;
  double fps = 0;
  uint64_t seed = 0;
  std::string high_level;  // RUN_DIR only: graph | none; empty: the run's
};
int render(const RenderCommand& c);
// render() for a grid task (envs/grid_tasks.h, e.g. keychest): the same episodes and random
// policy (a uniform action index), pictures drawn in plain C++ (envs/grid_picture.h) at the
// largest whole cell size within --width x --height; --camera must be top.
int render_grid(const RenderCommand& c);

// dgrl bench render [--env antmaze] [--camera top] [--width 84 --height 84] [--frames 200]
// [--json]: frames/s of Renderer::render (envs/renderer.h measure_render_fps), with the backend.
struct BenchRenderCommand {
  std::string env = "antmaze";
  std::string camera = "top";
  int width = 84, height = 84;
  int frames = 200;
  bool json = false;
};
int bench_render(const BenchRenderCommand& c);

// Register the verbs (`render` on the app, `render` under `bench`) with their options bound to c.
CLI::App* add_render_command(CLI::App& app, RenderCommand& c);
CLI::App* add_bench_render_command(CLI::App& bench, BenchRenderCommand& c);

}  // namespace dgrl::cli
