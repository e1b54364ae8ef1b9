#include "agent/distractors_study.h"

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "agent/factorization_demo.h"  // normalized_mutual_information
#include "core/error.h"
#include "core/rng.h"

namespace dgrl {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double commonest_share(const std::vector<int>& labels, const std::vector<int>& idx, int classes) {
  std::vector<int> n(classes, 0);
  for (int i : idx) ++n[labels[i]];
  return double(*std::max_element(n.begin(), n.end())) / double(idx.size());
}

// Pastes a views x px x px x 3 frame as one row (views side by side) at 2x into the picture.
void paste(std::vector<uint8_t>& pic, int pic_w, const uint8_t* frame, int views, int px, int row) {
  for (int v = 0; v < views; ++v)
    for (int y = 0; y < px; ++y)
      for (int x = 0; x < px; ++x)
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            const int X = 2 * (v * px + x) + dx + 2 * v, Y = row * (2 * px + 2) + 2 * y + dy;
            for (int c = 0; c < 3; ++c)
              pic[(size_t(Y) * pic_w + X) * 3 + c] = frame[((size_t(v) * px + y) * px + x) * 3 + c];
          }
}

}  // namespace

std::vector<std::string> distractor_model_names() {
  return {"autoencoder", "autoencoder_dgrl", "inverse", "inverse_dgrl", "inverse_dgrl_vib"};
}

DistractorModelSettings distractor_model_named(const std::string& name) {
  DistractorModelSettings s;
  s.objective = name.rfind("autoencoder", 0) == 0 ? "autoencoder" : "inverse";
  s.dgrl = name.find("_dgrl") != std::string::npos;
  s.vib = name.find("_vib") != std::string::npos;
  const auto names = distractor_model_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string valid;
    for (const auto& n : names) valid += (valid.empty() ? "" : " | ") + n;
    throw Error("distractors study: model '" + name + "' is unknown (" + valid + ")");
  }
  return s;
}

DistractorsStudyResult run_distractors_study(
    const ArmDistractorsData& data, const DistractorsStudySettings& s,
    const std::function<void(const DistractorsStudyPoint&)>& progress) {
  if (s.steps < 1 || s.block < 2 || s.log_every < 1 || s.decoder_probe_steps < 1)
    throw Error("distractors study: steps, log_every, decoder_probe_steps >= 1 and block >= 2");
  const int n = data.samples, px = data.settings.frame_px, views = ArmDistractors::kViews;
  if (n < 5 * s.block)
    throw Error("distractors study: " + std::to_string(n) + " samples are fewer than 5 blocks of " +
                std::to_string(s.block));
  DistractorsStudyResult r;
  r.settings = s;
  std::vector<int> train, test;
  for (int t = 0; t < n; ++t) ((t / s.block) % 5 == 4 ? test : train).push_back(t);
  r.train_samples = int(train.size());
  r.test_samples = int(test.size());

  const auto t0 = std::chrono::steady_clock::now();
  DistractorModel model(px, views, s.model_settings, s.seed);
  const auto& ms = model.settings();
  const bool inverse = ms.objective == "inverse";
  Rng rng(derive_seed(s.seed, "distractor batches"));
  DistractorsStudyPoint acc;
  int in_point = 0;
  for (int step = 1; step <= s.steps; ++step) {
    std::vector<int> idx, later, k, actions;
    while (int(idx.size()) < ms.batch) {
      const int t = train[rng.index(train.size())];
      if (!inverse) {
        idx.push_back(t);
        continue;
      }
      const int kk = 1 + int(rng.index(ms.max_k));
      if (t + kk >= n || (t + kk) / s.block != t / s.block) continue;  // inside the block
      idx.push_back(t);
      later.push_back(t + kk);
      k.push_back(kk);
      actions.push_back(data.action[t]);
    }
    const auto st = model.train_step(data.frames.data(), idx, later, k, actions);
    acc.task += st.task, acc.accuracy += st.accuracy, acc.commit += st.commit, acc.kl += st.kl;
    ++in_point;
    if (step % s.log_every == 0 || step == s.steps) {
      DistractorsStudyPoint p;
      p.step = step;
      p.task = acc.task / in_point, p.accuracy = acc.accuracy / in_point;
      p.commit = acc.commit / in_point, p.kl = acc.kl / in_point;
      r.curve.push_back(p);
      if (progress) progress(p);
      acc = {};
      in_point = 0;
    }
  }
  r.train_seconds = seconds_since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  // The probes learn and are scored on the held-out blocks alone, which the representation never
  // saw: every other held-out sample trains them, the rest scores them. Both halves then share
  // the held-out blocks' video scenes, so that a representation that keeps the screen lets a
  // probe read the time from it (a scene the probe never saw says nothing about its time).
  std::vector<int> ptrain, ptest;
  for (size_t i = 0; i < test.size(); ++i) (i % 2 == 0 ? ptrain : ptest).push_back(int(i));
  const std::vector<float> x = model.represent(data.frames.data(), test);
  const int dim = model.latent_dim();
  std::vector<int> cell(data.cell.begin(), data.cell.end());
  auto rows_of = [&](const std::vector<int>& f) {  // a per-sample label, in the rows of x
    std::vector<int> out(test.size());
    for (size_t i = 0; i < test.size(); ++i) out[i] = f[test[i]];
    return out;
  };
  const std::vector<int> cell_x = rows_of(cell);
  r.state_accuracy = probe_accuracy(x, dim, cell_x, ArmDistractors::kCells, ptrain, ptest, s.probe,
                                    derive_seed(s.seed, "probe cell"));
  r.state_chance = commonest_share(cell_x, ptest, ArmDistractors::kCells);
  std::vector<float> time(test.size());
  for (size_t i = 0; i < test.size(); ++i) time[i] = float(test[i]) / float(n);
  r.temporal_noise = probe_r2(x, dim, time, ptrain, ptest, s.probe, derive_seed(s.seed, "probe t"));
  const int lamps = data.settings.lamps;
  std::vector<std::vector<int>> lamp(lamps, std::vector<int>(n));
  for (int l = 0; l < lamps; ++l) {
    for (int t = 0; t < n; ++t) lamp[l][t] = data.lamp[size_t(t) * lamps + l];
    const std::vector<int> lamp_x = rows_of(lamp[l]);
    r.lamp_accuracy += probe_accuracy(x, dim, lamp_x, ArmDistractors::kLampColours, ptrain, ptest,
                                      s.probe, derive_seed(s.seed, "probe lamp")) /
                       lamps;
    r.lamp_chance += commonest_share(lamp_x, ptest, ArmDistractors::kLampColours) / lamps;
  }
  ProbeSettings dp = s.probe;
  dp.steps = s.decoder_probe_steps;
  const size_t fb = data.frame_bytes();
  std::vector<uint8_t> clean_x(test.size() * fb);  // the clean frames, in the rows of x
  for (size_t i = 0; i < test.size(); ++i)
    std::copy_n(data.clean.data() + size_t(test[i]) * fb, fb, clean_x.data() + i * fb);
  r.image_noise = probe_decoder_mse(x, dim, clean_x.data(), views, px, ptrain, ptest, dp,
                                    derive_seed(s.seed, "probe clean"));
  {
    // the probes' mean clean training frame as the prediction of every scored frame
    std::vector<double> mean(fb, 0.0);
    for (int i : ptrain)
      for (size_t b = 0; b < fb; ++b) mean[b] += clean_x[size_t(i) * fb + b] / 255.0;
    for (double& v : mean) v /= double(ptrain.size());
    double sse = 0;
    for (int i : ptest)
      for (size_t b = 0; b < fb; ++b) {
        const double e = clean_x[size_t(i) * fb + b] / 255.0 - mean[b];
        sse += e * e;
      }
    r.image_noise_mean = sse / (double(ptest.size()) * double(fb));
  }
  if (model.groups() > 0) {
    const auto codes = model.codes(data.frames.data(), test);
    const int G = model.groups();
    std::vector<int> scene(n);
    for (int t = 0; t < n; ++t) scene[t] = data.scene[t];
    std::vector<std::vector<int>> factors{cell_x};  // cell, each lamp, scene, in the rows of x
    for (int l = 0; l < lamps; ++l) factors.push_back(rows_of(lamp[l]));
    factors.push_back(rows_of(scene));
    for (int g = 0; g < G; ++g) {
      std::vector<int64_t> code(test.size());
      for (size_t i = 0; i < test.size(); ++i) code[i] = codes[i * G + g];
      std::vector<double> row;
      for (const auto& f : factors) row.push_back(normalized_mutual_information(code, f));
      r.group_nmi.push_back(row);
    }
    r.perplexity = model.perplexity();
    if (ms.objective == "autoencoder") {
      // A: the first test sample; B: the first later test sample with another cell and another
      // colour of lamp 0
      r.swap_a = test.front();
      for (int t : test)
        if (cell[t] != cell[r.swap_a] && lamp[0][t] != lamp[0][r.swap_a]) {
          r.swap_b = t;
          break;
        }
      if (r.swap_b < 0) r.swap_b = test.back();
      const auto ab = model.codes(data.frames.data(), {r.swap_a, r.swap_b});
      std::vector<int64_t> tuples(ab.begin(), ab.end());
      for (int g = 0; g < G; ++g) {
        std::vector<int64_t> t(ab.begin(), ab.begin() + G);
        t[g] = ab[G + g];
        tuples.insert(tuples.end(), t.begin(), t.end());
      }
      const auto imgs = model.decode_codes(tuples, 2 + G);
      const size_t fb = data.frame_bytes();
      const int rows = 4 + G;
      r.swap_width = 2 * views * px + 2 * (views - 1);
      r.swap_height = rows * (2 * px + 2) - 2;
      r.swap_picture.assign(size_t(r.swap_width) * r.swap_height * 3, 255);
      paste(r.swap_picture, r.swap_width, data.frames.data() + size_t(r.swap_a) * fb, views, px, 0);
      paste(r.swap_picture, r.swap_width, data.frames.data() + size_t(r.swap_b) * fb, views, px, 1);
      for (int i = 0; i < 2 + G; ++i)
        paste(r.swap_picture, r.swap_width, imgs.data() + size_t(i) * fb, views, px, 2 + i);
    }
  }
  r.probe_seconds = seconds_since(t1);
  return r;
}

std::string distractors_study_json(const DistractorsStudyResult& r) {
  using nlohmann::json;
  const auto& s = r.settings;
  const auto& m = s.model_settings;
  json curve = json::array();
  for (const auto& p : r.curve)
    curve.push_back({{"step", p.step},
                     {"task", p.task},
                     {"accuracy", p.accuracy},
                     {"commit", p.commit},
                     {"kl", p.kl}});
  json j = {{"model", s.model},
            {"settings",
             {{"objective", m.objective},
              {"dgrl", m.dgrl},
              {"vib", m.vib},
              {"groups", m.vq.groups},
              {"codes", m.vq.codes},
              {"group_dim", m.vq.group_dim},
              {"latent", m.latent},
              {"vib_beta", m.vib_beta},
              {"max_k", m.max_k},
              {"lr", m.lr},
              {"batch", m.batch},
              {"steps", s.steps},
              {"seed", s.seed},
              {"block", s.block},
              {"probe",
               {{"hidden", s.probe.hidden},
                {"steps", s.probe.steps},
                {"batch", s.probe.batch},
                {"lr", s.probe.lr},
                {"decoder_steps", s.decoder_probe_steps}}}}},
            {"train_samples", r.train_samples},
            {"test_samples", r.test_samples},
            {"state_accuracy", r.state_accuracy},
            {"state_chance", r.state_chance},
            {"image_noise", r.image_noise},
            {"image_noise_mean_frame", r.image_noise_mean},
            {"temporal_noise", r.temporal_noise},
            {"lamp_accuracy", r.lamp_accuracy},
            {"lamp_chance", r.lamp_chance},
            {"group_nmi_factors", "cell, lamp 0 .. lamp L-1, scene"},
            {"group_nmi", r.group_nmi},
            {"perplexity", r.perplexity},
            {"train_seconds", r.train_seconds},
            {"probe_seconds", r.probe_seconds},
            {"curve", curve}};
  if (r.swap_a >= 0)
    j["swap_picture"] = {{"a", r.swap_a},
                         {"b", r.swap_b},
                         {"rows", "A, B, recon A, recon B, A with group g from B (g = 0..G-1)"}};
  return j.dump(2) + "\n";
}

}  // namespace dgrl
