// libFuzzer harness: checkpoint files (magic, version, JSON header, section sizes, checksums).
#include <cstdint>
#include <string>

#include "core/checkpoint.h"
#include "fuzz_main.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  dgrl::expect_clean_rejection([&] { dgrl::parse_checkpoint(bytes, "fuzz.bin"); });
  return 0;
}
