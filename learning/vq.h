#pragma once
// FactorizedVQ: G groups x L codes, EMA codebooks (Sonnet's VectorQuantizerEMA per group).
// Torch header: included by learning/*.cpp and tests only.
//
// For z in R^{B x G*d}, group g takes the segment z_g = z[:, g*d:(g+1)*d] and picks the nearest
// codeword (squared L2) of its own codebook e_g in R^{L x d}. Training (update = true):
//   N_g <- decay * N_g + (1 - decay) * counts            (per code, batch assignment counts)
//   m_g <- decay * m_g + (1 - decay) * sum of assigned z_g
//   N'_g = (N_g + eps) / (sum N_g + L * eps) * sum N_g   (Laplace smoothing)
//   e_g = m_g / N'_g
// Loss: commitment beta / G * sum_g mean_b ||z_g - sg(e_g)||^2 (EMA needs no codebook gradient).
// Output: z_q = z + sg(e - z) with the codewords from before this batch's EMA step (as Sonnet),
// so gradients pass straight through to the encoder.
#include <torch/torch.h>

#include <vector>

#include "core/code_tuple.h"
#include "core/rng.h"
#include "learning/settings.h"

namespace dgrl {

struct VQOutput {
  torch::Tensor z_q;      // B x G*d, straight-through
  torch::Tensor loss;     // scalar commitment loss
  torch::Tensor indices;  // B x G, int64
};

class FactorizedVQImpl : public torch::nn::Module {
 public:
  explicit FactorizedVQImpl(const VQSettings& s);

  // update: apply the EMA step with this batch (training); false: pure lookup
  VQOutput forward(const torch::Tensor& z, bool update);
  // The EMA step of forward(z, true) on its own, for indices = forward(z, false).indices: lets a
  // caller check the batch's losses first and leave the codebooks untouched if they are not
  // finite.
  void ema_update(const torch::Tensor& z, const torch::Tensor& indices);
  // forward(z, false) for one row z (G*d floats) as plain loops, without libtorch's per-op
  // dispatch (the planner encodes the agent's achieved goal every step): each group's nearest
  // codeword's index into idx (G) and the straight-through z + (e - z) into zq (G*d). The
  // distances are summed in another order than forward's, so a near-tie may pick the other code.
  void nearest_row(const float* z, int64_t* idx, float* zq) const;
  // codewords of index tuples: B x G int64 -> B x G*d
  torch::Tensor embed(const torch::Tensor& indices) const;
  // Re-seed codes whose EMA count is below dead_threshold with random rows of z (B x G*d).
  // Returns the number of codes restarted. Uses rng so that runs stay reproducible.
  int restart_dead(const torch::Tensor& z, Rng& rng);
  // Fill every codebook with random rows of z (first batch), so no code starts dead.
  void init_from(const torch::Tensor& z, Rng& rng);
  bool initialized() const { return initialized_.item<bool>(); }

  // per group: codes with EMA count >= dead_threshold, and perplexity exp(H(N / sum N))
  std::vector<int> used_codes() const;
  std::vector<double> perplexity() const;

  int groups() const { return G_; }
  int codes() const { return L_; }
  int group_dim() const { return d_; }

  torch::Tensor embedding;     // G x L x d
  torch::Tensor cluster_size;  // G x L   (EMA counts N)
  torch::Tensor embed_avg;     // G x L x d (EMA sums m)

 private:
  int G_, L_, d_;
  double decay_, eps_, beta_, dead_threshold_;
  torch::Tensor initialized_;  // bool scalar buffer, saved with the module
};
TORCH_MODULE(FactorizedVQ);

}  // namespace dgrl
