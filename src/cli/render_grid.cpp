// dgrl render for the grid tasks (envs/grid_tasks.h): pictures drawn in plain C++ (no GL).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/error.h"
#include "core/rng.h"
#include "envs/grid_picture.h"
#include "envs/png.h"
#include "envs/registry.h"
#include "envs/video.h"
#include "render_command.h"

namespace dgrl::cli {
namespace {

bool ends_with_ci(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i])
      return false;
  return true;
}

}  // namespace

int render_grid(const RenderCommand& c) {
  if (!c.high_level.empty())
    throw Error("command line: --high-level is for a RUN_DIR; a task renders a random policy");
  if (c.camera != "top")
    throw Error("command line: --camera " + c.camera + ": task '" + c.target +
                "' is a grid drawn top-down only (use --camera top)");
  auto env = make_env(c.target);
  auto* grid = dynamic_cast<GridPictureEnv*>(env.get());
  const EnvSpec& spec = env->spec();
  if (!grid || spec.num_actions <= 0)
    throw Error("dgrl render: task '" + c.target + "' is not a grid task");
  const bool png = ends_with_ci(c.out, ".png");
  const int episodes = png ? 1 : c.episodes;
  env->reset(c.seed, ResetMode::kEval);
  // the largest whole cell size that fits --width x --height
  const Picture unit = grid->picture(1);
  const int cell_px = std::clamp(std::min(c.width / unit.width, c.height / unit.height), 1, 64);
  std::unique_ptr<VideoWriter> video;
  Picture last;
  int frames = 0;
  auto add = [&] {
    last = grid->picture(cell_px);
    ++frames;
    if (png) return;
    if (!video) {
      const double fps = c.fps > 0 ? c.fps : 1.0 / grid->frame_seconds();
      video = std::make_unique<VideoWriter>(c.out, last.width, last.height, fps);
    }
    video->write(last.rgb);
  };
  Rng rng(c.seed);
  int successes = 0;
  for (int ep = 0; ep < episodes; ++ep) {
    if (ep > 0) env->reset(ResetMode::kEval);
    if (!png) add();
    for (;;) {
      StepResult s = env->step({static_cast<double>(rng.index(spec.num_actions))});
      add();
      if (s.terminated || s.truncated) {
        successes += s.info.is_success;
        break;
      }
    }
  }
  std::string what;
  if (png) {
    write_png(c.out, last.rgb, last.width, last.height);
    what = "1 frame";
  } else {
    video->close();
    what = std::to_string(frames) + " frames (" + video->codec() + ")";
  }
  std::printf(
      "wrote %s: %s %dx%d (%d px per cell, drawn top-down without GL); task %s (uniform random "
      "actions, seed %llu): %d/%d successes\n",
      c.out.c_str(), what.c_str(), last.width, last.height, cell_px, c.target.c_str(),
      static_cast<unsigned long long>(c.seed), successes, episodes);
  return 0;
}

}  // namespace dgrl::cli
