#pragma once
// FactorAutoencoder: the seed's factorization demo model (appendix A): an encoder (two layers) to
// a continuous latent, the FactorizedVQ bottleneck (G groups of L EMA codes), and a decoder (two
// layers), trained on reconstruction (MSE) plus the commitment loss with straight-through
// gradients, as the DGRL low level trains its goal codec. At test time a group can be replaced
// by the zero vector (the seed's "zero vector to substitute one group") or taken from another
// input, which is what shows whether the groups hold separate factors. Torch-free facade.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "learning/settings.h"

namespace dgrl {

struct FactorAutoencoderSettings {
  // The seed's numbers: a 30-d latent in two groups of 256 codes (VQSettings::group_dim is the
  // latent's share per group: 15 for 30 over 2 groups).
  VQSettings vq = [] {
    VQSettings v;
    v.groups = 2;
    v.codes = 256;
    v.group_dim = 15;
    v.hidden = {256};  // each of encoder and decoder: input -> 256 -> output (two layers)
    // the seed gives none; 3e-3 reached 0.032 reconstruction error in 3,000 updates where 1e-3
    // was at 0.066 after 1,000 (the mean image's is 0.071),
    // experiments/factorization/factorization.md
    v.lr = 3e-3;
    return v;
  }();
  int batch_size = 128;  // images per update
};

class FactorAutoencoder {
 public:
  // input_dim floats per sample, in [0, 1] (the decoder ends in a sigmoid). seed seeds the
  // initial weights and the codebook initialization and restarts.
  FactorAutoencoder(int input_dim, const FactorAutoencoderSettings& s, uint64_t seed);
  ~FactorAutoencoder();
  FactorAutoencoder(const FactorAutoencoder&) = delete;
  FactorAutoencoder& operator=(const FactorAutoencoder&) = delete;

  struct Step {
    double recon = 0;   // mean squared error per float
    double commit = 0;  // commitment loss
    int restarted_codes = 0;
  };
  // One Adam step and EMA codebook step on n samples (n x input_dim, row-major). Throws
  // dgrl::Error when a loss or gradient is not finite (the step is then not applied).
  Step train_step(const float* x, int n);

  // codes: n x groups, the nearest code of each group (no EMA step)
  std::vector<int64_t> encode(const float* x, int n) const;
  // n x input_dim outputs for n code tuples (n x groups); a code of -1 puts the zero vector in
  // that group's segment of the latent in place of a codeword
  std::vector<float> decode(const std::vector<int64_t>& codes, int n) const;

  int groups() const;
  int codes() const;
  int input_dim() const;
  std::vector<int> used_codes() const;     // per group, EMA count >= dead_threshold
  std::vector<double> perplexity() const;  // per group

 private:
  struct Impl;
  std::unique_ptr<Impl> m_;
};

}  // namespace dgrl
