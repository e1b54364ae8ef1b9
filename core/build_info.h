#pragma once
// Which build this binary is: the git commit its sources came from, so a run directory can say
// which code trained each stretch of it (history.json) and results can name their commit.
#include <string>

namespace dgrl {

const char* build_commit();          // short hash; "unknown" outside a git checkout
bool build_dirty();                  // tracked files differed from that commit at build time
const char* build_version_number();  // the project version, e.g. "0.1.0"
// "0.1.0+c40fa76", with ".dirty" appended for a dirty tree
std::string build_version();

}  // namespace dgrl
