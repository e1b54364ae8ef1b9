#include "envs/image_obs_env.h"

#include "core/error.h"
#include "envs/frame_checks.h"
#include "envs/renderer.h"

namespace dgrl {

ImageObsEnv::ImageObsEnv(std::unique_ptr<GoalEnv> inner, ImageObsSettings settings)
    : inner_(std::move(inner)), mj_(nullptr), settings_(std::move(settings)) {
  if (!inner_) throw Error("ImageObsEnv: the inner env is null");
  mj_ = dynamic_cast<MujocoEnv*>(inner_.get());
  if (!mj_) {
    throw Error("ImageObsEnv: env '" + inner_->spec().name +
                "' is not MuJoCo-based (image observations need a MujocoEnv)");
  }
  check_frame_size("ImageObsEnv " + inner_->spec().name, settings_.width, settings_.height);
  if (!valid_render_camera(settings_.camera)) {
    throw Error("ImageObsEnv: camera '" + settings_.camera + "' is unknown (valid: top, track, model:NAME)");
  }
  spec_ = inner_->spec();
  const int pixels = settings_.width * settings_.height * 3;
  spec_.obs_scale.resize(static_cast<size_t>(spec_.obs_dim), 1.0);
  spec_.obs_offset.resize(static_cast<size_t>(spec_.obs_dim), 0.0);
  spec_.obs_dim += pixels;
  spec_.obs_scale.resize(static_cast<size_t>(spec_.obs_dim), 0.5);
  spec_.obs_offset.resize(static_cast<size_t>(spec_.obs_dim), 0.5);
  spec_.protocol += "; observation + " + std::to_string(settings_.width) + "x" +
                    std::to_string(settings_.height) + " RGB " + settings_.camera +
                    "-camera frame (byte/255)" +
                    (settings_.draw_goal ? " with the goal drawn" : "");
}

ImageObsEnv::~ImageObsEnv() = default;

void ImageObsEnv::append_frame(Vec* observation) {
  if (!renderer_) {
    RenderSettings rs;
    rs.width = settings_.width;
    rs.height = settings_.height;
    rs.camera = settings_.camera;
    renderer_ = std::make_unique<Renderer>(rs);
  }
  std::vector<Marker> markers;
  if (settings_.draw_goal) markers.push_back(goal_marker(*inner_, mj_->desired_goal(), kGoalRgba));
  frame_ = renderer_->render(*inner_, markers);
  observation->reserve(observation->size() + frame_.size());
  for (uint8_t v : frame_) observation->push_back(v / 255.0);
}

GoalObs ImageObsEnv::reset(uint64_t seed, ResetMode mode) {
  GoalObs o = inner_->reset(seed, mode);
  append_frame(&o.observation);
  return o;
}

GoalObs ImageObsEnv::reset(ResetMode mode) {
  GoalObs o = inner_->reset(mode);
  append_frame(&o.observation);
  return o;
}

StepResult ImageObsEnv::step(const Vec& action) {
  StepResult r = inner_->step(action);
  append_frame(&r.obs.observation);
  return r;
}

void ImageObsEnv::compute_reward(const double* achieved, const double* desired, int n,
                                 double* out) const {
  inner_->compute_reward(achieved, desired, n, out);
}

}  // namespace dgrl
