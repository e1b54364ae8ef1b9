#pragma once
// The seed's robot experiment with visual background distractors (appendix B, Figure 11) on the
// simulated data set of envs/arm_distractors.h: a representation (learning/distractor_model.h) is
// trained on the offline samples, frozen, and measured by probes (learning/probes.h) on samples
// it was not trained on:
//   state accuracy   the true grid cell (9 classes) read from the representation (higher: better)
//   image noise      the error of a decoder from the representation to the *clean* frames (the
//                    same scene without the screen and lamps): how well the representation
//                    reconstructs the image while ignoring the distractors (lower: better)
//   temporal noise   R^2 of the time step (the sample index, which the video follows) read from
//                    the representation: how much of the distractors it keeps (lower: better)
//   lamp accuracy    the lamps' colours read from it (lower, towards chance, is better)
// and, with the bottleneck, each code group's normalized mutual information with the cell, each
// lamp and the video scene. The autoencoder with the bottleneck also draws Figure 11's swap
// picture: two images, their reconstructions, and the first one's codes with one group's code
// taken from the second, for every group.
//
// Split: blocks of block samples in time; every fifth block (blocks 4, 9, ...) is held out of the
// representation's training, so that held-out samples are interleaved with training ones in time
// but never adjacent to them; inverse-model pairs (t, t + k) stay inside a training block. The
// probes use the held-out samples alone: every other one trains them, the others score them.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "envs/arm_distractors.h"
#include "learning/distractor_model.h"
#include "learning/probes.h"

namespace dgrl {

// The five models the study compares, by name: autoencoder, autoencoder_dgrl, inverse,
// inverse_dgrl, inverse_dgrl_vib. Throws dgrl::Error naming the valid ones.
DistractorModelSettings distractor_model_named(const std::string& name);
std::vector<std::string> distractor_model_names();

struct DistractorsStudySettings {
  std::string model = "inverse_dgrl";
  DistractorModelSettings model_settings = distractor_model_named("inverse_dgrl");
  int steps = 3000;                // training updates of the representation
  uint64_t seed = 0;               // weights, batches, probes
  int block = 100;                 // samples per split block
  ProbeSettings probe;             // the classifier and regression probes
  int decoder_probe_steps = 1500;  // the image-noise decoder's Adam steps (batch 64)
  int log_every = 250;             // updates between progress points
};

struct DistractorsStudyPoint {
  long long step = 0;
  double task = 0, accuracy = 0, commit = 0, kl = 0;  // batch means since the last point
};

struct DistractorsStudyResult {
  DistractorsStudySettings settings;
  int train_samples = 0, test_samples = 0;      // the representation's; the probes halve the test
  double state_accuracy = 0, state_chance = 0;  // chance: the commonest test cell's share
  double image_noise = 0;                       // clean-frame decoder MSE per pixel channel
  double image_noise_mean = 0;  // the same for predicting the mean clean training frame
  double temporal_noise = 0;    // R^2 of t / samples
  double lamp_accuracy = 0, lamp_chance = 0;  // means over the lamps
  // [group][factor]: NMI of the group's code with cell, lamp 0 .. lamp L-1, scene
  std::vector<std::vector<double>> group_nmi;
  std::vector<double> perplexity;
  std::vector<DistractorsStudyPoint> curve;
  double train_seconds = 0, probe_seconds = 0;
  // Figure 11 (autoencoder_dgrl only; empty otherwise), RGB rows top-down, 2x pixels: rows A, B,
  // A's and B's reconstructions, then A's codes with group g's from B for g = 0..G-1; each row
  // the front view beside the top view.
  std::vector<uint8_t> swap_picture;
  int swap_width = 0, swap_height = 0;
  int swap_a = -1, swap_b = -1;  // the samples A and B
};

// Throws dgrl::Error on bad settings or data (fewer than 5 blocks) or a non-finite loss.
DistractorsStudyResult run_distractors_study(
    const ArmDistractorsData& data, const DistractorsStudySettings& s,
    const std::function<void(const DistractorsStudyPoint&)>& progress = {});

std::string distractors_study_json(const DistractorsStudyResult& r);

}  // namespace dgrl
