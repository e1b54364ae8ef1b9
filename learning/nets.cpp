#include "learning/nets.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace dgrl {

torch::nn::Sequential make_mlp(int in, const std::vector<int>& hidden, int out) {
  torch::nn::Sequential seq;
  int prev = in;
  for (int h : hidden) {
    seq->push_back(torch::nn::Linear(prev, h));
    seq->push_back(torch::nn::ReLU());
    prev = h;
  }
  seq->push_back(torch::nn::Linear(prev, out));
  return seq;
}

namespace {

// y = W x + b, W row-major out x in. Eight independent partial sums per dot product, so the
// compiler vectorizes the loop without reassociating any one sum.
void affine_row(const float* __restrict w, const float* __restrict b, const float* __restrict x,
                int in, int out, float* __restrict y) {
  for (int o = 0; o < out; ++o, w += in) {
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int i = 0;
    for (; i + 8 <= in; i += 8)
      for (int l = 0; l < 8; ++l) acc[l] += w[i + l] * x[i + l];
    float sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for (; i < in; ++i) sum += w[i] * x[i];
    y[o] = sum + b[o];
  }
}

}  // namespace

void mlp_row(torch::nn::Sequential& net, const float* in, std::vector<float>* out) {
  std::vector<float> act, next;  // the current activation, and the next layer's output
  const float* cur = in;
  int width = -1;
  for (const auto& child : net->children()) {
    if (auto* lin = child->as<torch::nn::Linear>()) {
      const torch::Tensor& w = lin->weight;
      TORCH_CHECK(w.is_contiguous() && w.scalar_type() == torch::kFloat && lin->bias.defined(),
                  "mlp_row: a Linear layer with contiguous float weights and a bias");
      const int n_in = static_cast<int>(w.size(1)), n_out = static_cast<int>(w.size(0));
      TORCH_CHECK(width < 0 || width == n_in, "mlp_row: layer sizes do not chain");
      next.resize(static_cast<size_t>(n_out));
      affine_row(w.data_ptr<float>(), lin->bias.data_ptr<float>(), cur, n_in, n_out, next.data());
      act.swap(next);
      cur = act.data();
      width = n_out;
    } else if (child->as<torch::nn::ReLU>() && width >= 0) {
      for (float& v : act) v = v < 0.f ? 0.f : v;  // a NaN stays NaN, as in torch's relu
    } else {
      TORCH_CHECK(false, "mlp_row: only Linear and ReLU layers, Linear first (make_mlp's)");
    }
  }
  TORCH_CHECK(width >= 0, "mlp_row: a network without layers");
  out->swap(act);
}

void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  auto t = target.parameters();
  auto s = source.parameters();
  const float keep = static_cast<float>(1.0 - tau), take = static_cast<float>(tau);
  for (size_t i = 0; i < t.size(); ++i) {
    TORCH_CHECK(t[i].sizes() == s[i].sizes() && t[i].is_contiguous() && s[i].is_contiguous(),
                "soft_update: target and source parameters differ");
    float* __restrict dst = t[i].data_ptr<float>();
    const float* __restrict src = s[i].data_ptr<float>();
    for (int64_t j = 0, n = t[i].numel(); j < n; ++j) dst[j] = keep * dst[j] + take * src[j];
    t[i].unsafeGetTensorImpl()->bump_version();
  }
}

FrozenParams::FrozenParams(torch::nn::Module& m) {
  for (auto& p : m.parameters())
    if (p.requires_grad()) {
      p.requires_grad_(false);
      params_.push_back(p);
    }
}

FrozenParams::~FrozenParams() {
  for (auto& p : params_) p.requires_grad_(true);
}

void hard_update(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  auto t = target.parameters();
  auto s = source.parameters();
  for (size_t i = 0; i < t.size(); ++i) t[i].copy_(s[i]);
}

torch::Tensor to_tensor(const std::vector<float>& v, int rows, int cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat32).clone();
}

torch::Tensor to_tensor(const double* v, int rows, int cols) {
  return torch::from_blob(const_cast<double*>(v), {rows, cols}, torch::kFloat64)
      .to(torch::kFloat32);
}

void spec_normalizers(const EnvSpec& spec, torch::Tensor* goal_center, torch::Tensor* goal_half,
                      torch::Tensor* obs_offset, torch::Tensor* obs_scale) {
  const int gd = spec.goal_dim;
  std::vector<double> c(gd), h(gd);
  for (int k = 0; k < gd; ++k) {
    c[k] = 0.5 * (spec.goal_low[k] + spec.goal_high[k]);
    h[k] = std::max(1e-6, 0.5 * (spec.goal_high[k] - spec.goal_low[k]));
  }
  *goal_center = to_tensor(c.data(), 1, gd);
  *goal_half = to_tensor(h.data(), 1, gd);
  if (obs_offset) *obs_offset = to_tensor(spec.obs_offset.data(), 1, spec.obs_dim);
  if (obs_scale) *obs_scale = to_tensor(spec.obs_scale.data(), 1, spec.obs_dim);
}

bool all_finite(const torch::Tensor& t) { return torch::isfinite(t).all().item<bool>(); }

torch::Tensor action_indices(const torch::Tensor& actions, int num_actions,
                             const std::string& who) {
  auto idx = actions.round().to(torch::kLong);
  if (idx.min().item<int64_t>() < 0 || idx.max().item<int64_t>() >= num_actions)
    throw Error(who + ": a replayed action is not an index in [0, " + std::to_string(num_actions) +
                ") (the replay holds another env's actions)");
  return idx;
}

void save_module(torch::serialize::OutputArchive& ar, const std::string& key,
                 const torch::nn::Module& m) {
  torch::serialize::OutputArchive sub;
  m.save(sub);
  ar.write(key, sub);
}

namespace {
std::vector<std::pair<std::string, std::vector<int64_t>>> shapes_of(const torch::nn::Module& m) {
  std::vector<std::pair<std::string, std::vector<int64_t>>> out;
  for (const auto& p : m.named_parameters(true)) out.emplace_back(p.key(), p.value().sizes().vec());
  for (const auto& b : m.named_buffers(true)) out.emplace_back(b.key(), b.value().sizes().vec());
  return out;
}
}  // namespace

void load_module(torch::serialize::InputArchive& ar, const std::string& key, torch::nn::Module& m) {
  torch::serialize::InputArchive sub;
  ar.read(key, sub);
  // libtorch's Module::load gives a defined parameter whatever shape the archive holds
  // (Tensor::set_), so networks of another width would load without a word and fail later, or
  // not at all (a policy-only archive reaches no optimizer moments); the shapes are checked here.
  // A module that fails the check is left with the archive's shapes: a failed load is final.
  const auto before = shapes_of(m);
  m.load(sub);
  const auto after = shapes_of(m);
  for (size_t i = 0; i < before.size() && i < after.size(); ++i)
    if (before[i] != after[i]) {
      std::ostringstream msg;
      msg << "'" << key << "." << before[i].first << "' has shape "
          << c10::IntArrayRef(after[i].second) << " in the archive, "
          << c10::IntArrayRef(before[i].second) << " in this config";
      throw c10::Error({__func__, __FILE__, static_cast<uint32_t>(__LINE__)}, msg.str());
    }
}

std::string archive_bytes(torch::serialize::OutputArchive& ar) {
  std::ostringstream os;
  ar.save_to(os);
  return os.str();
}

void read_archive(const std::string& bytes, const std::string& source, const std::string& what,
                  const std::function<void(torch::serialize::InputArchive&)>& read) {
  try {
    torch::serialize::InputArchive ar;
    std::istringstream is(bytes);
    ar.load_from(is);
    read(ar);
  } catch (const c10::Error& e) {
    const std::string msg = e.what_without_backtrace();
    throw Error(source + ": " + what + " does not match this config (" +
                msg.substr(0, msg.find('\n')) + ")");
  }
}

torch::Tensor relative_obs_mask(const EnvSpec& spec, bool relative_goal) {
  auto mask = torch::ones({1, spec.obs_dim});
  if (!relative_goal) return mask;
  if (spec.achieved_in_obs < 0 || spec.achieved_in_obs + spec.goal_dim > spec.obs_dim)
    throw Error("low.relative_goal: " + spec.name +
                "'s observation does not hold its achieved goal; set low.relative_goal: false");
  mask.narrow(1, spec.achieved_in_obs, std::min(spec.goal_dim, 2)).zero_();
  return mask;
}

void save_relative_tag(torch::serialize::OutputArchive& ar, bool relative_goal) {
  ar.write("relative_goal", torch::tensor(static_cast<int64_t>(relative_goal ? 1 : 0)));
}

void check_relative_tag(torch::serialize::InputArchive& ar, bool relative_goal,
                        const std::string& source) {
  torch::Tensor rel;
  if (ar.try_read("relative_goal", rel) && (rel.item<int64_t>() == 1) != relative_goal)
    throw Error(source + ": learner state was trained with low.relative_goal=" +
                (relative_goal ? "false" : "true") + ", not " + (relative_goal ? "true" : "false"));
}

void check_actions_tag(torch::serialize::InputArchive& ar, const std::string& key,
                       const std::string& learner, int64_t actions, const std::string& source) {
  torch::Tensor tag;
  if (!ar.try_read(key, tag))
    throw Error(source + ": learner state is not " + learner +
                "; train with the low.algo it was saved with");
  if (tag.item<int64_t>() != actions)
    throw Error(source + ": learner state has " + std::to_string(tag.item<int64_t>()) +
                " actions, the env " + std::to_string(actions) + " (use the run's env)");
}

void save_discrete_head(torch::serialize::OutputArchive& ar, const std::string& key,
                        int64_t actions, bool policy_only, bool relative_goal) {
  ar.write(key, torch::tensor(actions));
  if (policy_only) ar.write("policy_only", torch::tensor(int64_t{1}));
  save_relative_tag(ar, relative_goal);
}

bool load_discrete_head(torch::serialize::InputArchive& ar, const std::string& key,
                        const std::string& learner, int64_t actions, bool relative_goal,
                        const std::string& source) {
  check_actions_tag(ar, key, learner, actions, source);
  torch::Tensor tag;
  const bool policy_only = ar.try_read("policy_only", tag);
  check_relative_tag(ar, relative_goal, source);
  return policy_only;
}

}  // namespace dgrl
