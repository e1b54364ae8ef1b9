// Every instruction set's Adam kernel gives the bits of the baseline one, on buffers whose sizes
// leave a tail after the widest vectors, with and without weight decay, over several steps.
#include "learning/adam_kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace dgrl {
namespace {

struct Buffers {
  std::vector<float> w, m, v;
};

// Buffers after `steps` Adam steps of `fn` on the gradients of one seeded stream.
Buffers run(adam_kernel::Fn fn, float wd, int64_t n, int steps) {
  std::mt19937 gen(7);
  std::normal_distribution<float> normal(0.f, 1.f);
  Buffers b{std::vector<float>(n), std::vector<float>(n, 0.f), std::vector<float>(n, 0.f)};
  for (auto& x : b.w) x = normal(gen);
  std::vector<float> g(n);
  for (int t = 1; t <= steps; ++t) {
    for (auto& x : g) x = 1e-3f * normal(gen) * (t % 3 == 0 ? 1e3f : 1.f);
    adam_kernel::Step s{};
    s.b1 = 0.9f;
    s.b2 = 0.999f;
    s.omb1 = static_cast<float>(1.0 - 0.9);
    s.omb2 = static_cast<float>(1.0 - 0.999);
    s.wd = wd;
    s.eps = 1e-8f;
    s.step_size = static_cast<float>(1e-3 / (1.0 - std::pow(0.9, t)));
    s.sqrt_bc2 = static_cast<float>(std::sqrt(1.0 - std::pow(0.999, t)));
    fn(s, b.w.data(), b.m.data(), b.v.data(), g.data(), n);
  }
  return b;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(AdamKernel, EveryInstructionSetGivesTheBaselineBits) {
  const struct {
    const char* name;
    adam_kernel::Fn fn;
  } kernels[] = {{"avx2", adam_kernel::avx2()}, {"avx512", adam_kernel::avx512()}};
  int compared = 0;
  for (float wd : {0.f, 1e-4f})
    for (int64_t n : {int64_t{1}, int64_t{37}, int64_t{90300}}) {
      const Buffers want = run(adam_kernel::generic(), wd, n, 5);
      ASSERT_NE(want.w[0], 0.f);
      for (const auto& k : kernels) {
        if (!k.fn) continue;  // this CPU (or build) does not have it
        const Buffers got = run(k.fn, wd, n, 5);
        EXPECT_TRUE(same_bits(got.w, want.w) && same_bits(got.m, want.m) &&
                    same_bits(got.v, want.v))
            << k.name << " wd " << wd << " n " << n;
        ++compared;
      }
    }
  if (compared == 0) GTEST_SKIP() << "no vector kernel on this CPU to compare with the baseline";
}

TEST(AdamKernel, TheChosenOneIsOneOfThem) {
  const std::string name = adam_kernel::best_name();
  const adam_kernel::Fn fn = adam_kernel::best();
  EXPECT_TRUE((name == "generic" && fn == adam_kernel::generic()) ||
              (name == "avx2" && fn == adam_kernel::avx2()) ||
              (name == "avx512" && fn == adam_kernel::avx512()))
      << name;
}

}  // namespace
}  // namespace dgrl
