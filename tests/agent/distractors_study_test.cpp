// The distractors study end to end on a small data set: the split, the probes' numbers in their
// ranges, the inverse model reading the arm's cell better than chance, and Figure 11's picture.
#include "agent/distractors_study.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace dgrl {
namespace {

const ArmDistractorsData& small_data() {
  static const ArmDistractorsData d = [] {
    ArmDistractorsSettings s;
    s.frame_px = 24;
    return generate_arm_distractors(s, 500, 4);
  }();
  return d;
}

DistractorsStudySettings quick(const std::string& model) {
  DistractorsStudySettings s;
  s.model = model;
  s.model_settings = distractor_model_named(model);
  s.model_settings.batch = 32;
  s.model_settings.lr = 1e-3;
  s.steps = 300;
  s.block = 20;
  s.probe.steps = 300;
  s.decoder_probe_steps = 60;
  s.log_every = 100;
  return s;
}

TEST(DistractorsStudy, TheInverseModelReadsTheCellAndTheNumbersStayInTheirRanges) {
  int points = 0;
  auto s = quick("inverse_dgrl");
  s.model_settings.max_k = 1;  // one-step pairs: the quickest to learn
  s.steps = 400;
  const auto r = run_distractors_study(small_data(), s,
                                       [&](const DistractorsStudyPoint&) { ++points; });
  EXPECT_EQ(points, 4);
  EXPECT_EQ(r.test_samples, 100);  // every fifth block of 20
  EXPECT_EQ(r.train_samples, 400);
  EXPECT_GT(r.curve.back().accuracy, 0.4);  // 4 actions: chance 0.25
  EXPECT_GT(r.state_accuracy, r.state_chance + 0.15);
  EXPECT_LE(r.state_accuracy, 1.0);
  EXPECT_GE(r.lamp_accuracy, 0.0);
  EXPECT_LE(r.lamp_accuracy, 1.0);
  EXPECT_LE(r.temporal_noise, 1.0);
  EXPECT_GT(r.image_noise, 0.0);
  EXPECT_GT(r.image_noise_mean, 0.0);
  ASSERT_EQ(r.group_nmi.size(), 8u);
  for (const auto& g : r.group_nmi) {
    ASSERT_EQ(g.size(), 4u);  // cell, two lamps, scene
    for (double v : g) EXPECT_TRUE(v >= 0 && v <= 1) << v;
  }
  EXPECT_TRUE(r.swap_picture.empty());
  const std::string json = distractors_study_json(r);
  EXPECT_NE(json.find("\"state_accuracy\""), std::string::npos);
}

TEST(DistractorsStudy, TheAutoencoderWithTheBottleneckDrawsTheSwapPicture) {
  auto s = quick("autoencoder_dgrl");
  s.steps = 40;
  const auto r = run_distractors_study(small_data(), s);
  ASSERT_FALSE(r.swap_picture.empty());
  EXPECT_EQ(r.swap_width, 2 * 2 * 24 + 2);
  EXPECT_EQ(r.swap_height, (4 + 8) * (2 * 24 + 2) - 2);
  EXPECT_EQ(r.swap_picture.size(), size_t(r.swap_width) * r.swap_height * 3);
  EXPECT_NE(r.swap_a, r.swap_b);
}

TEST(DistractorsStudy, UnknownModelsAndTooLittleDataAreOneLineErrors) {
  EXPECT_THROW(distractor_model_named("vae"), Error);
  auto s = quick("inverse");
  s.block = 200;  // 500 samples are fewer than 5 blocks
  EXPECT_THROW(run_distractors_study(small_data(), s), Error);
}

}  // namespace
}  // namespace dgrl
