#pragma once
// ColorGlyphs: the images of the seed's factorization demo (appendix A, "color-mnist"), drawn
// procedurally: this machine downloads no datasets, and a drawn image has known factors, so what
// a decoder produces can be read back exactly (classify) instead of judged by eye.
//
// An image is size x size RGB (HWC, floats in [0, 1], black background) holding one digit 0-9
// from a 5x7 bitmap font, each font pixel drawn as a scale x scale block, in one of the palette's
// colours, shifted by (dx, dy) in [-jitter, jitter] pixels from the centre. Its factors are
// (digit, color, dx, dy); the demo asks whether the quantizer's code groups split them.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace dgrl {

struct GlyphSettings {
  int size = 28;   // image side in pixels (MNIST's 28)
  int scale = 3;   // pixels per font pixel: a digit is 5*scale x 7*scale
  int jitter = 2;  // largest shift from the centre, in pixels, per axis
  int colors = 8;  // palette entries used (1..kMaxColors)
};

struct GlyphFactors {
  int digit = 0;  // 0..9
  int color = 0;  // palette index, 0..colors-1
  int dx = 0;     // horizontal shift, -jitter..jitter
  int dy = 0;     // vertical shift, -jitter..jitter
  bool operator==(const GlyphFactors& o) const {
    return digit == o.digit && color == o.color && dx == o.dx && dy == o.dy;
  }
};

class ColorGlyphs {
 public:
  static constexpr int kDigits = 10;
  static constexpr int kMaxColors = 8;

  // Throws dgrl::Error naming the field when a digit of the largest shift would not fit, or
  // colors is out of range.
  explicit ColorGlyphs(GlyphSettings s = {});

  const GlyphSettings& settings() const { return s_; }
  int pixels() const { return s_.size * s_.size * 3; }  // floats per image
  int shifts() const { return 2 * s_.jitter + 1; }      // values of dx (and of dy)
  // every factor combination, digit-major: kDigits * colors * shifts()^2 entries
  std::vector<GlyphFactors> all() const;
  static std::string color_name(int color);
  static std::array<float, 3> color_rgb(int color);

  // Draws f into out (pixels() floats). Throws dgrl::Error for factors out of range.
  void render(const GlyphFactors& f, float* out) const;

  // Reads the factors back from any image (a decoder's output, say): the colour is the palette
  // entry nearest to the mean colour of the image's bright pixels (max channel above half the
  // image's brightest), scaled so that its largest channel is 1 as in every palette entry; the
  // digit and shift the template (over every digit and shift) with the
  // highest normalized cross-correlation with the image's brightness (max over channels). An
  // image with no pixel above 0.05 is read as digit -1, color -1.
  GlyphFactors classify(const float* img) const;

 private:
  // glyph brightness (0/1) of digit d at shift (dx, dy): size x size
  const std::vector<float>& mask(int digit, int dx, int dy) const;
  size_t mask_index(int digit, int dx, int dy) const;  // into masks_ and centered_
  GlyphSettings s_;
  std::vector<std::vector<float>> masks_;  // [digit][shift index], each size x size
  // each mask minus its mean, and its squared norm: classify's correlation, computed once
  std::vector<std::vector<double>> centered_;
  std::vector<double> centered_norm2_;
};

}  // namespace dgrl
