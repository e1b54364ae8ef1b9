#include "viz/tensorboard.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "core/error.h"
#include "core/fs.h"

namespace dgrl {
namespace {

// ---- CRC-32C ----

struct Crc32cTable {
  uint32_t t[256];
  constexpr Crc32cTable() : t() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      t[i] = c;
    }
  }
};
constexpr Crc32cTable kCrc32c;

// ---- little-endian fixed-width integers ----

void put_le(std::string& s, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s += static_cast<char>((v >> (8 * i)) & 0xffu);
}

uint64_t get_le(const unsigned char* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

// ---- protobuf wire format (the four wire types the Event messages use) ----

constexpr int kVarint = 0, kFixed64 = 1, kBytes = 2, kFixed32 = 5;

void put_varint(std::string& s, uint64_t v) {
  while (v >= 0x80) {
    s += static_cast<char>((v & 0x7f) | 0x80);
    v >>= 7;
  }
  s += static_cast<char>(v);
}

void put_tag(std::string& s, int field, int wire) {
  put_varint(s, static_cast<uint64_t>(field) << 3 | static_cast<uint64_t>(wire));
}

void put_bytes(std::string& s, int field, const std::string& bytes) {
  put_tag(s, field, kBytes);
  put_varint(s, bytes.size());
  s += bytes;
}

void put_double(std::string& s, int field, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_tag(s, field, kFixed64);
  put_le(s, bits, 8);
}

void put_float(std::string& s, int field, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_tag(s, field, kFixed32);
  put_le(s, bits, 4);
}

// Reads one message's fields; every method returns false on malformed or truncated input.
class PbReader {
 public:
  PbReader(const unsigned char* p, size_t n) : p_(p), end_(p + n) {}
  bool done() const { return p_ == end_; }

  bool varint(uint64_t* v) {
    *v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (p_ == end_) return false;
      const unsigned char b = *p_++;
      *v |= static_cast<uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return true;
    }
    return false;  // more than 10 bytes
  }
  bool tag(int* field, int* wire) {
    uint64_t t;
    if (!varint(&t) || (t >> 3) == 0 || (t >> 3) > 0x1fffffff) return false;
    *field = static_cast<int>(t >> 3);
    *wire = static_cast<int>(t & 7);
    return true;
  }
  bool fixed(int bytes, uint64_t* v) {
    if (end_ - p_ < bytes) return false;
    *v = get_le(p_, bytes);
    p_ += bytes;
    return true;
  }
  bool bytes(const unsigned char** b, size_t* n) {
    uint64_t len;
    if (!varint(&len) || len > static_cast<uint64_t>(end_ - p_)) return false;
    *b = p_;
    *n = static_cast<size_t>(len);
    p_ += len;
    return true;
  }
  bool skip(int wire) {
    uint64_t v;
    const unsigned char* b;
    size_t n;
    switch (wire) {
      case kVarint:
        return varint(&v);
      case kFixed64:
        return fixed(8, &v);
      case kBytes:
        return bytes(&b, &n);
      case kFixed32:
        return fixed(4, &v);
      default:
        return false;  // groups (3, 4) are not used by Event
    }
  }

 private:
  const unsigned char* p_;
  const unsigned char* end_;
};

// ---- TFRecord framing ----

constexpr size_t kHeader = 12, kFooter = 4;  // length + its CRC; data CRC

enum class Frame { kOk, kEnd, kTruncated, kBadLengthCrc, kBadDataCrc };

// Checks the record starting at `pos`; on kOk, *data/*len locate its payload.
Frame next_frame(const std::string& bytes, size_t pos, size_t* data, size_t* len) {
  if (pos == bytes.size()) return Frame::kEnd;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data()) + pos;
  const size_t left = bytes.size() - pos;
  if (left < kHeader) return Frame::kTruncated;
  if (get_le(p + 8, 4) != masked_crc32c(p, 8)) return Frame::kBadLengthCrc;
  const uint64_t n = get_le(p, 8);
  if (n > left - kHeader || left - kHeader - n < kFooter) return Frame::kTruncated;
  if (get_le(p + kHeader + n, 4) != masked_crc32c(p + kHeader, n)) return Frame::kBadDataCrc;
  *data = pos + kHeader;
  *len = static_cast<size_t>(n);
  return Frame::kOk;
}

std::string frame_problem(Frame f) {
  switch (f) {
    case Frame::kTruncated:
      return "is truncated (the file ends inside it)";
    case Frame::kBadLengthCrc:
      return "has a length CRC mismatch (the file is corrupt)";
    case Frame::kBadDataCrc:
      return "has a data CRC mismatch (the file is corrupt)";
    default:
      return "is unreadable";
  }
}

std::string os_error() { return std::strerror(errno); }

// Host names may in principle hold characters that do not belong in a file name.
std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "localhost";
  std::string h = buf;
  for (char& c : h) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) c = '_';
  }
  return h;
}

std::string join(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

}  // namespace

uint32_t crc32c(const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) c = kCrc32c.t[(c ^ p[i]) & 0xffu] ^ (c >> 8);
  return ~c;
}

uint32_t masked_crc32c(const void* data, size_t n) {
  const uint32_t c = crc32c(data, n);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

std::string tfrecord(const std::string& data) {
  std::string out;
  out.reserve(kHeader + data.size() + kFooter);
  put_le(out, data.size(), 8);
  put_le(out, masked_crc32c(out.data(), 8), 4);
  out += data;
  put_le(out, masked_crc32c(data.data(), data.size()), 4);
  return out;
}

std::string encode_file_version_event(double wall_time) {
  std::string ev;
  put_double(ev, 1, wall_time);
  put_tag(ev, 2, kVarint);
  put_varint(ev, 0);
  put_bytes(ev, 3, "brain.Event:2");
  return ev;
}

std::string encode_scalars_event(const std::vector<std::pair<std::string, double>>& values,
                                 int64_t step, double wall_time) {
  std::string summary;
  for (const auto& [tag, value] : values) {
    if (tag.empty())
      throw Error("TensorBoard scalar at step " + std::to_string(step) +
                  " has an empty tag; give every scalar a name");
    std::string v;
    put_bytes(v, 1, tag);
    put_float(v, 2, static_cast<float>(value));
    put_bytes(summary, 1, v);
  }
  std::string ev;
  put_double(ev, 1, wall_time);
  put_tag(ev, 2, kVarint);
  put_varint(ev, static_cast<uint64_t>(step));  // negative steps: 10-byte two's complement
  put_bytes(ev, 5, summary);
  return ev;
}

double unix_time_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

EventWriter::EventWriter(const std::string& dir) {
  make_dirs(dir);
  const std::string base =
      "events.out.tfevents." + std::to_string(std::time(nullptr)) + "." + host_name();
  // O_EXCL: never share (and interleave records in) a file another writer just created
  for (int n = 0; fd_ < 0; ++n) {
    filename_ = n == 0 ? base : base + "." + std::to_string(n);
    path_ = join(dir, filename_);
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0 && (errno != EEXIST || n >= 1000))
      throw Error(path_ + ": cannot create TensorBoard event file: " + os_error());
  }
  try {
    write_record(encode_file_version_event(unix_time_now()));
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

EventWriter::EventWriter(const std::string& dir, const std::string& filename) {
  if (filename.empty() || filename.find('/') != std::string::npos)
    throw Error(join(dir, filename) +
                ": TensorBoard event file name must be a plain file name inside the directory");
  make_dirs(dir);
  open_append(dir, filename);
}

void EventWriter::open_append(const std::string& dir, const std::string& filename) {
  filename_ = filename;
  path_ = join(dir, filename);
  long long keep = 0;  // bytes of complete records already in the file
  bool torn = false;
  if (file_exists(path_)) {
    const std::string bytes = read_file(path_);
    size_t pos = 0, data = 0, len = 0;
    for (long long index = 0;; ++index) {
      const Frame f = next_frame(bytes, pos, &data, &len);
      if (f == Frame::kEnd) break;
      if (f == Frame::kTruncated) {
        torn = true;
        break;
      }
      if (f != Frame::kOk)
        throw Error(path_ + ": record " + std::to_string(index) + " " + frame_problem(f) +
                    "; start a new event file (EventWriter(dir)) instead of appending to this one");
      pos = data + len + kFooter;
    }
    keep = static_cast<long long>(pos);
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(path_ + ": cannot append to TensorBoard event file: " + os_error());
  try {
    if (torn && ::ftruncate(fd_, keep) != 0)
      throw Error(path_ + ": cannot cut off the torn last record: " + os_error());
    size_ = keep;
    if (size_ == 0) write_record(encode_file_version_event(unix_time_now()));
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

EventWriter::~EventWriter() {
  if (fd_ < 0) return;
  ::fsync(fd_);  // best effort: a destructor cannot report the error
  ::close(fd_);
}

void EventWriter::write_record(const std::string& event) {
  const std::string rec = tfrecord(event);
  size_t done = 0;
  while (done < rec.size()) {
    const ssize_t n = ::write(fd_, rec.data() + done, rec.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      std::string e = os_error();
      // cut the partial record off so that later records still follow complete ones
      if (done > 0 && ::ftruncate(fd_, size_) != 0)
        e += "; the partial record could not be cut off (" + os_error() +
             "), so start a new event file";
      throw Error(path_ + ": write failed: " + e);
    }
    done += static_cast<size_t>(n);
  }
  size_ += static_cast<long long>(rec.size());
}

void EventWriter::add_scalar(const std::string& tag, double value, int64_t step, double wall_time) {
  add_scalars({{tag, value}}, step, wall_time);
}

void EventWriter::add_scalars(const std::vector<std::pair<std::string, double>>& values,
                              int64_t step, double wall_time) {
  if (values.empty()) return;
  std::string ev;
  try {
    ev = encode_scalars_event(values, step, wall_time);
  } catch (const Error& e) {
    throw Error(path_ + ": " + e.what());
  }
  write_record(ev);
}

void EventWriter::flush() {
  if (::fsync(fd_) != 0) throw Error(path_ + ": fsync failed: " + os_error());
}

std::vector<ScalarEvent> read_scalar_events(const std::string& path) {
  const std::string bytes = read_file(path);
  const auto* base = reinterpret_cast<const unsigned char*>(bytes.data());
  std::vector<ScalarEvent> out;
  size_t pos = 0, data = 0, len = 0;
  for (long long index = 0;; ++index) {
    const Frame f = next_frame(bytes, pos, &data, &len);
    if (f == Frame::kEnd) break;
    const std::string where = path + ": record " + std::to_string(index);
    if (f != Frame::kOk) throw Error(where + " " + frame_problem(f));
    pos = data + len + kFooter;

    const auto bad = [&where](const char* what) {
      return Error(where + ": cannot decode the tensorflow.Event (" + std::string(what) +
                   "); is this a TensorBoard event file?");
    };
    int64_t step = 0;
    double wall_time = 0;
    std::vector<ScalarEvent> values;
    PbReader ev(base + data, len);
    while (!ev.done()) {
      int field, wire;
      if (!ev.tag(&field, &wire)) throw bad("bad field tag");
      uint64_t v;
      if (field == 1 && wire == kFixed64) {
        if (!ev.fixed(8, &v)) throw bad("wall_time");
        std::memcpy(&wall_time, &v, sizeof wall_time);
      } else if (field == 2 && wire == kVarint) {
        if (!ev.varint(&v)) throw bad("step");
        step = static_cast<int64_t>(v);
      } else if (field == 5 && wire == kBytes) {
        const unsigned char* sb;
        size_t sn;
        if (!ev.bytes(&sb, &sn)) throw bad("summary");
        PbReader summary(sb, sn);
        while (!summary.done()) {
          if (!summary.tag(&field, &wire)) throw bad("summary field tag");
          if (field != 1 || wire != kBytes) {
            if (!summary.skip(wire)) throw bad("summary field");
            continue;
          }
          const unsigned char* vb;
          size_t vn;
          if (!summary.bytes(&vb, &vn)) throw bad("summary value");
          PbReader value(vb, vn);
          ScalarEvent s;
          bool simple = false;
          while (!value.done()) {
            if (!value.tag(&field, &wire)) throw bad("value field tag");
            if (field == 1 && wire == kBytes) {
              const unsigned char* tb;
              size_t tn;
              if (!value.bytes(&tb, &tn)) throw bad("value tag");
              s.tag.assign(reinterpret_cast<const char*>(tb), tn);
            } else if (field == 2 && wire == kFixed32) {
              if (!value.fixed(4, &v)) throw bad("simple_value");
              const uint32_t bits = static_cast<uint32_t>(v);
              std::memcpy(&s.simple_value, &bits, sizeof bits);
              simple = true;
            } else if (!value.skip(wire)) {
              throw bad("value field");
            }
          }
          if (simple) values.push_back(std::move(s));
        }
      } else if (!ev.skip(wire)) {
        throw bad("event field");
      }
    }
    for (auto& s : values) {
      s.step = step;
      s.wall_time = wall_time;
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace dgrl
