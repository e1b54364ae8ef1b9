// ConfigSchema and the run config: unknown keys, wrong types and ranges name the file and key.
#include <gtest/gtest.h>

#include <filesystem>

#include "agent/settings.h"
#include "core/error.h"
#include "core/fs.h"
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

TEST(RunConfig, YamlFileErrorsNameFileLineAndKey) {
  std::string dir = (std::filesystem::temp_directory_path() / "dgrl_cfg_test").string();
  make_dirs(dir);
  std::string p = dir + "/c.yaml";
  write_file_atomic(p, "env: pointmaze-u\nlow:\n  td3:\n    gamma: 2.0\n");
  std::string e = error_of([&] { load_config(p, {}); });
  EXPECT_NE(e.find(p + ":4: low.td3.gamma"), std::string::npos) << e;
  write_file_atomic(p, "trian:\n  warmup_steps: 5\n");
  e = error_of([&] { load_config(p, {}); });
  EXPECT_NE(e.find("unknown key 'trian.warmup_steps'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'train.warmup_steps'"), std::string::npos) << e;
  // a typo in the last component finds the key it meant, not one sharing a prefix
  e = error_of([&] { load_config("", {"low.td3.hiden=64"}); });
  EXPECT_NE(e.find("did you mean 'low.td3.hidden'?"), std::string::npos) << e;
  e = error_of([&] { load_config("", {"train.total_steps=64"}); });
  EXPECT_NE(e.find("did you mean 'total_steps'?"), std::string::npos) << e;
  e = error_of([&] { load_config("", {"zzzzzz=1"}); });
  EXPECT_NE(e.find("see `dgrl train --help-config`"), std::string::npos) << e;
  write_file_atomic(p, "env: [unclosed\n");
  EXPECT_NE(error_of([&] { load_config(p, {}); }).find("YAML syntax error"), std::string::npos);
  EXPECT_NE(error_of([&] { load_config(dir + "/missing.yaml", {}); }).find("cannot read"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              load_config("", {"high_level=bogus"});
            }).find("one of {graph, learned, none}"),
            std::string::npos);
}

TEST(RunConfig, ResolvedYamlRoundTrips) {
  RunConfig a = load_config("", {"seed=5", "low.vq.groups=4", "low.td3.hidden=64,32"});
  std::string dir = (std::filesystem::temp_directory_path() / "dgrl_cfg_test2").string();
  make_dirs(dir);
  write_file_atomic(dir + "/r.yaml", config_to_yaml(a));
  RunConfig b = load_config(dir + "/r.yaml", {});
  EXPECT_EQ(config_to_yaml(a), config_to_yaml(b));
  EXPECT_EQ(b.seed, 5);
  EXPECT_EQ(b.low.vq.groups, 4);
  EXPECT_EQ(b.low.td3.hidden, (std::vector<int>{64, 32}));
}

TEST(RunConfig, ShippedConfigsLoad) {
  int n = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(DGRL_SOURCE_DIR) + "/configs"))
    if (e.path().extension() == ".yaml") {
      EXPECT_NO_THROW(load_config(e.path().string(), {})) << e.path();
      ++n;
    }
  EXPECT_GE(n,
            14);  // pointmaze x2, ant{maze,push,fall} x {graph, dgrl_hrac, hrac}, ant-u x2, flat x2
}

}  // namespace
}  // namespace dgrl

namespace dgrl {
namespace {

// Inputs the fuzzer (bench/fuzz) found, now one-line dgrl::Errors.
TEST(RunConfig, FuzzFindingsAreOneLineErrors) {
  for (const std::string text : {"seed: 1\n? [a, b]\n: 2\n", "seed: \"\\x01\\n\"\n"}) {
    RunConfig cfg;
    std::string err = error_of([&] { make_schema(&cfg).load_yaml_text(text, "c.yaml"); });
    EXPECT_EQ(err.rfind("c.yaml", 0), 0u) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
}

}  // namespace
}  // namespace dgrl
