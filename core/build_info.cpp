#include "core/build_info.h"

namespace dgrl {

std::string build_version() {
  std::string v = std::string(build_version_number()) + "+" + build_commit();
  if (build_dirty()) v += ".dirty";
  return v;
}

}  // namespace dgrl
