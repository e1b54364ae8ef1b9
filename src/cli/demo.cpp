#include <CLI/CLI.hpp>
#include <cstdio>
#include <sstream>

#include "agent/factorization_demo.h"
#include "core/error.h"
#include "core/fs.h"
#include "demo_command.h"
#include "envs/png.h"

namespace dgrl::cli {

int demo_factorization(const DemoFactorizationCommand& c) {
  FactorizationDemoSettings s;
  s.steps = c.steps;
  s.seed = c.seed;
  s.eval_every = c.eval_every;
  s.glyphs.colors = c.colors;
  s.model.vq.groups = c.groups;
  s.model.vq.codes = c.codes;
  s.model.vq.group_dim = c.group_dim;
  s.model.vq.lr = c.lr;
  make_dirs(c.out);
  auto print = [&](const FactorizationEval& e) {
    if (c.json) return;
    std::printf(
        "step %6lld  batch mse %.4f  recon mse train %.4f held-out %.4f  read back %.2f / %.2f  "
        "composed %s / %s  digit group %d colour group %d\n",
        e.step, e.train_recon, e.recon_mse_train, e.recon_mse_heldout, e.recon_read_train,
        e.recon_read_heldout,
        e.swap_train < 0 ? "-" : std::to_string(e.swap_train).substr(0, 4).c_str(),
        e.swap_heldout < 0 ? "-" : std::to_string(e.swap_heldout).substr(0, 4).c_str(),
        e.digit_group, e.color_group);
    std::fflush(stdout);
  };
  const auto r = run_factorization_demo(s, print);
  std::ostringstream csv;
  csv << "step,train_recon,recon_mse_train,recon_mse_heldout,recon_read_train,recon_read_heldout,"
         "swap_train,swap_heldout,digit_group,color_group\n";
  for (const auto& e : r.curve)
    csv << e.step << ',' << e.train_recon << ',' << e.recon_mse_train << ',' << e.recon_mse_heldout
        << ',' << e.recon_read_train << ',' << e.recon_read_heldout << ',' << e.swap_train << ','
        << e.swap_heldout << ',' << e.digit_group << ',' << e.color_group << '\n';
  const std::string json = factorization_json(r);
  write_file_atomic(c.out + "/curve.csv", csv.str());
  write_png(c.out + "/factorization.png", r.figure, r.figure_width, r.figure_height);
  write_file_atomic(c.out + "/factorization.json", json);
  if (c.json) {
    std::fputs(json.c_str(), stdout);
    return 0;
  }
  const auto& f = r.curve.back();
  std::printf("\nnormalized mutual information I(group; factor) / H(factor):\n");
  std::printf(
      "  group   digit  colour    dx      dy   composed train / held-out (its code from B)\n");
  for (size_t g = 0; g < f.nmi.size(); ++g)
    std::printf("  %5zu  %6.3f  %6.3f  %6.3f  %6.3f   %.3f / %.3f\n", g, f.nmi[g][0], f.nmi[g][1],
                f.nmi[g][2], f.nmi[g][3], f.swap_train_by_group[g],
                f.swap_heldout_by_group.empty() ? -1.0 : f.swap_heldout_by_group[g]);
  if (f.swap_train_colour_groups >= 0) {
    std::string groups;
    for (int g : f.colour_groups) groups += (groups.empty() ? "" : ", ") + std::to_string(g);
    std::printf(
        "colour groups (NMI colour > digit): %s; composed with all of them from B: %.3f / "
        "%.3f\n",
        groups.c_str(), f.swap_train_colour_groups, f.swap_heldout_colour_groups);
  }
  std::printf("mean-image baseline mse %.4f; drawn images read back %.3f; %.0f s\n",
              r.mean_image_mse, r.truth_read, r.seconds);
  std::printf("wrote %s/factorization.json, factorization.png, curve.csv\n", c.out.c_str());
  return 0;
}

CLI::App* add_demo_command(CLI::App& app, DemoFactorizationCommand& c) {
  auto* demo = app.add_subcommand("demo", "the seed's demonstrations");
  demo->require_subcommand(1);
  auto* sub =
      demo->add_subcommand("factorization",
                           "coloured digits through G code groups: which group holds which factor, "
                           "and do unseen (digit, colour) pairs compose");
  sub->add_option("--out", c.out, "output directory")->required();
  sub->add_option("--steps", c.steps, "training updates")->check(CLI::Range(1, 100000000));
  sub->add_option("--seed", c.seed, "weights, codebooks, batches and composition pairs");
  sub->add_option("--groups", c.groups, "code groups G")->check(CLI::Range(1, 64));
  sub->add_option("--codes", c.codes, "codes per group L")->check(CLI::Range(1, 65536));
  sub->add_option("--group-dim", c.group_dim, "latent size per group")->check(CLI::Range(1, 1024));
  sub->add_option("--lr", c.lr, "Adam learning rate of encoder and decoder")
      ->check(CLI::PositiveNumber);
  sub->add_option("--colors", c.colors, "palette colours used")->check(CLI::Range(2, 8));
  sub->add_option("--eval-every", c.eval_every, "updates between curve points (0: the end only)")
      ->check(CLI::Range(0, 100000000));
  sub->add_flag("--json", c.json, "print factorization.json");
  return sub;
}

}  // namespace dgrl::cli
