#include "core/checkpoint.h"

#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/fs.h"

namespace dgrl {

uint64_t fnv1a64(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

void write_checkpoint(const std::string& path, const Checkpoint& ckpt) {
  nlohmann::json header;
  header["version"] = kCheckpointVersion;
  header["config_hash"] = ckpt.config_hash;
  header["step"] = ckpt.step;
  header["sections"] = nlohmann::json::array();
  for (const auto& [name, bytes] : ckpt.sections) {
    header["sections"].push_back(
        {{"name", name}, {"size", bytes.size()}, {"fnv1a64", std::to_string(fnv1a64(bytes))}});
  }
  std::string h = header.dump();
  std::string prefix("DGRLCKPT", 8);
  uint32_t v = kCheckpointVersion;
  prefix.append(reinterpret_cast<const char*>(&v), 4);
  uint64_t hl = h.size();
  prefix.append(reinterpret_cast<const char*>(&hl), 8);
  prefix += h;
  // the sections go to the file as they are, not copied into one buffer first (a run's replay and
  // goal graph make a checkpoint hundreds of MB)
  std::vector<std::string_view> parts{prefix};
  for (const auto& [name, bytes] : ckpt.sections) parts.emplace_back(bytes);
  write_file_atomic(path, parts);
}

namespace {

// Where a checkpoint's bytes come from: a file read piece by piece (each section straight into its
// own string, so a load holds the checkpoint once, not twice) or bytes already in memory.
struct ByteSource {
  uint64_t size = 0;
  // the n bytes at pos (pos + n <= size)
  std::function<std::string(uint64_t pos, uint64_t n)> read;
};

Checkpoint parse(const ByteSource& src, const std::string& path) {
  const uint64_t total = src.size;
  if (total < 20) throw Error(path + ": not a dgrl checkpoint (bad magic or truncated header)");
  const std::string prefix = src.read(0, 20);
  if (prefix.compare(0, 8, "DGRLCKPT") != 0)
    throw Error(path + ": not a dgrl checkpoint (bad magic or truncated header)");
  uint32_t v;
  std::memcpy(&v, prefix.data() + 8, 4);
  if (v != kCheckpointVersion)
    throw Error(path + ": checkpoint format version " + std::to_string(v) + ", this build reads " +
                std::to_string(kCheckpointVersion));
  uint64_t hl;
  std::memcpy(&hl, prefix.data() + 12, 8);
  if (hl > total - 20) throw Error(path + ": checkpoint is truncated (header)");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(src.read(20, hl));
  } catch (const nlohmann::json::exception&) {
    throw Error(path + ": checkpoint header is corrupted");
  }
  Checkpoint ck;
  uint64_t pos = 20 + hl;
  // types are checked before conversion: a float where an integer belongs must not be cast
  auto uint_field = [&](const nlohmann::json& j, const char* key) {
    const auto& v = j.at(key);
    if (!v.is_number_unsigned()) throw Error(path + ": checkpoint header is corrupted");
    return v.get<uint64_t>();
  };
  try {
    uint64_t step = uint_field(header, "step");
    if (step > (1ull << 62)) throw Error(path + ": checkpoint header is corrupted");
    ck.step = static_cast<long long>(step);
    ck.config_hash = header.at("config_hash").get<std::string>();
    const auto& sections = header.at("sections");
    if (!sections.is_array()) throw Error(path + ": checkpoint header is corrupted");
    for (const auto& s : sections) {
      std::string name = s.at("name").get<std::string>();
      uint64_t size = uint_field(s, "size");
      if (size > total - pos)
        throw Error(path + ": checkpoint is truncated (section '" + name + "')");
      std::string bytes = src.read(pos, size);
      pos += size;
      if (std::to_string(fnv1a64(bytes)) != s.at("fnv1a64").get<std::string>())
        throw Error(path + ": checkpoint section '" + name + "' is corrupted (checksum mismatch)");
      ck.sections[name] = std::move(bytes);
    }
  } catch (const nlohmann::json::exception&) {
    throw Error(path + ": checkpoint header is corrupted");
  }
  if (pos != total) throw Error(path + ": checkpoint has trailing bytes");
  return ck;
}

}  // namespace

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read (does it exist?)");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return parse_checkpoint(read_file(path), path);  // not seekable
  ByteSource src;
  src.size = static_cast<uint64_t>(size);
  src.read = [&](uint64_t pos, uint64_t n) {
    std::string out(n, '\0');
    in.seekg(static_cast<std::streamoff>(pos));
    in.read(out.data(), static_cast<std::streamsize>(n));
    if (static_cast<uint64_t>(in.gcount()) != n)
      throw Error(path + ": read failed (the file changed while being read?)");
    return out;
  };
  return parse(src, path);
}

Checkpoint parse_checkpoint(const std::string& data, const std::string& path) {
  ByteSource src;
  src.size = data.size();
  src.read = [&](uint64_t pos, uint64_t n) { return data.substr(pos, n); };
  return parse(src, path);
}

}  // namespace dgrl
