#pragma once
// Which machine this is, in one line, for run histories and results: a run's wall clock means
// little without it. The CPU's model name alone does not tell two machines apart: VMs report
// "AMD EPYC" for a 2.0 GHz Zen 1 and for an AVX-512 Zen 5 alike (bench/results/wall_clock.md),
// so the family and model numbers and the widest vector extension go with it.
#include <string>

namespace dgrl {

// From /proc/cpuinfo's text: "AMD EPYC (family 23 model 1), 2 CPUs", or "unknown CPU" when it
// names none. Pure, for tests.
std::string describe_cpuinfo(const std::string& cpuinfo);

// describe_cpuinfo of this machine's /proc/cpuinfo, then the widest vector extension this CPU
// runs: "AMD EPYC (family 23 model 1), 2 CPUs, AVX2".
std::string cpu_description();

}  // namespace dgrl
