#pragma once
// DistractorModel: the representations the seed compares on its arm-among-distractors data
// (appendix B): a conv encoder of the stacked camera views to a latent z, trained by
//   - "autoencoder": a deconv decoder reconstructs the frames from z (MSE), the baseline; or
//   - "inverse":     a multi-step inverse dynamics model (the seed's [28], AC-State's objective):
//                    from z(x_t), z(x_{t+k}) and k (uniform in 1..max_k) an MLP predicts the action
//                    taken at t (cross-entropy). What the actions cannot change (a TV, lamps)
//                    does not help that prediction, so the representation has no reason to keep
//                    it, unlike the autoencoder's, which must reconstruct every pixel.
// with, on top:
//   dgrl = true: DGRL's factorized bottleneck (learning/vq.h: G groups of L EMA codes, commitment
//                loss, straight-through) on z;
//   vib  = true: a variational information bottleneck before it (Alemi et al. 2017): the encoder
//                gives a mean and a log-variance, z is sampled in training and the mean at test,
//                vib_beta x KL(N(mu, sigma) || N(0, I)) is added to the loss.
// Torch-free facade (learning/*.cpp alone include torch).
//
// Encoder: views x 3 channels of P x P (P a multiple of 8), pixels / 255 - 0.5
//   -> conv 32, 4x4 s2 -> conv 64, 4x4 s2 -> conv 64, 3x3 s2 (ReLU after each) -> 64 (P/8)^2
//   -> linear 256, ReLU -> linear latent (2 x latent with the VIB).
// Decoder (autoencoder): linear 256, ReLU -> linear 64 (P/8)^2, ReLU -> deconv 64, 32, views x 3
//   (4x4 s2 each, ReLU between) -> sigmoid.
// Inverse head: cat(z_t, z_t+k, one-hot k) -> 256 -> 256 -> 4 logits (ReLU between).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "learning/settings.h"

namespace dgrl {

struct DistractorModelSettings {
  std::string objective = "inverse";  // autoencoder | inverse
  bool dgrl = true;                   // the factorized VQ bottleneck on z
  bool vib = false;                   // a variational information bottleneck before it
  // The seed's Figure 11 uses 8 discrete factors: G = 8 groups of 16 codes, 4-d each (z is 32-d).
  VQSettings vq = [] {
    VQSettings v;
    v.groups = 8;
    v.codes = 16;
    v.group_dim = 4;
    return v;
  }();
  int latent = 32;         // z's size without the bottleneck (with it: groups x group_dim)
  double vib_beta = 1e-3;  // weight of the VIB's KL term
  int max_k = 8;           // the inverse model's largest step gap
  int actions = 4;         // the inverse model's classes
  double lr = 5e-4;        // Adam, every parameter
  int batch = 64;          // samples (pairs for the inverse model) per update
};

class DistractorModel {
 public:
  // Frames are views x P x P x 3 bytes (P = frame_px, a multiple of 8 from 16 to 256). seed seeds
  // the weights, the codebooks' initialization and the VIB's noise. Throws dgrl::Error naming the
  // setting that is out of range.
  DistractorModel(int frame_px, int views, const DistractorModelSettings& s, uint64_t seed);
  ~DistractorModel();
  DistractorModel(const DistractorModel&) = delete;
  DistractorModel& operator=(const DistractorModel&) = delete;

  struct Step {
    double loss = 0;      // the whole loss
    double task = 0;      // reconstruction MSE per pixel (autoencoder) or cross-entropy (inverse)
    double accuracy = 0;  // inverse: the share of the batch's actions predicted right
    double commit = 0;    // the VQ's commitment loss
    double kl = 0;        // the VIB's KL per sample
  };
  // One Adam step (and the codebooks' EMA step). `frames` holds whole samples back to back; the
  // batch is samples idx[i]; the inverse model also reads later[i] (the sample k[i] steps on) and
  // actions[i] (the action at idx[i]). Throws dgrl::Error on a non-finite loss or gradient.
  Step train_step(const uint8_t* frames, const std::vector<int>& idx,
                  const std::vector<int>& later = {}, const std::vector<int>& k = {},
                  const std::vector<int>& actions = {});

  // The representation a downstream user gets, for samples idx: n x latent_dim() floats (z_q with
  // the bottleneck, the VIB's mean before it, or z), in batches, no gradients.
  std::vector<float> represent(const uint8_t* frames, const std::vector<int>& idx) const;
  // The bottleneck's codes (n x groups); throws dgrl::Error without dgrl.
  std::vector<int64_t> codes(const uint8_t* frames, const std::vector<int>& idx) const;
  // Autoencoder with the bottleneck: frames (n x views x P x P x 3 bytes) decoded from code
  // tuples (n x groups). Throws dgrl::Error for another model.
  std::vector<uint8_t> decode_codes(const std::vector<int64_t>& codes, int n) const;

  int latent_dim() const;
  int groups() const;                      // 0 without the bottleneck
  std::vector<double> perplexity() const;  // per group (empty without the bottleneck)
  const DistractorModelSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_;
};

}  // namespace dgrl
