#pragma once
// Checkpoint files: named binary sections behind a small versioned header, each with a checksum.
//   bytes 0-7   "DGRLCKPT"
//   bytes 8-11  format version (uint32, little endian)
//   bytes 12-19 header length H (uint64)
//   H bytes     JSON header: {"version", "config_hash", "step", "sections": [{name, size,
//   fnv1a64}]} sections, concatenated in header order
// Written with write_file_atomic, so a kill leaves the previous checkpoint intact.
#include <cstdint>
#include <map>
#include <string>

namespace dgrl {

constexpr uint32_t kCheckpointVersion = 1;

struct Checkpoint {
  long long step = 0;
  std::string config_hash;
  std::map<std::string, std::string> sections;
};

uint64_t fnv1a64(const std::string& bytes);
void write_checkpoint(const std::string& path, const Checkpoint& ckpt);
// Validates magic, version, header, sizes and checksums; throws dgrl::Error with a one-line
// message naming the file and what is wrong (truncated, corrupted section, other version).
Checkpoint read_checkpoint(const std::string& path);
// The same on bytes already in memory; `path` only names them in errors.
Checkpoint parse_checkpoint(const std::string& data, const std::string& path);

}  // namespace dgrl
