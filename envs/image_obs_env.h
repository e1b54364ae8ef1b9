#pragma once
// ImageObsEnv: a goal env whose observations carry a rendered frame (envs/renderer.h).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "envs/mujoco_env.h"

namespace dgrl {

class Renderer;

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
