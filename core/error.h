#pragma once
// Setup misuse (bad config, bad maze file, bad checkpoint) throws dgrl::Error with a one-line
// message that names the file, the field and the fix. Expected outcomes are status values, not
// exceptions. The CLI turns an Error into one line on stderr and exit code 2, and a RunStopped
// (a guard stopped training, e.g. on a NaN loss; the run directory is intact) into exit code 3.
#include <stdexcept>
#include <string>

namespace dgrl {

// The message with line breaks and other control characters written as escapes (\n, \xNN):
// messages quote user input (a YAML parser's complaint about the file, a bad value), and that
// input must not break the one-line promise.
std::string one_line(const std::string& text);

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(one_line(what)) {}
};

class RunStopped : public Error {
 public:
  explicit RunStopped(const std::string& what) : Error(what) {}
};

}  // namespace dgrl
