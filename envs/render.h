#pragma once
// Headless offscreen rendering of the MuJoCo envs, PNG and MP4 output, and image observations.
//
// GL backends. MuJoCo 2.2.2 links no GL library; it fetches every GL function once per process
// (on the first mjr_makeContext) through whichever of eglGetProcAddress, OSMesaGetProcAddress or
// glXGetProcAddressARB it finds first among the loaded symbols. So this file links neither
// library: it dlopen()s the chosen one at run time, and one process renders with one backend.
//   egl     libEGL.so.1 on EGL_PLATFORM_SURFACELESS_MESA (no X or Wayland display needed; plain
//           eglGetDisplay(EGL_DEFAULT_DISPLAY) fails headless), a context without a surface.
//   osmesa  libOSMesa.so.8 (libosmesa6), Mesa's off-screen library.
// The backend is chosen when the first Renderer of the process is made: MUJOCO_GL=egl|osmesa
// names one (any other value is a dgrl::Error); unset or empty tries egl, then osmesa. A later
// Renderer asking for the other backend through MUJOCO_GL is a dgrl::Error. Both draw with Mesa's
// llvmpipe here (software GL; LP_NUM_THREADS sets its threads, default: all cores).
//
// Threads. A GL context is current in one thread at a time: a Renderer belongs to the thread
// that constructed it, and render() from another thread throws dgrl::Error. Make one Renderer per
// thread (ImageObsEnv makes its own on its first frame, in the thread that steps it). Several
// Renderers in one thread are fine: each render() makes its own context current. Destroy a
// Renderer in its own thread where possible: from another thread, EGL deletes the context once no
// thread has it current, and an OSMesa context is leaked rather than freed under its thread.
//
// Cost. MuJoCo's default offscreen settings (4096^2 shadow map, 4x multisampling, 640x480
// buffer) cost about 5x in software GL, so by default shadows, reflections, skybox and
// multisampling are off, the offscreen buffer is the frame's size and the floor is drawn with few
// quads (RenderSettings::plane_grid).
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "envs/mujoco_env.h"

namespace dgrl {

enum class GlBackend { kEgl, kOsmesa };
std::string to_string(GlBackend b);  // "egl" | "osmesa"

// MUJOCO_GL as a backend: false (auto) when unset or empty; throws dgrl::Error naming the
// variable and its valid values for anything else.
bool requested_gl_backend(GlBackend* out);
// The process's backend once a Renderer was made, else an empty string.
std::string active_gl_backend();

struct RenderSettings {
  int width = 480;   // pixels, 1..4096
  int height = 480;  // pixels, 1..4096
  // "top": looking straight down at the maze, +x right and +y up, fitted to the floor and the
  //        wall tops (the whole maze in view whatever the aspect);
  // "track": follows the agent body (MujocoEnv::agent_body, or body 1 for a bare model) from
  //        behind (-y) and above, at track_elevation degrees, aimed at its centre of mass (no
  //        smoothing: a frame depends on the current state only).
  std::string camera = "top";
  double track_distance = 0;     // metres from the agent; 0: 8x the agent's size, at least 4
  double track_elevation = -50;  // degrees (negative: looking down)
  bool shadows = false;          // shadow mapping (the model's shadowsize; slow in software GL)
  bool multisample = false;      // 4x multisampling of the offscreen buffer
  // Finite planes (the maze floor) are drawn with at most this many quads along their longer
  // side, not at the model's grid spacing (0.1 m: 400 quads a side in antmaze, about 5x the
  // frame time). Under directional light pixels change by a few levels of 255 at most.
  // 0: the model's spacing.
  int plane_grid = 10;
};

// A coloured sphere added to the scene on top of the model's geoms (goals, subgoals).
struct Marker {
  std::array<double, 3> pos{{0, 0, 0}};  // world coordinates
  double radius = 0.25;                  // metres
  std::array<float, 4> rgba{{0.1f, 0.8f, 0.1f, 1.0f}};
};
// Marker colours of dgrl render: the episode's goal green, the chased subgoal magenta.
inline constexpr std::array<float, 4> kGoalRgba{{0.1f, 0.8f, 0.1f, 1.0f}};
inline constexpr std::array<float, 4> kSubgoalRgba{{0.9f, 0.15f, 0.9f, 1.0f}};
// A marker for a goal-space point of `env` (world units): a 2-D goal is drawn at the agent body's
// current height, a 3-D one where it is. Radius: 0.12 x the maze's cell size (0.3 m without a
// maze); subgoals (subgoal = true) 0.75 of that.
Marker goal_marker(const GoalEnv& env, const Vec& goal, const std::array<float, 4>& rgba,
                   bool subgoal = false);

class Renderer {
 public:
  // Creates the GL context (choosing the process's backend if none is yet, see above). Throws
  // dgrl::Error for bad settings (size, camera name), a bad MUJOCO_GL or when no backend works.
  explicit Renderer(RenderSettings settings = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // One RGB frame of the model in the state `data` (positions must be current: after mj_step or
  // mj_forward), markers added: width * height * 3 bytes, rows top-down. track_body: the body the
  // "track" camera follows (-1: body 1). The GL resources follow the model: a call with another
  // model rebuilds them (about 0.1 s).
  std::vector<uint8_t> render(const mjModel_* model, mjData_* data,
                              const std::vector<Marker>& markers = {}, int track_body = -1);
  // The same for a MuJoCo-based env (throws dgrl::Error if `env` is not a MujocoEnv).
  std::vector<uint8_t> render(GoalEnv& env, const std::vector<Marker>& markers = {});

  const RenderSettings& settings() const { return settings_; }
  int width() const { return settings_.width; }
  int height() const { return settings_.height; }
  GlBackend backend() const;

 private:
  struct Impl;
  RenderSettings settings_;
  std::unique_ptr<Impl> impl_;
};

// The model and positions of a MuJoCo env at one moment, to render that moment later (e.g. the
// last state of an episode whose env is gone by then). capture() copies the model when it first
// sees it and qpos and mocap poses every call (cheap enough for every step).
class StateSnapshot {
 public:
  StateSnapshot();
  ~StateSnapshot();
  StateSnapshot(const StateSnapshot&) = delete;
  StateSnapshot& operator=(const StateSnapshot&) = delete;

  // Throws dgrl::Error if `env` is not a MujocoEnv.
  void capture(const GoalEnv& env, std::vector<Marker> markers = {});
  bool empty() const;
  // The captured state (positions recomputed with mj_forward) and markers.
  std::vector<uint8_t> render(Renderer& renderer);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Frames per second of Renderer::render for `env` (reset to its evaluation start, stepped with
// seeded uniform random actions between frames; the steps are not timed), after 5 untimed
// warm-up frames. Context creation is not timed either.
double measure_render_fps(GoalEnv& env, const std::string& camera, int width, int height,
                          int frames);

// 8-bit RGB PNG through libpng; throws dgrl::Error naming the path on failure.
void write_png(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height);
// Reads any PNG as 8-bit RGB (rows top-down); throws dgrl::Error naming the path on failure.
std::vector<uint8_t> read_png(const std::string& path, int* width, int* height);

// An MP4 written by an ffmpeg child process fed raw RGB frames through a pipe:
//   ffmpeg -y -f rawvideo -pix_fmt rgb24 -s WxH -r FPS -i - -pix_fmt yuv420p -vcodec CODEC OUT
// CODEC is libx264 when this ffmpeg has it, else mpeg4. Odd sizes are padded by one pixel
// (yuv420p needs even ones). ffmpeg's messages go to OUT.ffmpeg.log, removed after a success.
// SIGPIPE is ignored while the writer is open (a dying ffmpeg is then an error, not a kill).
class VideoWriter {
 public:
  // Throws dgrl::Error if ffmpeg is not on PATH (with the fix: apt-get install ffmpeg) or does
  // not start.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();  // closes; errors are dropped (call close() to see them)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // width * height * 3 bytes, rows top-down.
  void write(const std::vector<uint8_t>& rgb);
  // Waits for ffmpeg; throws dgrl::Error with its last message if it failed. Idempotent.
  void close();
  int frames() const { return frames_; }
  const std::string& codec() const { return codec_; }

 private:
  std::string path_, log_, codec_;
  int width_, height_;
  int frames_ = 0;
  std::FILE* pipe_ = nullptr;
};

// Image observations, for the visual tasks: a GoalEnv wrapper whose observation is the inner
// env's observation followed by a width x height RGB frame of the inner env after the reset or
// step, as width * height * 3 values byte / 255 in [0, 1] (row-major HWC, rows top-down, RGB).
// spec().obs_dim grows by that many; obs_offset / obs_scale are 0.5 / 0.5 for the pixels, so the
// normalized pixels lie in [-1, 1]. Goals, rewards, protocol, maze and RNG state are the inner
// env's. The frame is rendered without markers unless draw_goal. frame() holds the last frame as
// bytes. The Renderer is made on the first frame, in the thread that resets or steps.
struct ImageObsSettings {
  int width = 84;
  int height = 84;
  std::string camera = "top";  // "top" | "track" (see RenderSettings)
  bool draw_goal = false;      // draw the desired goal as a marker in the frames
};

class ImageObsEnv : public GoalEnv, public MujocoEnv {
 public:
  // Throws dgrl::Error if `inner` is null or not a MujocoEnv, or the settings are bad.
  explicit ImageObsEnv(std::unique_ptr<GoalEnv> inner, ImageObsSettings settings = {});
  ~ImageObsEnv() override;

  const EnvSpec& spec() const override { return spec_; }
  GoalObs reset(uint64_t seed, ResetMode mode) override;
  GoalObs reset(ResetMode mode) override;
  StepResult step(const Vec& action) override;
  void compute_reward(const double* achieved, const double* desired, int n,
                      double* out) const override;
  const MazeSpec* maze() const override { return inner_->maze(); }
  MapFeatures map_features() const override { return inner_->map_features(); }
  std::string mjcf() const override { return inner_->mjcf(); }
  std::string rng_state() const override { return inner_->rng_state(); }
  void set_rng_state(const std::string& s) override { inner_->set_rng_state(s); }

  const mjModel_* model() const override { return mj_->model(); }
  mjData_* data() override { return mj_->data(); }
  const mjData_* data() const override { return static_cast<const MujocoEnv*>(mj_)->data(); }
  std::string agent_body() const override { return mj_->agent_body(); }
  Vec desired_goal() const override { return mj_->desired_goal(); }
  double dt() const override { return mj_->dt(); }

  // The last frame (width * height * 3 bytes), empty before the first reset.
  const std::vector<uint8_t>& frame() const { return frame_; }
  GoalEnv& inner() { return *inner_; }
  const ImageObsSettings& settings() const { return settings_; }

 private:
  void append_frame(Vec* observation);

  std::unique_ptr<GoalEnv> inner_;
  MujocoEnv* mj_;
  ImageObsSettings settings_;
  EnvSpec spec_;
  std::unique_ptr<Renderer> renderer_;
  std::vector<uint8_t> frame_;
};

}  // namespace dgrl
