// ColorGlyphs: every drawn image reads back as its own factors, the digit lives in the
// brightness and the colour in the hue, and bad settings are one-line errors.
#include "envs/glyphs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.h"

namespace dgrl {
namespace {

TEST(ColorGlyphs, EveryDrawnImageReadsBackAsItsFactors) {
  const ColorGlyphs g;
  const auto all = g.all();
  ASSERT_EQ(all.size(), static_cast<size_t>(ColorGlyphs::kDigits * 8 * 5 * 5));
  std::vector<float> img(g.pixels());
  for (const auto& f : all) {
    g.render(f, img.data());
    const auto r = g.classify(img.data());
    EXPECT_TRUE(r == f) << "digit " << f.digit << " color " << f.color << " dx " << f.dx << " dy "
                        << f.dy << " read as " << r.digit << " " << r.color << " " << r.dx << " "
                        << r.dy;
  }
}

TEST(ColorGlyphs, DigitIsInTheBrightnessAndColourInTheHue) {
  const ColorGlyphs g;
  std::vector<float> a(g.pixels()), b(g.pixels()), c(g.pixels());
  g.render({3, 0, 0, 0}, a.data());
  g.render({3, 5, 0, 0}, b.data());  // same digit, another colour
  g.render({8, 0, 0, 0}, c.data());  // another digit, same colour
  int bright_differs_ab = 0, bright_differs_ac = 0, rgb_differs_ab = 0;
  for (int p = 0; p < g.pixels() / 3; ++p) {
    auto bright = [&](const std::vector<float>& v) {
      return std::max({v[p * 3], v[p * 3 + 1], v[p * 3 + 2]});
    };
    bright_differs_ab += bright(a) != bright(b);
    bright_differs_ac += bright(a) != bright(c);
    for (int ch = 0; ch < 3; ++ch) rgb_differs_ab += a[p * 3 + ch] != b[p * 3 + ch];
  }
  EXPECT_EQ(bright_differs_ab, 0);
  EXPECT_GT(bright_differs_ac, 0);
  EXPECT_GT(rgb_differs_ab, 0);
}

TEST(ColorGlyphs, ReadsBackDimmedAndNoisyImages) {
  // a decoder's output is neither exact nor full brightness
  const ColorGlyphs g;
  std::vector<float> img(g.pixels());
  int wrong = 0, n = 0;
  for (const auto& f : g.all()) {
    if (f.dx != 0 || f.dy != 0) continue;
    g.render(f, img.data());
    for (int i = 0; i < g.pixels(); ++i)
      img[i] = 0.6f * img[i] + 0.08f * static_cast<float>((i * 7919) % 13) / 13.0f;
    const auto r = g.classify(img.data());
    wrong += r.digit != f.digit || r.color != f.color;
    ++n;
  }
  EXPECT_EQ(wrong, 0) << " of " << n;
}

TEST(ColorGlyphs, BlackImageReadsAsNothing) {
  const ColorGlyphs g;
  std::vector<float> img(g.pixels(), 0.0f);
  const auto r = g.classify(img.data());
  EXPECT_EQ(r.digit, -1);
  EXPECT_EQ(r.color, -1);
}

TEST(ColorGlyphs, BadSettingsAndFactorsAreOneLineErrors) {
  GlyphSettings s;
  s.colors = 9;
  try {
    ColorGlyphs g(s);
    FAIL() << "9 colours accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("glyphs.colors"), std::string::npos) << e.what();
  }
  s = GlyphSettings{};
  s.size = 20;  // a 15x21 digit does not fit
  EXPECT_THROW(ColorGlyphs{s}, Error);
  const ColorGlyphs g;
  std::vector<float> img(g.pixels());
  EXPECT_THROW(g.render({10, 0, 0, 0}, img.data()), Error);
  EXPECT_THROW(g.render({0, 0, 3, 0}, img.data()), Error);
}

}  // namespace
}  // namespace dgrl
