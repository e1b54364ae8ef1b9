#include "agent/factorization_demo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/rng.h"

namespace dgrl {

double normalized_mutual_information(const std::vector<int64_t>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) throw Error("normalized_mutual_information: sizes differ");
  if (a.empty()) return 1.0;
  std::map<int64_t, double> pa;
  std::map<int, double> pb;
  std::map<std::pair<int64_t, int>, double> pab;
  const double w = 1.0 / a.size();
  for (size_t i = 0; i < a.size(); ++i) {
    pa[a[i]] += w;
    pb[b[i]] += w;
    pab[{a[i], b[i]}] += w;
  }
  double hb = 0, mi = 0;
  for (auto& [k, p] : pb) hb -= p * std::log(p);
  for (auto& [k, p] : pab) mi += p * std::log(p / (pa[k.first] * pb[k.second]));
  if (hb <= 1e-12) return 1.0;
  return std::clamp(mi / hb, 0.0, 1.0);
}

namespace {

constexpr int kFactors = 4;  // digit, color, dx, dy
const char* const kFactorNames[kFactors] = {"digit", "color", "dx", "dy"};
constexpr int kChunk = 500;  // images per encode/decode call

struct Data {
  std::vector<GlyphFactors> f;  // every combination and shift
  std::vector<float> x;         // f.size() x pixels
  std::vector<int> heldout;     // per image: 1 held out of training, 0 trained on
  std::vector<int> train, test;
  // training images by digit and by colour: where composition draws its sources
  std::vector<std::vector<int>> train_by_digit, train_by_color;
};

bool held_out(const FactorizationDemoSettings& s, int digit, int color) {
  return (digit + color) % s.holdout_mod == 0;
}

std::vector<int64_t> encode_all(const FactorAutoencoder& ae, const Data& d, int P) {
  const int n = static_cast<int>(d.f.size());
  std::vector<int64_t> codes;
  for (int i = 0; i < n; i += kChunk) {
    const int m = std::min(kChunk, n - i);
    auto c = ae.encode(d.x.data() + static_cast<size_t>(i) * P, m);
    codes.insert(codes.end(), c.begin(), c.end());
  }
  return codes;
}

std::vector<float> decode_all(const FactorAutoencoder& ae, const std::vector<int64_t>& codes,
                              int n) {
  const int G = ae.groups();
  std::vector<float> out;
  for (int i = 0; i < n; i += kChunk) {
    const int m = std::min(kChunk, n - i);
    std::vector<int64_t> c(codes.begin() + static_cast<size_t>(i) * G,
                           codes.begin() + static_cast<size_t>(i + m) * G);
    auto o = ae.decode(c, m);
    out.insert(out.end(), o.begin(), o.end());
  }
  return out;
}

bool reads_as(const ColorGlyphs& glyphs, const float* img, int digit, int color) {
  const auto f = glyphs.classify(img);
  return f.digit == digit && f.color == color;
}

// index of image (digit, color, 0, 0) in Data's order (ColorGlyphs::all)
int image_index(const ColorGlyphs& g, int digit, int color, int dx = 0, int dy = 0) {
  const int n = g.shifts(), j = g.settings().jitter;
  return ((digit * g.settings().colors + color) * n + dy + j) * n + dx + j;
}

// Composition pairs: a target (digit, colour) from `targets`; A an image of that digit in a
// trained colour other than the target's, B an image of that colour with a trained other digit;
// A's codes with B's codes in the groups where from_b is set. Returns the share read back as the
// target.
double swap_accuracy(const FactorAutoencoder& ae, const ColorGlyphs& glyphs, const Data& d,
                     const std::vector<int64_t>& codes, const std::vector<int>& targets,
                     const std::vector<char>& from_b, int swaps, Rng& rng) {
  const int G = ae.groups();
  const auto& by_digit = d.train_by_digit;
  const auto& by_color = d.train_by_color;
  std::vector<int64_t> mixed;
  std::vector<std::pair<int, int>> want;
  for (int k = 0; k < swaps; ++k) {
    const auto& t = d.f[targets[rng.index(targets.size())]];
    int a = -1, b = -1;
    for (int tries = 0; tries < 1000 && a < 0; ++tries) {
      const int i = by_digit[t.digit][rng.index(by_digit[t.digit].size())];
      if (d.f[i].color != t.color) a = i;
    }
    for (int tries = 0; tries < 1000 && b < 0; ++tries) {
      const int i = by_color[t.color][rng.index(by_color[t.color].size())];
      if (d.f[i].digit != t.digit) b = i;
    }
    if (a < 0 || b < 0) continue;  // one colour or one digit only: nothing to compose
    for (int g = 0; g < G; ++g)
      mixed.push_back(from_b[g] ? codes[static_cast<size_t>(b) * G + g]
                                : codes[static_cast<size_t>(a) * G + g]);
    want.push_back({t.digit, t.color});
  }
  if (want.empty()) return -1;
  const int n = static_cast<int>(want.size());
  auto out = decode_all(ae, mixed, n);
  int ok = 0;
  for (int i = 0; i < n; ++i)
    ok += reads_as(glyphs, out.data() + static_cast<size_t>(i) * ae.input_dim(), want[i].first,
                   want[i].second);
  return static_cast<double>(ok) / n;
}

FactorizationEval evaluate(const FactorAutoencoder& ae, const ColorGlyphs& glyphs, const Data& d,
                           const FactorizationDemoSettings& s, long long step) {
  const int P = glyphs.pixels(), G = ae.groups();
  const int n = static_cast<int>(d.f.size());
  FactorizationEval ev;
  ev.step = step;
  const auto codes = encode_all(ae, d, P);
  const auto recon = decode_all(ae, codes, n);
  double se[2] = {0, 0};
  int read[2] = {0, 0};
  for (int i = 0; i < n; ++i) {
    const float* x = d.x.data() + static_cast<size_t>(i) * P;
    const float* r = recon.data() + static_cast<size_t>(i) * P;
    double e = 0;
    for (int p = 0; p < P; ++p) e += (r[p] - x[p]) * (r[p] - x[p]);
    se[d.heldout[i]] += e;
    read[d.heldout[i]] += reads_as(glyphs, r, d.f[i].digit, d.f[i].color);
  }
  const double ntr = d.train.size(), nte = d.test.size();
  ev.recon_mse_train = se[0] / (ntr * P);
  ev.recon_mse_heldout = nte ? se[1] / (nte * P) : 0;
  ev.recon_read_train = read[0] / ntr;
  ev.recon_read_heldout = nte ? read[1] / nte : 0;

  ev.nmi.assign(G, std::vector<double>(kFactors, 0));
  std::vector<int> factor(n);
  for (int g = 0; g < G; ++g) {
    std::vector<int64_t> cg(n);
    for (int i = 0; i < n; ++i) cg[i] = codes[static_cast<size_t>(i) * G + g];
    for (int k = 0; k < kFactors; ++k) {
      for (int i = 0; i < n; ++i) {
        const auto& f = d.f[i];
        factor[i] = k == 0 ? f.digit : k == 1 ? f.color : k == 2 ? f.dx : f.dy;
      }
      ev.nmi[g][k] = normalized_mutual_information(cg, factor);
    }
  }
  for (int g = 1; g < G; ++g) {
    if (ev.nmi[g][0] > ev.nmi[ev.digit_group][0]) ev.digit_group = g;
    if (ev.nmi[g][1] > ev.nmi[ev.color_group][1]) ev.color_group = g;
  }
  // its own stream, so that evaluating does not change training's batches
  Rng rng(s.seed * 1000003ull + static_cast<uint64_t>(step) + 17);
  for (int g = 0; g < G; ++g) {
    std::vector<char> one(G, 0);
    one[g] = 1;
    ev.swap_train_by_group.push_back(
        swap_accuracy(ae, glyphs, d, codes, d.train, one, s.swaps, rng));
    ev.swap_train = std::max(ev.swap_train, ev.swap_train_by_group.back());
    if (d.test.empty()) continue;
    ev.swap_heldout_by_group.push_back(
        swap_accuracy(ae, glyphs, d, codes, d.test, one, s.swaps, rng));
    ev.swap_heldout = std::max(ev.swap_heldout, ev.swap_heldout_by_group.back());
  }
  std::vector<char> colour(G, 0);
  for (int g = 0; g < G; ++g)
    if (ev.nmi[g][1] > ev.nmi[g][0]) colour[g] = 1, ev.colour_groups.push_back(g);
  const int nc = static_cast<int>(ev.colour_groups.size());
  if (nc > 0 && nc < G) {
    ev.swap_train_colour_groups =
        swap_accuracy(ae, glyphs, d, codes, d.train, colour, s.swaps, rng);
    if (!d.test.empty())
      ev.swap_heldout_colour_groups =
          swap_accuracy(ae, glyphs, d, codes, d.test, colour, s.swaps, rng);
  }
  return ev;
}

// The figure (FactorizationDemoResult's comment lists the rows).
void draw_figure(const FactorAutoencoder& ae, const ColorGlyphs& glyphs, const Data& d,
                 const FactorizationDemoSettings& s, const FactorizationEval& ev,
                 FactorizationDemoResult* r) {
  const int S = glyphs.settings().size, P = glyphs.pixels(), G = ae.groups();
  const int C = glyphs.settings().colors;
  constexpr int kScale = 2, kGap = 2, R = FactorizationDemoResult::kFigureRows;
  const int cols = std::max<int>(1, r->heldout.size());
  const int cell = S * kScale + kGap;
  r->figure_width = kGap + cols * cell;
  r->figure_height = kGap + R * cell;
  r->figure.assign(static_cast<size_t>(r->figure_width) * r->figure_height * 3, 40);
  auto blit = [&](int row, int col, const float* img) {
    for (int y = 0; y < S * kScale; ++y)
      for (int x = 0; x < S * kScale; ++x)
        for (int ch = 0; ch < 3; ++ch) {
          const float v = std::clamp(img[((y / kScale) * S + x / kScale) * 3 + ch], 0.0f, 1.0f);
          r->figure[((static_cast<size_t>(kGap + row * cell + y)) * r->figure_width + kGap +
                     col * cell + x) *
                        3 +
                    ch] = static_cast<uint8_t>(std::lround(v * 255));
        }
  };
  std::vector<int64_t> codes;  // per column: truth, A, B, swap, A's digit group, B's colour group
  std::vector<int> a_idx, b_idx, t_idx;
  for (auto [digit, color] : r->heldout) {
    int ca = color, db = digit;
    do ca = (ca + 1) % C;
    while (held_out(s, digit, ca) && ca != color);
    do db = (db + 1) % ColorGlyphs::kDigits;
    while (held_out(s, db, color) && db != digit);
    t_idx.push_back(image_index(glyphs, digit, color));
    a_idx.push_back(image_index(glyphs, digit, ca));
    b_idx.push_back(image_index(glyphs, db, color));
  }
  const auto& by_group =
      ev.swap_heldout_by_group.empty() ? ev.swap_train_by_group : ev.swap_heldout_by_group;
  const int swap_group =
      static_cast<int>(std::max_element(by_group.begin(), by_group.end()) - by_group.begin());
  auto code_of = [&](int img) { return ae.encode(d.x.data() + static_cast<size_t>(img) * P, 1); };
  for (size_t c = 0; c < t_idx.size(); ++c) {
    const auto t = code_of(t_idx[c]), a = code_of(a_idx[c]), b = code_of(b_idx[c]);
    std::vector<int64_t> sw = a, ad(G, -1), bc(G, -1);
    sw[swap_group] = b[swap_group];
    ad[ev.digit_group] = a[ev.digit_group];
    bc[ev.color_group] = b[ev.color_group];
    for (const auto& v : {t, sw, ad, bc}) codes.insert(codes.end(), v.begin(), v.end());
  }
  const int n = static_cast<int>(t_idx.size());
  const auto out = ae.decode(codes, 4 * n);
  for (int c = 0; c < n; ++c) {
    auto dec = [&](int k) { return out.data() + static_cast<size_t>(4 * c + k) * P; };
    blit(0, c, d.x.data() + static_cast<size_t>(t_idx[c]) * P);
    blit(1, c, dec(0));
    blit(2, c, d.x.data() + static_cast<size_t>(a_idx[c]) * P);
    blit(3, c, d.x.data() + static_cast<size_t>(b_idx[c]) * P);
    blit(4, c, dec(1));
    blit(5, c, dec(2));
    blit(6, c, dec(3));
  }
}

}  // namespace

FactorizationDemoResult run_factorization_demo(
    const FactorizationDemoSettings& s,
    const std::function<void(const FactorizationEval&)>& progress) {
  if (s.steps < 1) throw Error("factorization demo: steps must be >= 1");
  if (s.holdout_mod < 2) throw Error("factorization demo: holdout_mod must be >= 2");
  if (s.eval_every < 0) throw Error("factorization demo: eval_every must be >= 0");
  if (s.swaps < 1) throw Error("factorization demo: swaps must be >= 1");
  const auto t0 = std::chrono::steady_clock::now();
  const ColorGlyphs glyphs(s.glyphs);
  const int P = glyphs.pixels();
  Data d;
  d.f = glyphs.all();
  d.x.resize(d.f.size() * P);
  FactorizationDemoResult r;
  r.settings = s;
  for (int digit = 0; digit < ColorGlyphs::kDigits; ++digit)
    for (int c = 0; c < s.glyphs.colors; ++c)
      if (held_out(s, digit, c)) r.heldout.push_back({digit, c});
  int truth_ok = 0;
  for (size_t i = 0; i < d.f.size(); ++i) {
    float* x = d.x.data() + i * P;
    glyphs.render(d.f[i], x);
    const bool out = held_out(s, d.f[i].digit, d.f[i].color);
    d.heldout.push_back(out);
    (out ? d.test : d.train).push_back(static_cast<int>(i));
    truth_ok += glyphs.classify(x) == d.f[i];
  }
  r.truth_read = static_cast<double>(truth_ok) / d.f.size();
  d.train_by_digit.resize(ColorGlyphs::kDigits);
  d.train_by_color.resize(s.glyphs.colors);
  for (int i : d.train) {
    d.train_by_digit[d.f[i].digit].push_back(i);
    d.train_by_color[d.f[i].color].push_back(i);
  }
  if (d.train.empty()) throw Error("factorization demo: holdout_mod leaves nothing to train on");
  {  // the mean training image's error: what a model that ignores its input gets
    std::vector<double> mean(P, 0);
    for (int i : d.train)
      for (int p = 0; p < P; ++p) mean[p] += d.x[static_cast<size_t>(i) * P + p];
    for (auto& v : mean) v /= d.train.size();
    double se = 0;
    for (int i : d.train)
      for (int p = 0; p < P; ++p) {
        const double e = d.x[static_cast<size_t>(i) * P + p] - mean[p];
        se += e * e;
      }
    r.mean_image_mse = se / (static_cast<double>(d.train.size()) * P);
  }

  FactorAutoencoder ae(P, s.model, s.seed);
  Rng rng(s.seed);
  const int B = s.model.batch_size;
  std::vector<float> batch(static_cast<size_t>(B) * P);
  double window = 0;
  int in_window = 0;
  for (long long step = 1; step <= s.steps; ++step) {
    for (int b = 0; b < B; ++b) {
      const int i = d.train[rng.index(d.train.size())];
      std::copy_n(d.x.data() + static_cast<size_t>(i) * P, P,
                  batch.data() + static_cast<size_t>(b) * P);
    }
    window += ae.train_step(batch.data(), B).recon;
    ++in_window;
    if (step == s.steps || (s.eval_every > 0 && step % s.eval_every == 0)) {
      r.curve.push_back(evaluate(ae, glyphs, d, s, step));
      r.curve.back().train_recon = window / in_window;
      window = 0, in_window = 0;
      if (progress) progress(r.curve.back());
    }
  }
  r.used_codes = ae.used_codes();
  r.perplexity = ae.perplexity();
  draw_figure(ae, glyphs, d, s, r.curve.back(), &r);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string factorization_json(const FactorizationDemoResult& r) {
  using nlohmann::json;
  const auto& s = r.settings;
  auto eval_json = [](const FactorizationEval& e) {
    json nmi = json::array();
    for (const auto& g : e.nmi) {
      json row;
      for (int k = 0; k < kFactors; ++k) row[kFactorNames[k]] = g[k];
      nmi.push_back(row);
    }
    auto opt = [](double v) { return v < 0 ? json(nullptr) : json(v); };
    return json{{"step", e.step},
                {"train_recon", e.train_recon},
                {"recon_mse_train", e.recon_mse_train},
                {"recon_mse_heldout", e.recon_mse_heldout},
                {"recon_read_train", e.recon_read_train},
                {"recon_read_heldout", e.recon_read_heldout},
                {"swap_train", opt(e.swap_train)},
                {"swap_heldout", opt(e.swap_heldout)},
                {"swap_train_by_group", e.swap_train_by_group},
                {"swap_heldout_by_group", e.swap_heldout_by_group},
                {"colour_groups", e.colour_groups},
                {"swap_train_colour_groups", opt(e.swap_train_colour_groups)},
                {"swap_heldout_colour_groups", opt(e.swap_heldout_colour_groups)},
                {"digit_group", e.digit_group},
                {"color_group", e.color_group},
                {"nmi", nmi}};
  };
  json j;
  j["settings"] = {{"seed", s.seed},
                   {"steps", s.steps},
                   {"batch_size", s.model.batch_size},
                   {"groups", s.model.vq.groups},
                   {"codes", s.model.vq.codes},
                   {"group_dim", s.model.vq.group_dim},
                   {"hidden", s.model.vq.hidden},
                   {"lr", s.model.vq.lr},
                   {"commitment", s.model.vq.commitment},
                   {"decay", s.model.vq.decay},
                   {"image_size", s.glyphs.size},
                   {"colors", s.glyphs.colors},
                   {"jitter", s.glyphs.jitter},
                   {"holdout_mod", s.holdout_mod},
                   {"swaps", s.swaps}};
  json held = json::array();
  for (auto [digit, color] : r.heldout)
    held.push_back({{"digit", digit}, {"color", ColorGlyphs::color_name(color)}});
  j["heldout"] = held;
  j["final"] = eval_json(r.curve.back());
  j["mean_image_mse"] = r.mean_image_mse;
  j["truth_read"] = r.truth_read;
  j["used_codes"] = r.used_codes;
  j["perplexity"] = r.perplexity;
  j["seconds"] = r.seconds;
  json curve = json::array();
  for (const auto& e : r.curve) curve.push_back(eval_json(e));
  j["curve"] = curve;
  j["figure_rows"] = {"unseen (digit, colour)",
                      "its reconstruction",
                      "A: digit d, other colour",
                      "B: colour c, other digit",
                      "A's codes with B's colour-group code",
                      "A's digit group alone (others zeroed)",
                      "B's colour group alone (others zeroed)"};
  return j.dump(2) + "\n";
}

}  // namespace dgrl
