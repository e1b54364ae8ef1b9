// dgrl demo distractors-data / dgrl demo distractors (demo_command.h).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "agent/distractors_study.h"
#include "core/error.h"
#include "core/fs.h"
#include "demo_command.h"
#include "envs/png.h"

namespace dgrl::cli {

int demo_distractors_data(const DemoDistractorsDataCommand& c) {
  ArmDistractorsSettings s;
  s.frame_px = c.px;
  const auto t0 = std::chrono::steady_clock::now();
  const auto d = generate_arm_distractors(s, c.samples, c.seed);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  save_arm_distractors(d, c.out);
  const int px = s.frame_px, views = ArmDistractors::kViews;
  for (int t = 0; t < std::min(c.pictures, d.samples); ++t) {
    // the views side by side, the frame above its clean frame
    std::vector<uint8_t> pic(size_t(2) * px * views * px * 3);
    for (int half = 0; half < 2; ++half) {
      const uint8_t* f = (half == 0 ? d.frames : d.clean).data() + size_t(t) * d.frame_bytes();
      for (int v = 0; v < views; ++v)
        for (int y = 0; y < px; ++y)
          std::copy_n(f + ((size_t(v) * px + y) * px) * 3, size_t(px) * 3,
                      pic.data() + ((size_t(half * px + y) * views * px) + size_t(v) * px) * 3);
    }
    write_png(c.out + "/sample" + std::to_string(t) + ".png", pic, views * px, 2 * px);
  }
  std::printf(
      "wrote %s: %d samples of %d views at %dx%d (and clean frames), %.1f s (%.0f samples/s, "
      "4 renders each)\n",
      c.out.c_str(), d.samples, views, px, px, secs, d.samples / secs);
  return 0;
}

int demo_distractors(const DemoDistractorsCommand& c) {
  DistractorsStudySettings s;
  s.model = c.model;
  s.model_settings = distractor_model_named(c.model);
  s.steps = c.steps;
  s.seed = c.seed;
  s.probe.steps = c.probe_steps;
  s.decoder_probe_steps = c.decoder_probe_steps;
  if (file_exists(c.out + "/result.json"))
    throw Error(c.out + "/result.json exists (choose a new --out or remove it)");
  const auto data = load_arm_distractors(c.data);
  make_dirs(c.out);
  auto print = [&](const DistractorsStudyPoint& p) {
    if (c.json) return;
    std::printf("step %6lld  task %.4f  accuracy %.3f  commit %.4f  kl %.3f\n", p.step, p.task,
                p.accuracy, p.commit, p.kl);
    std::fflush(stdout);
  };
  const auto r = run_distractors_study(data, s, print);
  std::ostringstream csv;
  csv << "step,task,accuracy,commit,kl\n";
  for (const auto& p : r.curve)
    csv << p.step << ',' << p.task << ',' << p.accuracy << ',' << p.commit << ',' << p.kl << '\n';
  write_file_atomic(c.out + "/curve.csv", csv.str());
  if (!r.swap_picture.empty())
    write_png(c.out + "/swap.png", r.swap_picture, r.swap_width, r.swap_height);
  const std::string json = distractors_study_json(r);
  write_file_atomic(c.out + "/result.json", json);
  if (c.json) {
    std::fputs(json.c_str(), stdout);
    return 0;
  }
  std::printf(
      "\n%s: state accuracy %.3f (chance %.3f)  image noise %.4f (mean frame %.4f)  temporal noise "
      "R^2 %.3f  lamp accuracy %.3f (chance %.3f)  train %.0f s, probes %.0f s\n",
      c.model.c_str(), r.state_accuracy, r.state_chance, r.image_noise, r.image_noise_mean,
      r.temporal_noise, r.lamp_accuracy, r.lamp_chance, r.train_seconds, r.probe_seconds);
  for (size_t g = 0; g < r.group_nmi.size(); ++g) {
    std::printf("  group %zu NMI (cell, lamps..., scene):", g);
    for (double v : r.group_nmi[g]) std::printf(" %.3f", v);
    std::printf("\n");
  }
  std::printf("wrote %s/result.json, curve.csv%s\n", c.out.c_str(),
              r.swap_picture.empty() ? "" : ", swap.png");
  return 0;
}

std::pair<CLI::App*, CLI::App*> add_distractors_commands(CLI::App& demo,
                                                         DemoDistractorsDataCommand& data,
                                                         DemoDistractorsCommand& study) {
  auto* d = demo.add_subcommand(
      "distractors-data",
      "the simulated arm among video and lamp distractors: an offline data set of random moves");
  d->add_option("--out", data.out, "data set directory (must not exist)")->required();
  d->add_option("--samples", data.samples, "samples (one per move)")->check(CLI::Range(2, 1000000));
  d->add_option("--seed", data.seed, "the arm's moves and the distractors");
  d->add_option("--px", data.px, "frame size per camera")->check(CLI::Range(16, 256));
  d->add_option("--pictures", data.pictures, "first samples written as PNGs")
      ->check(CLI::Range(0, 1000));
  auto* s = demo.add_subcommand(
      "distractors",
      "train one representation on the distractors data and probe it: state accuracy, image "
      "noise, temporal noise");
  s->add_option("--data", study.data, "data set directory (dgrl demo distractors-data)")
      ->required();
  s->add_option("--model", study.model,
                "autoencoder | autoencoder_dgrl | inverse | inverse_dgrl | inverse_dgrl_vib");
  s->add_option("--out", study.out, "output directory")->required();
  s->add_option("--steps", study.steps, "training updates")->check(CLI::Range(1, 100000000));
  s->add_option("--seed", study.seed, "weights, batches and probes");
  s->add_option("--probe-steps", study.probe_steps, "Adam steps of each classifier probe")
      ->check(CLI::Range(1, 1000000));
  s->add_option("--decoder-probe-steps", study.decoder_probe_steps,
                "Adam steps of the image-noise decoder")
      ->check(CLI::Range(1, 1000000));
  s->add_flag("--json", study.json, "print result.json");
  return {d, s};
}

}  // namespace dgrl::cli
