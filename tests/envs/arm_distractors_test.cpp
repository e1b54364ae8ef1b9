#include "envs/arm_distractors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace dgrl {
namespace {

ArmDistractorsSettings small() {
  ArmDistractorsSettings s;
  s.frame_px = 32;
  return s;
}

double mean_abs_diff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, size_t from,
                     size_t to) {
  double sum = 0;
  for (size_t i = from; i < to; ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / double(to - from);
}

TEST(ArmDistractors, MovesFollowTheGridAndTheEdgesHold) {
  EXPECT_EQ(ArmDistractors::next_cell(4, 0), 3);
  EXPECT_EQ(ArmDistractors::next_cell(4, 1), 5);
  EXPECT_EQ(ArmDistractors::next_cell(4, 2), 7);
  EXPECT_EQ(ArmDistractors::next_cell(4, 3), 1);
  EXPECT_EQ(ArmDistractors::next_cell(0, 0), 0);
  EXPECT_EQ(ArmDistractors::next_cell(0, 3), 0);
  EXPECT_EQ(ArmDistractors::next_cell(8, 1), 8);
  EXPECT_EQ(ArmDistractors::next_cell(8, 2), 8);
  const auto a = ArmDistractors::cell_xy(0), b = ArmDistractors::cell_xy(8);
  EXPECT_LT(a[0], b[0]);
  EXPECT_LT(a[1], b[1]);
}

TEST(ArmDistractors, ThePhysicsSettlesTheGripperOnEveryCellItVisits) {
  ArmDistractors env(small(), 3);
  env.reset(0);
  Rng rng(5);
  std::vector<int> seen(ArmDistractors::kCells, 0);
  for (int t = 0; t < 60; ++t) {
    const int c = env.step(int(rng.index(4)));
    ++seen[c];
    const auto g = env.gripper_xy(), p = ArmDistractors::cell_xy(c);
    EXPECT_LT(std::hypot(g[0] - p[0], g[1] - p[1]), 0.01) << "step " << t << " cell " << c;
  }
  int visited = 0;
  for (int n : seen) visited += n > 0;
  EXPECT_GE(visited, 6);
  EXPECT_THROW(env.step(4), Error);
  EXPECT_THROW(env.reset(9), Error);
}

TEST(ArmDistractors, TheDistractorsAreTheSeedsWhateverTheArmDoes) {
  ArmDistractors a(small(), 11), b(small(), 11), other(small(), 12);
  a.reset(0);
  b.reset(8);
  other.reset(0);
  bool differs_from_other = false;
  int lamp_changes = 0;
  std::vector<int> last = a.lamp_colours();
  for (int t = 0; t < 100; ++t) {
    a.step(t % 4);
    b.step((t * 7 + 1) % 4);
    other.step(t % 4);
    ASSERT_EQ(a.screen_rgb(), b.screen_rgb()) << "sample " << t + 1;
    ASSERT_EQ(a.lamp_colours(), b.lamp_colours()) << "sample " << t + 1;
    differs_from_other |= a.screen_rgb() != other.screen_rgb();
    lamp_changes += a.lamp_colours() != last;
    last = a.lamp_colours();
  }
  EXPECT_TRUE(differs_from_other);
  EXPECT_GT(lamp_changes, 10);  // 2 lamps redrawing with p 0.2 (3/4 of draws change the colour)
  EXPECT_EQ(a.scene(), 100 / small().scene_length);
}

TEST(ArmDistractors, FramesShowTheDistractorsAndCleanFramesOnlyTheArm) {
  ArmDistractors env(small(), 1);
  env.reset(0);
  const size_t view = size_t(32) * 32 * 3;
  const auto f0 = env.observe(false), c0 = env.observe(true);
  ASSERT_EQ(f0.size(), 2 * view);
  env.step(0);  // into the left edge: the arm stays on cell 0
  const auto f1 = env.observe(false), c1 = env.observe(true);
  EXPECT_LT(mean_abs_diff(c0, c1, 0, c0.size()), 0.5);  // the clean scene did not change
  EXPECT_GT(mean_abs_diff(f0, f1, 0, view), 2.0);       // the screen plays on in the front view
  EXPECT_GT(mean_abs_diff(f0, c0, 0, view), 5.0);       // and the screen is in view
  // the arm moves in both views
  env.step(1);
  env.step(2);
  const auto c2 = env.observe(true);
  EXPECT_GT(mean_abs_diff(c1, c2, 0, view), 0.3);
  EXPECT_GT(mean_abs_diff(c1, c2, view, 2 * view), 0.3);
}

TEST(ArmDistractors, DataIsDeterministicRoundTripsAndIsNeverHalfWritten) {
  const auto a = generate_arm_distractors(small(), 25, 7);
  const auto b = generate_arm_distractors(small(), 25, 7);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.cell, b.cell);
  EXPECT_EQ(a.action, b.action);
  EXPECT_EQ(a.lamp, b.lamp);
  ASSERT_EQ(a.frames.size(), 25 * a.frame_bytes());
  for (int t = 0; t + 1 < 25; ++t)
    EXPECT_EQ(a.cell[t + 1], ArmDistractors::next_cell(a.cell[t], a.action[t])) << t;
  EXPECT_EQ(a.action.back(), -1);

  const auto root = std::filesystem::temp_directory_path() / "dgrl_arm_distractors_data";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  const std::string dir = (root / "set").string();
  save_arm_distractors(a, dir);
  EXPECT_FALSE(std::filesystem::exists(dir + ".tmp"));
  const auto c = load_arm_distractors(dir);
  EXPECT_EQ(c.frames, a.frames);
  EXPECT_EQ(c.clean, a.clean);
  EXPECT_EQ(c.scene, a.scene);
  EXPECT_EQ(c.seed, 7u);
  EXPECT_THROW(save_arm_distractors(a, dir), Error);  // never over an existing set
  std::filesystem::resize_file(dir + "/data.bin", 1000);
  try {
    load_arm_distractors(dir);
    FAIL() << "a truncated file loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data.bin: truncated"), std::string::npos) << e.what();
  }
}

TEST(ArmDistractors, GeneratedLampsCarryNoInformationAboutTheArm) {
  ArmDistractorsSettings s = small();
  s.frame_px = 16;
  const int n = 800;
  const auto d = generate_arm_distractors(s, n, 21);
  // plug-in mutual information between each lamp's colour and the cell; its bias for 9 x 4
  // outcomes at n = 800 is about (8 * 3) / (2 n ln 2) = 0.02 bits
  for (int l = 0; l < s.lamps; ++l) {
    double joint[9][4] = {}, pc[9] = {}, pl[4] = {};
    for (int t = 0; t < n; ++t) {
      const int c = d.cell[t], k = d.lamp[size_t(t) * s.lamps + l];
      joint[c][k] += 1.0 / n;
      pc[c] += 1.0 / n;
      pl[k] += 1.0 / n;
    }
    double mi = 0;
    for (int c = 0; c < 9; ++c)
      for (int k = 0; k < 4; ++k)
        if (joint[c][k] > 0) mi += joint[c][k] * std::log2(joint[c][k] / (pc[c] * pl[k]));
    EXPECT_LT(mi, 0.08) << "lamp " << l;
  }
}

TEST(ArmDistractors, BadSettingsNameTheField) {
  ArmDistractorsSettings s;
  s.frame_px = 8;
  try {
    ArmDistractors env(s, 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_px"), std::string::npos);
  }
  s = ArmDistractorsSettings{};
  s.lamps = 0;
  EXPECT_THROW(ArmDistractors(s, 0), Error);
}

}  // namespace
}  // namespace dgrl
