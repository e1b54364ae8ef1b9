#pragma once
// Shared by the libFuzzer harnesses: a parser may reject its input only with dgrl::Error (the
// one-line message the CLI prints). Any other exception, a crash, a hang or a sanitizer report is
// a finding.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/error.h"

namespace dgrl {

template <typename F>
void expect_clean_rejection(F&& parse) {
  try {
    parse();
  } catch (const Error& e) {
    std::string m = e.what();
    if (m.empty() || m.find('\n') != std::string::npos) {
      std::fprintf(stderr, "error message is not one line: [%s]\n", m.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "escaped exception (not dgrl::Error): %s\n", e.what());
    std::abort();
  }
}

}  // namespace dgrl
