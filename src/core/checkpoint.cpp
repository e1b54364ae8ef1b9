#include "core/checkpoint.h"

#include <cstring>
#include <nlohmann/json.hpp>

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
  size_t total = 0;
  for (const auto& [name, bytes] : ckpt.sections) {
    header["sections"].push_back(
        {{"name", name}, {"size", bytes.size()}, {"fnv1a64", std::to_string(fnv1a64(bytes))}});
    total += bytes.size();
  }
  std::string h = header.dump();
  std::string out;
  out.reserve(20 + h.size() + total);
  out.append("DGRLCKPT", 8);
  uint32_t v = kCheckpointVersion;
  out.append(reinterpret_cast<const char*>(&v), 4);
  uint64_t hl = h.size();
  out.append(reinterpret_cast<const char*>(&hl), 8);
  out += h;
  for (const auto& [name, bytes] : ckpt.sections) out += bytes;
  write_file_atomic(path, out);
}

Checkpoint read_checkpoint(const std::string& path) {
  return parse_checkpoint(read_file(path), path);
}

Checkpoint parse_checkpoint(const std::string& data, const std::string& path) {
  if (data.size() < 20 || data.compare(0, 8, "DGRLCKPT") != 0)
    throw Error(path + ": not a dgrl checkpoint (bad magic or truncated header)");
  uint32_t v;
  std::memcpy(&v, data.data() + 8, 4);
  if (v != kCheckpointVersion)
    throw Error(path + ": checkpoint format version " + std::to_string(v) + ", this build reads " +
                std::to_string(kCheckpointVersion));
  uint64_t hl;
  std::memcpy(&hl, data.data() + 12, 8);
  if (hl > data.size() - 20) throw Error(path + ": checkpoint is truncated (header)");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(data.substr(20, hl));
  } catch (const nlohmann::json::exception&) {
    throw Error(path + ": checkpoint header is corrupted");
  }
  Checkpoint ck;
  size_t pos = 20 + hl;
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
      if (size > data.size() - pos)
        throw Error(path + ": checkpoint is truncated (section '" + name + "')");
      std::string bytes = data.substr(pos, size);
      pos += size;
      if (std::to_string(fnv1a64(bytes)) != s.at("fnv1a64").get<std::string>())
        throw Error(path + ": checkpoint section '" + name + "' is corrupted (checksum mismatch)");
      ck.sections[name] = std::move(bytes);
    }
  } catch (const nlohmann::json::exception&) {
    throw Error(path + ": checkpoint header is corrupted");
  }
  if (pos != data.size()) throw Error(path + ": checkpoint has trailing bytes");
  return ck;
}

}  // namespace dgrl
