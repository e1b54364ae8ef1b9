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

// An enum setting: its YAML word sets the value, get() and to_yaml() give the word back, and an
// unknown word is a one-line error naming the source, the key and the words of its names table.
enum class Shape { kSquare, kRound };
const EnumNames<Shape>& shape_names() {
  static const EnumNames<Shape> n = {{Shape::kSquare, "square", "Square"},
                                     {Shape::kRound, "round", "Round"}};
  return n;
}

TEST(ConfigSchema, EnumFieldsTakeTheWordsOfTheirNamesTable) {
  Shape shape = Shape::kSquare;
  ConfigSchema c;
  c.add("shape", &shape, "a shape", shape_names());
  EXPECT_EQ(c.get("shape"), "square");
  c.set("shape", "round", "f.yaml");
  EXPECT_EQ(shape, Shape::kRound);
  EXPECT_EQ(c.get("shape"), "round");
  EXPECT_NE(c.to_yaml().find("shape: round"), std::string::npos);
  EXPECT_EQ(error_of([&] { c.set("shape", "oval", "f.yaml"); }),
            "f.yaml: shape: invalid value 'oval' (expected one of {square, round})");
  EXPECT_EQ(shape, Shape::kRound);  // a refused word leaves the value as it was
  EXPECT_STREQ(enum_name(shape_names(), Shape::kSquare), "square");
  EXPECT_STREQ(enum_display(shape_names(), Shape::kRound), "Round");
  EXPECT_EQ(parse_enum(shape_names(), "shape", "square"), Shape::kSquare);
  EXPECT_EQ(error_of([&] { parse_enum(shape_names(), "shape", "x"); }),
            "shape: unknown value 'x' (expected one of {square, round})");
}

// A retired key loads at its kept value (in any spelling of its type) and is ignored; any other
// value is a one-line error naming the source, the key and why; it is in no listing.
TEST(ConfigSchema, RetiredKeysAreIgnoredAtTheirKeptValueOnly) {
  double d = 1;
  ConfigSchema c;
  c.add("x.d", &d, "a double", 0, 10);
  c.retire("x.old", "2", "removed on 2026-12-22: it never did anything");
  c.retire("x.flag", "false", "removed on 2026-12-22");
  c.retire("x.limit", "50|0", "removed on 2026-12-24");
  EXPECT_THROW(c.retire("x.d", "1", "why"), Error);  // a key is live or retired, not both
  c.load_yaml_text("x:\n  d: 3\n  old: 2.0\n  flag: False\n", "f.yaml");
  c.apply_overrides({"x.old=2", "x.flag=0", "x.old=2e0", "x.limit=50", "x.limit=0.0"});
  EXPECT_EQ(d, 3);
  ASSERT_NE(c.retired_value("x.old"), nullptr);
  EXPECT_EQ(*c.retired_value("x.old"), "2");
  EXPECT_EQ(c.retired_value("x.d"), nullptr);
  EXPECT_FALSE(c.has("x.old"));
  EXPECT_EQ(c.keys(), std::vector<std::string>{"x.d"});
  EXPECT_EQ(c.to_yaml().find("old"), std::string::npos);
  EXPECT_EQ(c.describe().find("old"), std::string::npos);
  const std::string e = error_of([&] { c.load_yaml_text("x:\n  d: 3\n  old: 5\n", "f.yaml"); });
  EXPECT_EQ(e,
            "f.yaml:3: x.old: removed on 2026-12-22: it never did anything; it is accepted only "
            "at 2 (and ignored), not at '5': delete the key, or run a dgrl built before its "
            "removal");
  EXPECT_NE(error_of([&] { c.apply_overrides({"x.limit=20"}); })
                .find("accepted only at 50 or 0 (and ignored), not at '20'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { c.set("x.flag", "true", "f"); }).find("not at 'true'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { c.set("x.old", "two", "f"); }).find("not at 'two'"), std::string::npos);
}

}  // namespace
}  // namespace dgrl
