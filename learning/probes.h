#pragma once
// Probes of a frozen representation: small networks trained on one part of a data set to read a
// quantity from the representation, scored on another part. They measure what a representation
// holds (the true state, the distractors), not what it was trained for. Each standardizes the
// representation's features with the training part's mean and standard deviation first.
// Torch-free facade.
#include <cstdint>
#include <vector>

namespace dgrl {

struct ProbeSettings {
  int hidden = 128;  // one hidden layer (ReLU); the decoder probe: learning/frame_codec.h's
  int steps = 1500;  // Adam steps
  int batch = 256;   // samples per step (the decoder probe: 64)
  double lr = 1e-3;
};

// x: n x dim floats, one row per sample; train / test: row indices.
// The share of test rows whose class (0..classes-1) the probe predicts.
double probe_accuracy(const std::vector<float>& x, int dim, const std::vector<int>& y, int classes,
                      const std::vector<int>& train, const std::vector<int>& test,
                      const ProbeSettings& s, uint64_t seed);
// R^2 of a scalar target on the test rows: 1 - SSE / SS around the test mean (0: no better than
// the mean; negative: worse).
double probe_r2(const std::vector<float>& x, int dim, const std::vector<float>& y,
                const std::vector<int>& train, const std::vector<int>& test, const ProbeSettings& s,
                uint64_t seed);
// A deconv decoder from the representation to images (`target`: n frames of views x px x px x 3
// bytes back to back): its mean squared error per pixel channel on the test rows, in [0, 1] units.
double probe_decoder_mse(const std::vector<float>& x, int dim, const uint8_t* target, int views,
                         int px, const std::vector<int>& train, const std::vector<int>& test,
                         const ProbeSettings& s, uint64_t seed);

}  // namespace dgrl
