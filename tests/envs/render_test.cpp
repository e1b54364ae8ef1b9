#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "core/error.h"
#include "core/rng.h"
#include "envs/gl_context.h"
#include "envs/image_obs_env.h"
#include "envs/png.h"
#include "envs/registry.h"
#include "envs/renderer.h"
#include "envs/vec_env.h"
#include "envs/video.h"
#include "test_util.h"

namespace dgrl {
namespace {

size_t distinct_colours(const std::vector<uint8_t>& rgb) {
  std::set<uint32_t> c;
  for (size_t i = 0; i + 2 < rgb.size(); i += 3)
    c.insert(uint32_t{rgb[i]} << 16 | uint32_t{rgb[i + 1]} << 8 | rgb[i + 2]);
  return c.size();
}

size_t differing_pixels(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  size_t n = 0;
  for (size_t i = 0; i + 2 < a.size() && i + 2 < b.size(); i += 3)
    n += a[i] != b[i] || a[i + 1] != b[i + 1] || a[i + 2] != b[i + 2];
  return n;
}

RenderSettings small(int w, int h, const std::string& camera = "top") {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.camera = camera;
  return s;
}

std::string temp_path(const std::string& name) {
  return testing::TempDir() + "dgrl_render_" + std::to_string(::getpid()) + "_" + name;
}

// Pixel of world (x, y) in a top frame of `maze` (the camera fits the wall-top plane; cell
// centres are far enough from edges for the small parallax not to matter).
std::array<int, 2> top_pixel(const MazeSpec& maze, double x, double y, int w, int h) {
  const Rect b = maze.bounds();
  const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
  const double half = 1.02 * std::max(0.5 * (b.y_max - b.y_min),
                                      0.5 * (b.x_max - b.x_min) * h / static_cast<double>(w));
  const int u = static_cast<int>(0.5 * w + (x - cx) / half * 0.5 * h);
  const int v = static_cast<int>(0.5 * h - (y - cy) / half * 0.5 * h);
  return {{u, v}};
}

std::array<int, 3> pixel(const std::vector<uint8_t>& rgb, int w, std::array<int, 2> uv) {
  const size_t i = (static_cast<size_t>(uv[1]) * w + uv[0]) * 3;
  return {{rgb[i], rgb[i + 1], rgb[i + 2]}};
}

TEST(Render, AntmazeFrameIsNotBlank) {
  auto env = make_env("antmaze");
  env->reset(0, ResetMode::kEval);
  Renderer r(small(64, 48));
  std::vector<uint8_t> f = r.render(*env);
  ASSERT_EQ(f.size(), 64u * 48 * 3);
  EXPECT_GT(distinct_colours(f), 20u);
  EXPECT_EQ(to_string(r.backend()), active_gl_backend());
}

TEST(Render, FrameDiffersWhenTheAntMoves) {
  auto env = make_env("antmaze");
  env->reset(0, ResetMode::kEval);
  auto* mj = dynamic_cast<MujocoEnv*>(env.get());
  ASSERT_NE(mj, nullptr);
  for (const char* camera : {"top", "track"}) {
    Renderer r(small(192, 192, camera));  // the ant is a few pixels in a small top frame
    std::vector<uint8_t> before = r.render(*env);
    mjData* d = mj->data();
    const double x0 = d->qpos[0];
    d->qpos[0] = x0 + 6.0;  // along the U's first corridor
    mj_forward(mj->model(), d);
    std::vector<uint8_t> after = r.render(*env);
    EXPECT_GT(differing_pixels(before, after), 20u) << camera;  // top: 30 measured
    d->qpos[0] = x0;
    mj_forward(mj->model(), d);
    EXPECT_EQ(differing_pixels(before, r.render(*env)), 0u) << camera << ": not deterministic";
  }
}

TEST(Render, TopCameraShowsWallsAndTheGoalMarker) {
  auto env = make_env("antmaze");
  env->reset(0, ResetMode::kEval);
  const MazeSpec& maze = *env->maze();
  const int w = 84, h = 84;
  Renderer r(small(w, h));
  auto* mj = dynamic_cast<MujocoEnv*>(env.get());
  const Vec goal = mj->desired_goal();
  ASSERT_EQ(goal.size(), 2u);
  std::vector<uint8_t> f = r.render(*env, {goal_marker(*env, goal, kGoalRgba)});
  // U-maze rows (row 0 = lowest y): "#####", "#S..#", "###.#", "#G..#", "#####".
  // walls are (0.4, 0.4, 0.5): bluish; the floor (0.85, 0.85, 0.8): not
  for (auto c : {std::array<int, 2>{{2, 1}}, {{2, 0}}, {{0, 2}}, {{4, 3}}}) {
    ASSERT_TRUE(maze.is_wall_cell(c[0], c[1]));
    auto p = maze.cell_center(c[0], c[1]);
    auto px = pixel(f, w, top_pixel(maze, p[0], p[1], w, h));
    EXPECT_GT(px[2], px[0] + 5) << "wall cell " << c[0] << "," << c[1];
  }
  for (auto c : {std::array<int, 2>{{2, 3}}, {{1, 2}}, {{3, 2}}}) {
    ASSERT_FALSE(maze.is_wall_cell(c[0], c[1]));
    auto p = maze.cell_center(c[0], c[1]);
    auto px = pixel(f, w, top_pixel(maze, p[0], p[1], w, h));
    EXPECT_GE(px[0] + 2, px[2]) << "free cell " << c[0] << "," << c[1];
  }
  // the goal (0, 16) is drawn green where it is, so +y is up in the frame
  auto g = pixel(f, w, top_pixel(maze, goal[0], goal[1], w, h));
  EXPECT_GT(g[1], g[0] + 40);
  EXPECT_GT(g[1], g[2] + 40);
  auto s = pixel(f, w, top_pixel(maze, 0, 0, w, h));  // the start: the ant, not green
  EXPECT_LT(s[1], s[0] + 20);
}

// The coarse floor grid (RenderSettings::plane_grid) is a speed-up that must not show.
TEST(Render, CoarseFloorGridLooksTheSame) {
  auto env = make_env("antmaze");
  env->reset(0, ResetMode::kEval);
  for (const char* camera : {"top", "track"}) {
    RenderSettings fine = small(64, 64, camera);
    fine.plane_grid = 0;  // the model's 0.1 m grid
    Renderer a(small(64, 64, camera)), b(fine);
    std::vector<uint8_t> fa = a.render(*env), fb = b.render(*env);
    ASSERT_EQ(fa.size(), fb.size());
    int worst = 0;
    double sum = 0;
    for (size_t i = 0; i < fa.size(); ++i) {
      worst = std::max(worst, std::abs(fa[i] - fb[i]));
      sum += std::abs(fa[i] - fb[i]);
    }
    EXPECT_LE(worst, 8) << camera;  // measured: top 0, track 5 (out of 255)
    EXPECT_LT(sum / fa.size(), 0.5) << camera;
  }
}

TEST(Render, PointMazeAndTrackCamera) {
  auto env = make_env("pointmaze-u");
  env->reset(0, ResetMode::kEval);
  Renderer r(small(40, 40, "track"));
  std::vector<uint8_t> f = r.render(*env);
  EXPECT_GT(distinct_colours(f), 10u);
  // the tracked point is in the middle of the frame: reddish (0.9, 0.3, 0.2)
  auto c = pixel(f, 40, {{20, 20}});
  EXPECT_GT(c[0], c[2] + 40);
}

TEST(Render, SeveralRenderersAndModelsInOneThread) {
  auto ant = make_env("antmaze");
  auto point = make_env("pointmaze-large");  // (pointmaze-u is antmaze's layout, scaled)
  ant->reset(0, ResetMode::kEval);
  point->reset(0, ResetMode::kEval);
  Renderer a(small(32, 32)), b(small(24, 16));
  std::vector<uint8_t> fa = a.render(*ant);
  std::vector<uint8_t> fb = b.render(*point);
  EXPECT_EQ(fb.size(), 24u * 16 * 3);
  EXPECT_EQ(differing_pixels(fa, a.render(*ant)), 0u);
  // one renderer switching models rebuilds its GL resources
  std::vector<uint8_t> fp = a.render(*point);
  EXPECT_GT(differing_pixels(fa, fp), 100u);
  EXPECT_EQ(differing_pixels(fa, a.render(*ant)), 0u);
}

TEST(Render, BadSettingsAndThreadsAreErrors) {
  EXPECT_NE(error_of([] { Renderer r(small(84, 84, "side")); }).find("valid: top, track"),
            std::string::npos);
  EXPECT_NE(error_of([] { Renderer r(small(0, 84)); }).find("1..4096"), std::string::npos);
  auto env = make_env("pointmaze-u");
  env->reset(0, ResetMode::kEval);
  Renderer r(small(16, 16));
  std::string msg;
  std::thread t([&] { msg = error_of([&] { r.render(*env); }); });
  t.join();
  EXPECT_NE(msg.find("one Renderer per thread"), std::string::npos) << msg;
  EXPECT_EQ(r.render(*env).size(), 16u * 16 * 3);
}

TEST(Render, MujocoGlValues) {
  const char* old = std::getenv("MUJOCO_GL");
  const std::string saved = old ? old : "";
  GlBackend b = GlBackend::kEgl;
  ::setenv("MUJOCO_GL", "glfw", 1);
  std::string msg = error_of([&] { requested_gl_backend(&b); });
  EXPECT_NE(msg.find("MUJOCO_GL='glfw'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("egl, osmesa"), std::string::npos) << msg;
  EXPECT_NE(error_of([] { Renderer r(small(8, 8)); }).find("MUJOCO_GL"), std::string::npos);
  ::setenv("MUJOCO_GL", "osmesa", 1);
  EXPECT_TRUE(requested_gl_backend(&b));
  EXPECT_EQ(b, GlBackend::kOsmesa);
  ::setenv("MUJOCO_GL", "egl", 1);
  EXPECT_TRUE(requested_gl_backend(&b));
  EXPECT_EQ(b, GlBackend::kEgl);
  ::setenv("MUJOCO_GL", "", 1);
  EXPECT_FALSE(requested_gl_backend(&b));
  if (old) {
    ::setenv("MUJOCO_GL", saved.c_str(), 1);
  } else {
    ::unsetenv("MUJOCO_GL");
  }
}

// MuJoCo binds GL once per process, so each backend is tried in a child process: this test
// binary run again with MUJOCO_GL set and only RenderChild.Probe selected.
std::string run_child(const std::string& backend) {
  const std::string out = temp_path("child_" + backend + ".txt");
  std::remove(out.c_str());
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n <= 0) return "fail: cannot find this test binary";
  exe[n] = 0;
  const std::string cmd = "MUJOCO_GL=" + backend + " DGRL_RENDER_CHILD_OUT='" + out + "' '" +
                          std::string(exe) + "' --gtest_filter=RenderChild.Probe > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  std::remove(out.c_str());
  if (line.empty()) return "fail: child exited with status " + std::to_string(rc);
  return line;
}

void expect_backend_works(const std::string& backend) {
  const std::string r = run_child(backend);
  if (r.rfind("unavailable", 0) == 0) GTEST_SKIP() << backend << " " << r;
  EXPECT_EQ(r.rfind("ok", 0), 0u) << backend << ": " << r;
}

TEST(RenderBackend, Egl) { expect_backend_works("egl"); }
TEST(RenderBackend, Osmesa) { expect_backend_works("osmesa"); }

TEST(RenderChild, Probe) {
  const char* out = std::getenv("DGRL_RENDER_CHILD_OUT");
  if (!out) GTEST_SKIP() << "runs only as the child process of the RenderBackend tests";
  std::ofstream f(out);
  try {
    auto env = make_env("antmaze");
    env->reset(0, ResetMode::kEval);
    std::unique_ptr<Renderer> r;
    try {
      r = std::make_unique<Renderer>(small(32, 32));
    } catch (const Error& e) {
      const std::string m = e.what();
      if (m.find("no GL backend works here") != std::string::npos) {
        f << "unavailable: " << m << "\n";
        return;
      }
      throw;
    }
    std::vector<uint8_t> frame = r->render(*env);
    const std::string want = std::getenv("MUJOCO_GL") ? std::getenv("MUJOCO_GL") : "";
    if (to_string(r->backend()) != want) {
      f << "fail: asked for " << want << ", got " << to_string(r->backend()) << "\n";
    } else if (distinct_colours(frame) < 10) {
      f << "fail: blank frame (" << distinct_colours(frame) << " colours)\n";
    } else {
      f << "ok " << distinct_colours(frame) << " colours\n";
    }
  } catch (const std::exception& e) {
    f << "fail: " << e.what() << "\n";
  }
}

TEST(Render, PngRoundTrip) {
  const int w = 7, h = 5;
  std::vector<uint8_t> rgb(w * h * 3);
  Rng rng(3);
  for (auto& v : rgb) v = static_cast<uint8_t>(rng.index(256));
  const std::string path = temp_path("round.png");
  write_png(path, rgb, w, h);
  int rw = 0, rh = 0;
  EXPECT_EQ(read_png(path, &rw, &rh), rgb);
  EXPECT_EQ(rw, w);
  EXPECT_EQ(rh, h);
  std::remove(path.c_str());
  EXPECT_NE(error_of([&] {
              write_png("/nonexistent_dir/x.png", rgb, w, h);
            }).find("/nonexistent_dir/x.png"),
            std::string::npos);
  EXPECT_NE(error_of([&] { write_png(path, rgb, w + 1, h); }).find("expected"), std::string::npos);
  EXPECT_NE(error_of([&] { read_png("/nonexistent_dir/x.png", &rw, &rh); }).find("cannot read"),
            std::string::npos);
}

TEST(Render, RenderedFramePngRoundTrip) {
  auto env = make_env("antmaze");
  env->reset(0, ResetMode::kEval);
  Renderer r(small(48, 32));
  std::vector<uint8_t> f = r.render(*env);
  const std::string path = temp_path("frame.png");
  write_png(path, f, 48, 32);
  int w = 0, h = 0;
  EXPECT_EQ(read_png(path, &w, &h), f);
  std::remove(path.c_str());
}

TEST(Render, VideoWriterMakesAnMp4) {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) GTEST_SKIP() << "no ffmpeg here";
  const std::string path = temp_path("clip.mp4");
  {
    VideoWriter v(path, 33, 31, 10);  // odd sizes are padded
    std::vector<uint8_t> frame(33 * 31 * 3);
    for (int i = 0; i < 5; ++i) {
      for (size_t k = 0; k < frame.size(); ++k) frame[k] = static_cast<uint8_t>(k * 7 + i * 40);
      v.write(frame);
    }
    EXPECT_NE(error_of([&] { v.write(std::vector<uint8_t>(10)); }).find("expected"),
              std::string::npos);
    v.close();
    EXPECT_EQ(v.frames(), 5);
  }
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  EXPECT_GT(static_cast<long>(f.tellg()), 200);
  std::ifstream log(path + ".ffmpeg.log");
  EXPECT_FALSE(log.good()) << "the log of a successful run is removed";
  std::remove(path.c_str());
  EXPECT_NE(
      error_of([] { VideoWriter v("/nonexistent_dir/x.mp4", 8, 8, 10); }).find("does not exist"),
      std::string::npos);
}

TEST(Render, ImageObsEnvAppendsTheFrame) {
  ImageObsSettings s;
  s.width = 20;
  s.height = 16;
  ImageObsEnv env(make_env("pointmaze-u"), s);
  auto plain = make_env("pointmaze-u");
  const int pixels = 20 * 16 * 3;
  EXPECT_EQ(env.spec().obs_dim, plain->spec().obs_dim + pixels);
  EXPECT_EQ(env.spec().obs_scale.size(), static_cast<size_t>(env.spec().obs_dim));
  EXPECT_EQ(env.spec().obs_offset.size(), static_cast<size_t>(env.spec().obs_dim));
  EXPECT_EQ(env.spec().goal_dim, plain->spec().goal_dim);
  GoalObs o = env.reset(5, ResetMode::kEval);
  GoalObs p = plain->reset(5, ResetMode::kEval);
  ASSERT_EQ(o.observation.size(), static_cast<size_t>(env.spec().obs_dim));
  for (size_t i = 0; i < p.observation.size(); ++i) EXPECT_EQ(o.observation[i], p.observation[i]);
  ASSERT_EQ(env.frame().size(), static_cast<size_t>(pixels));
  const size_t base = p.observation.size();
  for (int k = 0; k < pixels; ++k) {
    ASSERT_DOUBLE_EQ(o.observation[base + k], env.frame()[k] / 255.0);
  }
  EXPECT_GT(distinct_colours(env.frame()), 5u);
  StepResult r = env.step({1.0, 0.0});
  StepResult q = plain->step({1.0, 0.0});
  EXPECT_EQ(r.obs.observation.size(), static_cast<size_t>(env.spec().obs_dim));
  EXPECT_EQ(r.reward, q.reward);
  EXPECT_EQ(r.obs.achieved_goal, q.obs.achieved_goal);
  EXPECT_NE(error_of([] {
              ImageObsSettings bad;
              bad.camera = "side";
              ImageObsEnv e(make_env("pointmaze-u"), bad);
            }).find("valid: top, track"),
            std::string::npos);
}

// VecEnv steps each copy on the same thread every call, so each copy's renderer (made on its
// first frame) stays on its thread.
TEST(Render, ImageObsEnvInAVecEnvWithTwoThreads) {
  VecEnvSettings vs;
  vs.num_envs = 2;
  vs.num_threads = 2;
  ImageObsSettings s;
  s.width = 12;
  s.height = 12;
  VecEnv vec([&](int) { return std::make_unique<ImageObsEnv>(make_env("pointmaze-u"), s); }, vs);
  std::vector<GoalObs> o = vec.reset(1, ResetMode::kEval);
  ASSERT_EQ(o[1].observation.size(), static_cast<size_t>(vec.spec().obs_dim));
  for (int t = 0; t < 3; ++t) {
    const std::vector<VecStep>& r = vec.step(std::vector<double>(4, 0.5));
    for (const VecStep& v : r)
      EXPECT_EQ(v.next_obs().observation.size(), static_cast<size_t>(vec.spec().obs_dim));
  }
  auto& e1 = dynamic_cast<ImageObsEnv&>(vec.env(1));
  EXPECT_GT(distinct_colours(e1.frame()), 3u);
}

TEST(Render, MeasureRenderFps) {
  auto env = make_env("pointmaze-u");
  const double fps = measure_render_fps(*env, "top", 32, 32, 5);
  EXPECT_GT(fps, 0.5);
  EXPECT_NE(error_of([&] { measure_render_fps(*env, "top", 32, 32, 0); }).find("frames"),
            std::string::npos);
}

}  // namespace
}  // namespace dgrl
