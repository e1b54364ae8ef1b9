#pragma once
// dgrl demo factorization (src/cli/demo.cpp). Returns the process exit code and throws
// dgrl::Error for bad input (main turns it into one line and exit code 2).
#include <cstdint>
#include <string>

namespace CLI {
class App;
}

namespace dgrl::cli {

// dgrl demo factorization --out DIR [--steps N] [--seed S] [--groups G] [--codes L]
//                         [--group-dim D] [--colors C] [--lr LR] [--json]
// The seed's factorization demo (src/agent/factorization_demo.h) into DIR: factorization.json
// (settings, final numbers, curve), factorization.png (the figure), curve.csv. Each file is
// written atomically. Prints the curve as it goes and the final numbers (or the JSON).
struct DemoFactorizationCommand {
  std::string out;
  int steps = 10000;
  uint64_t seed = 0;
  int groups = 2, codes = 256, group_dim = 15;
  int colors = 8;
  double lr = 3e-3;
  int eval_every = 1000;
  bool json = false;
};
int demo_factorization(const DemoFactorizationCommand& c);

// Registers `demo` on the app with its `factorization` verb bound to c; returns the verb.
CLI::App* add_demo_command(CLI::App& app, DemoFactorizationCommand& c);

}  // namespace dgrl::cli
