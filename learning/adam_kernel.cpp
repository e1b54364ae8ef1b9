#include "learning/adam_kernel.h"

#include <cstdlib>
#include <cstring>

namespace dgrl::adam_kernel {

void step_generic(const Step&, float*, float*, float*, const float*, int64_t);
#if DGRL_ADAM_X86
void step_avx2(const Step&, float*, float*, float*, const float*, int64_t);
void step_avx512(const Step&, float*, float*, float*, const float*, int64_t);
#endif

Fn generic() { return &step_generic; }

#if DGRL_ADAM_X86
Fn avx2() { return __builtin_cpu_supports("avx2") ? &step_avx2 : nullptr; }
Fn avx512() { return __builtin_cpu_supports("avx512f") ? &step_avx512 : nullptr; }
#else
Fn avx2() { return nullptr; }
Fn avx512() { return nullptr; }
#endif

namespace {

struct Choice {
  Fn fn;
  const char* name;
};

Choice choose() {
  const char* want = std::getenv("DGRL_ADAM_KERNEL");
  const Choice all[] = {{avx512(), "avx512"}, {avx2(), "avx2"}, {generic(), "generic"}};
  for (const Choice& c : all)
    if (c.fn && (!want || !*want || std::strcmp(want, c.name) == 0)) return c;
  return {generic(), "generic"};  // a name this CPU cannot run falls back to the baseline
}

const Choice& chosen() {
  static const Choice c = choose();
  return c;
}

}  // namespace

Fn best() { return chosen().fn; }
const char* best_name() { return chosen().name; }

}  // namespace dgrl::adam_kernel
