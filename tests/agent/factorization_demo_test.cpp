// The factorization demo: its mutual-information measure on labellings with known answers, and a
// short real run whose numbers, held-out list, figure and JSON have the documented shape.
#include "agent/factorization_demo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/error.h"

namespace dgrl {
namespace {

TEST(FactorizationDemo, NormalizedMutualInformationOfKnownLabellings) {
  std::vector<int64_t> a;
  std::vector<int> same, independent, coarser, constant;
  for (int i = 0; i < 400; ++i) {
    a.push_back(i % 4);
    same.push_back(i % 4);
    independent.push_back((i / 4) % 3);  // every (a, b) pair equally often
    coarser.push_back(i % 2);            // a function of a
    constant.push_back(7);
  }
  EXPECT_NEAR(normalized_mutual_information(a, same), 1.0, 1e-12);
  EXPECT_NEAR(normalized_mutual_information(a, independent), 0.0, 1e-12);
  EXPECT_NEAR(normalized_mutual_information(a, coarser), 1.0, 1e-12);
  EXPECT_NEAR(normalized_mutual_information(a, constant), 1.0, 1e-12);  // nothing to explain
  // a coarser code explains half of a four-valued factor's entropy
  std::vector<int64_t> half(a.size());
  std::vector<int> four(a.begin(), a.end());
  for (size_t i = 0; i < a.size(); ++i) half[i] = a[i] / 2;
  EXPECT_NEAR(normalized_mutual_information(half, four), 0.5, 1e-12);
  EXPECT_THROW(normalized_mutual_information(a, {1, 2}), Error);
}

FactorizationDemoSettings tiny() {
  FactorizationDemoSettings s;
  s.glyphs.colors = 3;
  s.glyphs.jitter = 1;
  s.model.vq.codes = 16;
  s.model.vq.hidden = {32};
  s.model.batch_size = 32;
  s.steps = 40;
  s.eval_every = 20;
  s.swaps = 50;
  return s;
}

TEST(FactorizationDemo, ShortRunHasTheDocumentedShape) {
  const auto s = tiny();
  int points = 0;
  const auto r = run_factorization_demo(s, [&](const FactorizationEval&) { ++points; });
  EXPECT_EQ(points, 2);
  ASSERT_EQ(r.curve.size(), 2u);
  EXPECT_EQ(r.curve.back().step, 40);
  EXPECT_DOUBLE_EQ(r.truth_read, 1.0);
  // (digit + colour) % 5 == 0 over 10 digits x 3 colours
  std::vector<std::pair<int, int>> want;
  for (int d = 0; d < 10; ++d)
    for (int c = 0; c < 3; ++c)
      if ((d + c) % 5 == 0) want.push_back({d, c});
  EXPECT_EQ(r.heldout, want);
  const auto& f = r.curve.back();
  ASSERT_EQ(f.nmi.size(), 2u);
  for (const auto& g : f.nmi)
    for (double v : g) EXPECT_TRUE(v >= 0 && v <= 1) << v;
  EXPECT_GT(r.mean_image_mse, 0);
  EXPECT_GT(f.recon_mse_train, 0);
  EXPECT_GT(f.train_recon, 0);
  // composition per group, the headline the best of them
  ASSERT_EQ(f.swap_train_by_group.size(), 2u);
  ASSERT_EQ(f.swap_heldout_by_group.size(), 2u);
  EXPECT_DOUBLE_EQ(f.swap_heldout,
                   std::max(f.swap_heldout_by_group[0], f.swap_heldout_by_group[1]));
  for (double v : f.swap_train_by_group) EXPECT_TRUE(v >= 0 && v <= 1) << v;
  // the colour groups are those with more colour than digit, composed only when they are some
  // but not all of the groups
  for (int g : f.colour_groups) EXPECT_GT(f.nmi[g][1], f.nmi[g][0]);
  const bool some = f.colour_groups.size() == 1u;
  EXPECT_EQ(f.swap_heldout_colour_groups >= 0, some);
  EXPECT_EQ(r.figure_width, 2 + static_cast<int>(want.size()) * (28 * 2 + 2));
  EXPECT_EQ(r.figure_height, 2 + FactorizationDemoResult::kFigureRows * (28 * 2 + 2));
  EXPECT_EQ(r.figure.size(), static_cast<size_t>(r.figure_width) * r.figure_height * 3);
  const auto j = nlohmann::json::parse(factorization_json(r));
  EXPECT_EQ(j["heldout"].size(), want.size());
  EXPECT_EQ(j["curve"].size(), 2u);
  EXPECT_EQ(j["final"]["nmi"].size(), 2u);
  EXPECT_TRUE(j["final"]["nmi"][0].contains("color"));
}

TEST(FactorizationDemo, OneSeedOneResult) {
  auto s = tiny();
  s.steps = 20;
  s.eval_every = 0;
  const auto a = run_factorization_demo(s), b = run_factorization_demo(s);
  EXPECT_EQ(a.curve.back().recon_mse_train, b.curve.back().recon_mse_train);
  EXPECT_EQ(a.figure, b.figure);
}

TEST(FactorizationDemo, BadSettingsAreErrors) {
  auto s = tiny();
  s.holdout_mod = 1;
  EXPECT_THROW(run_factorization_demo(s), Error);
  s = tiny();
  s.steps = 0;
  EXPECT_THROW(run_factorization_demo(s), Error);
  s = tiny();
  s.glyphs.colors = 0;
  EXPECT_THROW(run_factorization_demo(s), Error);
}

}  // namespace
}  // namespace dgrl
