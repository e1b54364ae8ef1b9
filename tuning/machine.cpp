#include "tuning/machine.h"

#include <fstream>
#include <sstream>

namespace dgrl {

namespace {

// the value after "key<tabs>: " on a cpuinfo line, when the line's key is `key`
bool field(const std::string& line, const std::string& key, std::string* value) {
  const auto colon = line.find(':');
  if (colon == std::string::npos) return false;
  auto name = line.substr(0, colon);
  name.erase(name.find_last_not_of(" \t") + 1);
  if (name != key) return false;
  auto v = line.substr(colon + 1);
  v.erase(0, v.find_first_not_of(" \t"));
  v.erase(v.find_last_not_of(" \t\r") + 1);
  *value = v;
  return true;
}

}  // namespace

std::string describe_cpuinfo(const std::string& cpuinfo) {
  std::istringstream in(cpuinfo);
  std::string line, model_name, family, model, v;
  int cpus = 0;
  while (std::getline(in, line)) {
    if (field(line, "processor", &v)) ++cpus;
    // the first processor's fields stand for all: a VM's vCPUs are one model
    if (model_name.empty() && field(line, "model name", &v)) model_name = v;
    if (family.empty() && field(line, "cpu family", &v)) family = v;
    if (model.empty() && field(line, "model", &v)) model = v;
  }
  std::string out = model_name.empty() ? "unknown CPU" : model_name;
  if (!family.empty() || !model.empty())
    out += " (family " + (family.empty() ? "?" : family) + " model " +
           (model.empty() ? "?" : model) + ")";
  if (cpus > 0) out += ", " + std::to_string(cpus) + (cpus == 1 ? " CPU" : " CPUs");
  return out;
}

std::string cpu_description() {
  // read once per process: every evaluation file and history entry carries it, and the CPU
  // does not change under a running process
  static const std::string description = [] {
    std::ifstream f("/proc/cpuinfo");
    std::stringstream ss;
    ss << f.rdbuf();
    std::string out = describe_cpuinfo(ss.str());
#if defined(__x86_64__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f"))
      out += ", AVX-512";
    else if (__builtin_cpu_supports("avx2"))
      out += ", AVX2";
    else if (__builtin_cpu_supports("avx"))
      out += ", AVX";
#endif
    return out;
  }();
  return description;
}

}  // namespace dgrl
