// ConfigSchema (core/config.h): unknown keys, wrong types and ranges name the file and key. The
// run config built on it is tested in tests/agent/settings_test.cpp.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/config.h"
#include "core/error.h"
#include "test_util.h"

namespace dgrl {
namespace {

TEST(ConfigSchema, TypedFieldsAndRanges) {
  double d = 1;
  int i = 2;
  bool b = false;
  std::string s = "a";
  std::vector<int> v;
  ConfigSchema c;
  c.add("x.d", &d, "a double", 0, 10);
  c.add("x.i", &i, "an int", 1, 5);
  c.add("b", &b, "a bool");
  c.add("s", &s, "a choice", {"a", "b"});
  c.add("v", &v, "a list");
  c.apply_overrides({"x.d=2.5", "x.i=4", "b=true", "s=b", "v=3,4"});
  EXPECT_EQ(d, 2.5);
  EXPECT_EQ(i, 4);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "b");
  EXPECT_EQ(v, (std::vector<int>{3, 4}));
  c.set("x.i", "3e0", "f");  // 1e5-style integers are accepted
  EXPECT_EQ(i, 3);
  long long big = 0;
  c.add("big", &big, "a large integer", 0, 1LL << 62);
  c.set("big", "4611686018427387903", "f");  // exact beyond double precision
  EXPECT_EQ(big, 4611686018427387903LL);
  EXPECT_NE(error_of([&] { c.set("x.d", "11", "f.yaml"); }).find("f.yaml: x.d"), std::string::npos);
  EXPECT_NE(error_of([&] { c.set("x.i", "2.5", "f"); }).find("integer"), std::string::npos);
  EXPECT_NE(error_of([&] { c.set("b", "yes", "f"); }).find("true or false"), std::string::npos);
  EXPECT_NE(error_of([&] { c.set("s", "c", "f"); }).find("one of {a, b}"), std::string::npos);
  EXPECT_NE(error_of([&] { c.set("v", "3,-1", "f"); }).find("positive"), std::string::npos);
  EXPECT_NE(error_of([&] { c.set("x.q", "1", "f"); }).find("unknown key 'x.q'"), std::string::npos);
  EXPECT_NE(error_of([&] { c.apply_overrides({"nonsense"}); }).find("key=value"),
            std::string::npos);
}

}  // namespace
}  // namespace dgrl
