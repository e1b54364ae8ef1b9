#include "envs/glyphs.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "core/error.h"

namespace dgrl {
namespace {

// 5x7 digits, one row of five font pixels per entry, most significant bit leftmost
constexpr unsigned char kFont[ColorGlyphs::kDigits][7] = {
    {0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110},  // 0
    {0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110},  // 1
    {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111},  // 2
    {0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110},  // 3
    {0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010},  // 4
    {0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110},  // 5
    {0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110},  // 6
    {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000},  // 7
    {0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110},  // 8
    {0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100},  // 9
};

// Every colour has a channel at 1, so an image's brightness (max over channels) is the glyph's
// mask whatever its colour: the digit and the colour are separate factors of the pixels.
constexpr float kPalette[ColorGlyphs::kMaxColors][3] = {
    {1.0f, 0.15f, 0.15f}, {0.15f, 1.0f, 0.15f}, {0.2f, 0.35f, 1.0f},  {1.0f, 1.0f, 0.1f},
    {1.0f, 0.1f, 1.0f},   {0.1f, 1.0f, 1.0f},   {1.0f, 0.55f, 0.05f}, {1.0f, 1.0f, 1.0f},
};
constexpr const char* kColorNames[ColorGlyphs::kMaxColors] = {
    "red", "green", "blue", "yellow", "magenta", "cyan", "orange", "white"};

}  // namespace

ColorGlyphs::ColorGlyphs(GlyphSettings s) : s_(s) {
  if (s_.colors < 1 || s_.colors > kMaxColors)
    throw Error("glyphs.colors = " + std::to_string(s_.colors) + ": must be 1.." +
                std::to_string(kMaxColors));
  if (s_.scale < 1) throw Error("glyphs.scale must be >= 1");
  if (s_.jitter < 0) throw Error("glyphs.jitter must be >= 0");
  const int w = 5 * s_.scale, h = 7 * s_.scale;
  if ((s_.size - w) / 2 < s_.jitter || (s_.size - h) / 2 < s_.jitter)
    throw Error("glyphs.size = " + std::to_string(s_.size) + ": a " + std::to_string(w) + "x" +
                std::to_string(h) + " digit shifted by glyphs.jitter = " +
                std::to_string(s_.jitter) + " does not fit; use a larger size or smaller scale");
  const int n = shifts();
  masks_.resize(static_cast<size_t>(kDigits) * n * n);
  for (int d = 0; d < kDigits; ++d)
    for (int iy = 0; iy < n; ++iy)
      for (int ix = 0; ix < n; ++ix) {
        auto& m = masks_[(static_cast<size_t>(d) * n + iy) * n + ix];
        m.assign(static_cast<size_t>(s_.size) * s_.size, 0.0f);
        const int x0 = (s_.size - w) / 2 + ix - s_.jitter;
        const int y0 = (s_.size - h) / 2 + iy - s_.jitter;
        for (int r = 0; r < 7; ++r)
          for (int c = 0; c < 5; ++c) {
            if (!((kFont[d][r] >> (4 - c)) & 1)) continue;
            for (int py = 0; py < s_.scale; ++py)
              for (int px = 0; px < s_.scale; ++px)
                m[static_cast<size_t>(y0 + r * s_.scale + py) * s_.size + x0 + c * s_.scale + px] =
                    1.0f;
          }
      }
  for (const auto& m : masks_) {
    double mean_m = 0;
    for (float v : m) mean_m += v;
    mean_m /= m.size();
    auto& w = centered_.emplace_back(m.size());
    double mm = 0;
    for (size_t p = 0; p < m.size(); ++p) {
      w[p] = m[p] - mean_m;
      mm += w[p] * w[p];
    }
    centered_norm2_.push_back(mm);
  }
}

std::vector<GlyphFactors> ColorGlyphs::all() const {
  std::vector<GlyphFactors> out;
  for (int d = 0; d < kDigits; ++d)
    for (int c = 0; c < s_.colors; ++c)
      for (int dy = -s_.jitter; dy <= s_.jitter; ++dy)
        for (int dx = -s_.jitter; dx <= s_.jitter; ++dx) out.push_back({d, c, dx, dy});
  return out;
}

std::string ColorGlyphs::color_name(int color) {
  if (color < 0 || color >= kMaxColors) return "none";
  return kColorNames[color];
}

std::array<float, 3> ColorGlyphs::color_rgb(int color) {
  if (color < 0 || color >= kMaxColors) throw Error("glyph colour " + std::to_string(color));
  return {kPalette[color][0], kPalette[color][1], kPalette[color][2]};
}

size_t ColorGlyphs::mask_index(int digit, int dx, int dy) const {
  const int n = shifts();
  return (static_cast<size_t>(digit) * n + dy + s_.jitter) * n + dx + s_.jitter;
}

const std::vector<float>& ColorGlyphs::mask(int digit, int dx, int dy) const {
  return masks_[mask_index(digit, dx, dy)];
}

void ColorGlyphs::render(const GlyphFactors& f, float* out) const {
  if (f.digit < 0 || f.digit >= kDigits || f.color < 0 || f.color >= s_.colors ||
      std::abs(f.dx) > s_.jitter || std::abs(f.dy) > s_.jitter)
    throw Error("glyph factors (digit " + std::to_string(f.digit) + ", color " +
                std::to_string(f.color) + ", dx " + std::to_string(f.dx) + ", dy " +
                std::to_string(f.dy) + ") out of range");
  const auto& m = mask(f.digit, f.dx, f.dy);
  const float* rgb = kPalette[f.color];
  for (size_t p = 0; p < m.size(); ++p)
    for (int ch = 0; ch < 3; ++ch) out[p * 3 + ch] = m[p] * rgb[ch];
}

GlyphFactors ColorGlyphs::classify(const float* img) const {
  const size_t P = static_cast<size_t>(s_.size) * s_.size;
  std::vector<float> bright(P);
  float top = 0;
  for (size_t p = 0; p < P; ++p) {
    bright[p] = std::max({img[p * 3], img[p * 3 + 1], img[p * 3 + 2]});
    top = std::max(top, bright[p]);
  }
  GlyphFactors f{-1, -1, 0, 0};
  if (!(top > 0.05f)) return f;  // black (or NaN): nothing drawn
  double mean[3] = {0, 0, 0};
  for (size_t p = 0; p < P; ++p) {
    if (bright[p] <= 0.5f * top) continue;
    for (int ch = 0; ch < 3; ++ch) mean[ch] += img[p * 3 + ch];
  }
  // every palette colour has a channel at 1, so the mean is scaled to that too: a dim yellow is
  // yellow, not orange
  const double top_mean = std::max({mean[0], mean[1], mean[2]});
  double best = std::numeric_limits<double>::infinity();
  for (int c = 0; c < s_.colors; ++c) {
    double e = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double diff = mean[ch] / top_mean - kPalette[c][ch];
      e += diff * diff;
    }
    if (e < best) best = e, f.color = c;
  }
  // normalized cross-correlation: indifferent to the overall brightness and background level
  // a decoder gives its output, which squared error against a 0/1 mask is not (a dim image
  // would read as the digit with the fewest pixels)
  double mean_b = 0;
  for (float v : bright) mean_b += v;
  mean_b /= P;
  std::vector<double> u(P);
  double bb = 0;
  for (size_t p = 0; p < P; ++p) {
    u[p] = bright[p] - mean_b;
    bb += u[p] * u[p];
  }
  double best_score = -2;
  for (int d = 0; d < kDigits; ++d)
    for (int dy = -s_.jitter; dy <= s_.jitter; ++dy)
      for (int dx = -s_.jitter; dx <= s_.jitter; ++dx) {
        const size_t k = mask_index(d, dx, dy);
        const auto& w = centered_[k];
        double cross = 0;
        for (size_t p = 0; p < P; ++p) cross += u[p] * w[p];
        const double score = cross / std::sqrt(bb * centered_norm2_[k] + 1e-30);
        if (score > best_score) best_score = score, f.digit = d, f.dx = dx, f.dy = dy;
      }
  return f;
}

}  // namespace dgrl
