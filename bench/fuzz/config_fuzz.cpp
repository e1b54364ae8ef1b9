// libFuzzer harness: run configs (YAML through the ConfigSchema of RunConfig, then the
// cross-field checks), and the first line as a key=value override.
#include <cstdint>
#include <string>

#include "agent/settings.h"
#include "fuzz_main.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  dgrl::expect_clean_rejection([&] {
    dgrl::RunConfig cfg;
    dgrl::ConfigSchema s = dgrl::make_schema(&cfg);
    s.load_yaml_text(text, "fuzz.yaml");
    dgrl::validate(cfg, "fuzz.yaml");
    dgrl::config_to_yaml(cfg);
  });
  dgrl::expect_clean_rejection([&] {
    dgrl::RunConfig cfg;
    dgrl::make_schema(&cfg).apply_overrides({text.substr(0, text.find('\n'))});
  });
  return 0;
}
