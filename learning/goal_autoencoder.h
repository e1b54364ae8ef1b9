#pragma once
// GoalAutoencoder: DGRL's goal bottleneck, and TorchGoalQuantizer, the GoalQuantizer
// (learning/goal_quantizer.h) over it that the agent owns and the low-level learners (TD3Agent,
// RISAgent) train. Torch header: included by learning/*.cpp and tests only.
//
// Goals in world units are normalized to gn = (g - center) / half by the learner; the encoder
// (an MLP) maps gn to z in R^{G*d}, the FactorizedVQ quantizes z group by group, and the decoder
// (an MLP) maps the quantized z_q back to normalized goal space. One Adam moves the encoder and
// the decoder on reconstruction + commitment (plus whatever the learner adds, such as the
// critic's gradient through z_q); the codebooks move by their EMA step only.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "core/code_tuple.h"
#include "core/goal_env.h"
#include "core/rng.h"
#include "learning/adam.h"
#include "learning/goal_quantizer.h"
#include "learning/settings.h"
#include "learning/vq.h"

namespace dgrl {

class GoalAutoencoder {
 public:
  // Draws the encoder's, the decoder's and then the codebooks' initial values from torch's
  // generator, in that order: a learner that builds it first, with the generator seeded, gets a
  // seed's networks back whatever it builds after.
  GoalAutoencoder(int goal_dim, const VQSettings& s);

  torch::nn::Sequential encoder{nullptr}, decoder{nullptr};
  FactorizedVQ vq{nullptr};
  std::unique_ptr<FusedAdam> opt;  // over encoder and decoder

  // One training batch's pass over normalized goals gn (B x goal_dim).
  struct Pass {
    torch::Tensor z;      // encoder(gn)
    VQOutput q;           // z quantized, before this batch's EMA step
    torch::Tensor recon;  // mse(decoder(z_q), gn)
    torch::Tensor loss;   // recon + commitment
  };
  // False, with nothing changed, when the encoder's output is not finite. The first batch fills
  // the codebooks with its rows of z (rng). The EMA step waits for step(): the caller checks its
  // losses and gradients first, so a non-finite batch leaves the codebooks as they were.
  bool forward(const torch::Tensor& gn, Rng& rng, Pass* out);
  // The pass's EMA codebook step, then Adam's step on the gradients the caller's backward left.
  void step(const Pass& p);
  // Codes whose EMA count fell below the dead threshold restart on random rows of the pass's z.
  int restart_dead(const Pass& p, Rng& rng) { return vq->restart_dead(p.z, rng); }

  // z_q of normalized goals (no EMA step)
  torch::Tensor quantize(const torch::Tensor& gn);
  VQStats stats() const;

  // Goals in world units (n x goal_dim, row-major) to their code tuples, and a code tuple to its
  // prototype in world units, for the learner's normalization center / half (1 x goal_dim). No
  // EMA step, no gradients.
  void encode(const torch::Tensor& center, const torch::Tensor& half, const double* goals, int n,
              std::vector<CodeTuple>* out);
  std::vector<double> decode(const torch::Tensor& center, const torch::Tensor& half,
                             const CodeTuple& code);

  // The archive entries "encoder", "decoder" and "vq". The optimizer's ("ae_opt") is the
  // learner's to write: policy-only archives leave optimizers out.
  void save(torch::serialize::OutputArchive& ar) const;
  void load(torch::serialize::InputArchive& ar);
};

// The GoalQuantizer of a run: a GoalAutoencoder over the spec's goal bounds. The learner that
// trains it reaches the autoencoder through autoencoder() and keeps its archive entries in its
// own archive (the checkpoint's "learner" section holds them, as it did before the quantizer was
// a part of its own, so older checkpoints and exported models still load).
class TorchGoalQuantizer final : public GoalQuantizer {
 public:
  // Seeds torch's generator from derive_seed(seed, "networks") and draws the autoencoder.
  TorchGoalQuantizer(const EnvSpec& spec, const VQSettings& settings, uint64_t seed);

  const VQSettings& settings() const override { return s_; }
  int goal_dim() const override { return gd_; }
  void encode_batch(const double* goals, int n, std::vector<CodeTuple>* out) const override;
  Vec decode(const CodeTuple& code) const override;
  std::vector<double> prototypes(const std::vector<CodeTuple>& codes) const override;
  VQStats stats() const override { return ae_->stats(); }

  GoalAutoencoder& autoencoder() { return *ae_; }
  const GoalAutoencoder& autoencoder() const { return *ae_; }
  // Sets torch's generator to where this quantizer's construction left it, so the learner
  // built over it draws its networks from the stream right after the quantizer's, whatever was
  // built in between (another quantizer, in tests).
  void continue_stream() const;

 private:
  // n code tuples as an n x G index tensor; a tuple that does not fit is a dgrl::Error
  torch::Tensor indices(const std::vector<CodeTuple>& codes) const;

  VQSettings s_;
  int gd_;
  torch::Tensor center_, half_;  // 1 x goal_dim: goals are normalized as (g - center) / half
  // a pointer, since encoding runs the encoder, which torch does not call const
  std::unique_ptr<GoalAutoencoder> ae_;
  torch::Tensor stream_;  // torch's generator state after the autoencoder's draws
};

// The torch implementation behind q, for the learner that trains it (`who` names the learner
// in the one-line dgrl::Error for another implementation).
TorchGoalQuantizer& torch_quantizer(GoalQuantizer& q, const std::string& who);

}  // namespace dgrl
