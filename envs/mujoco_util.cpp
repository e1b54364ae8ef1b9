#include "envs/mujoco_util.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "core/error.h"

namespace dgrl {
namespace {

// mj_loadXML goes through MuJoCo's global XML parser state; serialise it so envs can be built
// from several threads (VecEnv factories, parallel tests).
std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

std::string env_rng_state(const Rng& rng, uint64_t eval_episodes) {
  return rng.state() + "|" + std::to_string(eval_episodes);
}

void parse_env_rng_state(const std::string& s, const std::string& who, Rng* rng,
                         uint64_t* eval_episodes) {
  size_t bar = s.rfind('|');
  const std::string what = who + ": rng state: ";
  if (bar == std::string::npos)
    throw Error(what + "expected '<engine state>|<eval counter>' (corrupted checkpoint?)");
  uint64_t counter = 0;
  try {
    size_t used = 0;
    const std::string tail = s.substr(bar + 1);
    counter = std::stoull(tail, &used);
    if (used != tail.size() || tail.empty() || tail[0] == '-') throw std::invalid_argument(tail);
  } catch (const std::exception&) {
    throw Error(what + "cannot parse the eval counter '" + s.substr(bar + 1) +
                "' (corrupted checkpoint?)");
  }
  Rng r;
  r.set_state(s.substr(0, bar));
  *rng = r;
  *eval_episodes = counter;
}

std::string mj_num(double v) {
  char buf[32];
  for (int prec = 6; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

mjModel_* load_mjcf(const std::string& xml, const std::string& who) {
  // mjVFS holds fixed arrays of 2000 names (~2 MB): keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "generated.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
    throw Error(who + ": cannot create MuJoCo VFS file for the generated MJCF");
  int id = mj_findFileVFS(vfs.get(), file);
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[id]));
  char err[1024] = {0};
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(load_mutex());
    m = mj_loadXML(file, vfs.get(), err, sizeof err);
  }
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw Error(who + ": MuJoCo rejected the generated MJCF: " + err);
  return m;
}

}  // namespace dgrl
