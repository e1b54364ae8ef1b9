// dgrl::Error keeps its one-line promise whatever input the message quotes.
#include "core/error.h"

#include <gtest/gtest.h>

namespace dgrl {
namespace {

TEST(Error, MessagesQuotingInputStayOnOneLine) {
  Error e("f.yaml: line 3: bad escape: \n\r\t\x01\x7f end");
  EXPECT_EQ(std::string(e.what()), "f.yaml: line 3: bad escape: \\n\\r \\x01\\x7f end");
  EXPECT_EQ(one_line("plain"), "plain");
  EXPECT_EQ(std::string(RunStopped("a\nb").what()), "a\\nb");
  EXPECT_EQ(one_line("caf\xc3\xa9"), "caf\xc3\xa9");  // UTF-8 passes through
}

}  // namespace
}  // namespace dgrl
