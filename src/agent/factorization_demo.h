#pragma once
// The seed's factorization demo (appendix A, "color-mnist"), on ColorGlyphs (envs/glyphs.h): a
// FactorAutoencoder (learning/factor_autoencoder.h) learns to reconstruct coloured digits through
// G groups of discrete codes, with some (digit, colour) combinations never shown in training.
// What it measures, each read back from the decoder's images with ColorGlyphs::classify:
//   - how much each code group says about each factor (normalized mutual information);
//   - whether unseen combinations are reconstructed as themselves;
//   - composition: the codes of an image of digit d with the colour group's code taken from an
//     image of colour c decode to (d, c), also for (d, c) pairs the decoder never saw.
// The seed shows this by eye (its figure 11); here it is a number, with the figure beside it.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "envs/glyphs.h"
#include "learning/factor_autoencoder.h"

namespace dgrl {

struct FactorizationDemoSettings {
  GlyphSettings glyphs;             // 28x28 digits, 8 colours, shifts of +-2 pixels
  FactorAutoencoderSettings model;  // the seed's: 30-d latent, 2 groups x 256 codes
  int steps = 10000;                // training updates (batches of model.batch_size)
  uint64_t seed = 0;                // weights, codebooks, batches and the swap pairs
  // (digit, colour) is held out of training when (digit + colour) % holdout_mod == 0: 16 of the
  // 80 combinations at the defaults, every digit and every colour still seen in others
  int holdout_mod = 5;
  int eval_every = 1000;  // updates between the curve's evaluations (0: only at the end)
  int swaps = 1000;       // composition pairs drawn per evaluation, per split and group
};

// I(a; b) / H(b) in [0, 1]: the share of b's entropy that a determines (1: b is a function of
// a). a and b are equal-length label vectors; H(b) = 0 gives 1.
double normalized_mutual_information(const std::vector<int64_t>& a, const std::vector<int>& b);

struct FactorizationEval {
  long long step = 0;
  double train_recon = 0;  // mean training-batch reconstruction error since the last point
  double recon_mse_train = 0, recon_mse_heldout = 0;  // per float, over every shift
  // reconstructions read back as their own digit and colour (both right)
  double recon_read_train = 0, recon_read_heldout = 0;
  // Composition: the share of pairs (A: digit d, another colour; B: colour c, another digit)
  // whose codes, A's with group g's taken from B, decode to (d, c); per group g, and the best
  // over groups (-1: no held-out pairs). Targets (d, c) are trained-on pairs, or held-out ones.
  std::vector<double> swap_train_by_group, swap_heldout_by_group;
  double swap_train = -1, swap_heldout = -1;
  // The same with every colour group's code taken from B at once: the groups whose NMI with
  // colour exceeds their NMI with the digit (-1 when none is, or all are).
  std::vector<int> colour_groups;
  double swap_train_colour_groups = -1, swap_heldout_colour_groups = -1;
  std::vector<std::vector<double>> nmi;  // [group][factor]: digit, color, dx, dy
  int digit_group = 0, color_group = 0;  // the group with the most NMI for each
};

struct FactorizationDemoResult {
  FactorizationDemoSettings settings;
  std::vector<FactorizationEval> curve;  // every eval_every updates, the last at `steps`
  double mean_image_mse = 0;             // baseline: predicting the training images' mean image
  double truth_read = 0;  // the drawn images read back right (the classifier's check: 1)
  std::vector<std::pair<int, int>> heldout;  // (digit, colour) never trained on
  std::vector<int> used_codes;
  std::vector<double> perplexity;
  double seconds = 0;
  // The figure, RGB rows top-down: one column per held-out combination; rows: the unseen
  // image, its reconstruction, digit source A (digit d, another colour), colour source B
  // (colour c, another digit), A's codes with B's code in the best composing group (held-out
  // pairs), A's digit group alone
  // (every other group zeroed), B's colour group alone. Cells are 2x, 2 pixels apart.
  std::vector<uint8_t> figure;
  int figure_width = 0, figure_height = 0;
  static constexpr int kFigureRows = 7;
};

// Trains and evaluates. progress (may be empty) sees each curve point as it is made. Throws
// dgrl::Error on bad settings or a non-finite loss.
FactorizationDemoResult run_factorization_demo(
    const FactorizationDemoSettings& s,
    const std::function<void(const FactorizationEval&)>& progress = {});

// The result as JSON (settings, final numbers, curve, held-out list), for factorization.json.
std::string factorization_json(const FactorizationDemoResult& r);

}  // namespace dgrl
