// Checkpoint files: round trip, and a one-line error for each kind of damage.
#include "core/checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "core/fs.h"

namespace dgrl {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("dgrl_test_" + name)).string();
  fs::remove_all(d);
  return d;
}

TEST(Checkpoint, CorruptionAndTruncationAreReported) {
  std::string dir = fresh_dir("ckpt");
  fs::create_directories(dir);
  Checkpoint c;
  c.step = 42;
  c.config_hash = "abc";
  c.sections["a"] = std::string(1000, 'x');
  c.sections["b"] = "hello";
  std::string path = dir + "/c.bin";
  write_checkpoint(path, c);
  Checkpoint r = read_checkpoint(path);
  EXPECT_EQ(r.step, 42);
  EXPECT_EQ(r.sections, c.sections);
  std::string bytes = read_file(path);
  auto expect_error = [&](const std::string& data, const std::string& needle) {
    write_file_atomic(path, data);
    try {
      read_checkpoint(path);
      FAIL() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  std::string flipped = bytes;
  flipped[bytes.size() - 10] ^= 1;
  expect_error(flipped, "corrupted");
  expect_error(bytes.substr(0, bytes.size() - 3), "truncated");
  expect_error("not a checkpoint", "not a dgrl checkpoint");
  std::string version = bytes;
  version[8] = 9;
  expect_error(version, "version");
}

TEST(Checkpoint, HeaderFieldsOfTheWrongTypeAreCorruption) {
  auto with_header = [](const std::string& h) {
    std::string out("DGRLCKPT", 8);
    uint32_t v = kCheckpointVersion;
    out.append(reinterpret_cast<const char*>(&v), 4);
    uint64_t n = h.size();
    out.append(reinterpret_cast<const char*>(&n), 8);
    return out + h;
  };
  for (const char* h :
       {R"({"step":1e300,"config_hash":"x","sections":[]})",
        R"({"step":-3,"config_hash":"x","sections":[]})",
        R"({"step":1,"config_hash":"x","sections":{}})",
        R"({"step":1,"config_hash":"x","sections":[{"name":"a","size":2.5,"fnv1a64":"1"}]})",
        R"({"step":1,"config_hash":7,"sections":[]})", "[1,2]"}) {
    try {
      parse_checkpoint(with_header(h), "h.bin");
      FAIL() << h;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("h.bin: checkpoint header is corrupted"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace dgrl
