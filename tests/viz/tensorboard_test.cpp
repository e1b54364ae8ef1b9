#include "viz/tensorboard.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/fs.h"
#include "test_util.h"

namespace dgrl {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("dgrl_viz_test_" + name)).string();
  fs::remove_all(d);
  return d;
}

std::string bytes(std::initializer_list<int> b) {
  std::string s;
  for (int v : b) s += static_cast<char>(v);
  return s;
}

// the one event file a writer made in dir
std::string only_file(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().string());
  EXPECT_EQ(files.size(), 1u);
  return files.empty() ? "" : files[0];
}

TEST(Crc32c, KnownVectors) {
  // "123456789" is the standard check value; the 32-byte vectors are from RFC 3720 (iSCSI)
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);
  std::string zeros(32, '\0'), ones(32, '\xff'), ascending;
  for (int i = 0; i < 32; ++i) ascending += static_cast<char>(i);
  EXPECT_EQ(crc32c(zeros.data(), zeros.size()), 0x8A9136AAu);
  EXPECT_EQ(crc32c(ones.data(), ones.size()), 0x62A8AB43u);
  EXPECT_EQ(crc32c(ascending.data(), ascending.size()), 0x46DD794Eu);
  EXPECT_EQ(crc32c("", 0), 0u);
}

TEST(Crc32c, MaskedFormula) {
  // ((0xE3069283 >> 15) | (0xE3069283 << 17)) + 0xa282ead8, mod 2^32
  EXPECT_EQ(masked_crc32c("123456789", 9), 0xC78AB0E5u);
}

TEST(TensorBoard, EncodesEventByteForByte) {
  // wall_time 1.5, step 300, one Value {tag "a", simple_value 2}
  const std::string expected = bytes({
      0x09, 0,    0,    0, 0,    0, 0, 0xF8, 0x3F,  // field 1, fixed64: 1.5 = 0x3FF8000000000000
      0x10, 0xAC, 0x02,                             // field 2, varint: 300
      0x2A, 0x0A,                                   // field 5 (Summary), 10 bytes
      0x0A, 0x08,                                   //   field 1 (Value), 8 bytes
      0x0A, 0x01, 'a',                              //     field 1 (tag), "a"
      0x15, 0,    0,    0, 0x40,                    //     field 2, fixed32: 2.0f = 0x40000000
  });
  EXPECT_EQ(encode_scalars_event({{"a", 2.0}}, 300, 1.5), expected);

  const std::string version = bytes({0x09, 0, 0, 0, 0, 0, 0, 0, 0,  // wall_time 0
                                     0x10, 0x00,                    // step 0
                                     0x1A, 0x0D}) +                 // field 3, 13 bytes
                              "brain.Event:2";
  EXPECT_EQ(encode_file_version_event(0.0), version);

  // masked CRCs computed independently (bitwise CRC-32C)
  const std::string record = bytes({3, 0, 0, 0, 0, 0, 0, 0,     // length 3
                                    0xB0, 0x99, 0x49, 0x0E}) +  // masked crc 0x0E4999B0
                             "abc" +
                             bytes({0x6E, 0x57, 0xF1, 0x21});  // masked crc 0x21F1576E
  EXPECT_EQ(tfrecord("abc"), record);
}

TEST(TensorBoard, WritesAndReadsBackScalars) {
  const std::string dir = fresh_dir("tb_roundtrip") + "/sub";  // created by the writer
  std::string path;
  {
    EventWriter w(dir);
    path = w.path();
    EXPECT_EQ(fs::path(path).filename().string(), w.filename());
    EXPECT_EQ(w.filename().rfind("events.out.tfevents.", 0), 0u) << w.filename();
    w.add_scalar("train/return", 1.25, 0, 100.5);
    w.add_scalar("train/return", -3.5, 10, 101.0);
    w.add_scalars({{"eval/success", 0.75}, {"eval/steps", 42}}, 20, 102.0);
    w.add_scalars({}, 30, 103.0);  // nothing
    // no flush yet: records are already in the file
    EXPECT_EQ(read_scalar_events(path).size(), 4u);
    w.flush();
  }
  EXPECT_EQ(only_file(dir), path);
  const std::string raw = read_file(path);
  // the first record is the file_version one
  EXPECT_NE(raw.find("brain.Event:2"), std::string::npos);
  EXPECT_LT(raw.find("brain.Event:2"), raw.find("train/return"));

  const auto ev = read_scalar_events(path);
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(ev[0].tag, "train/return");
  EXPECT_EQ(ev[0].step, 0);
  EXPECT_EQ(ev[0].wall_time, 100.5);
  EXPECT_EQ(ev[0].simple_value, 1.25f);
  EXPECT_EQ(ev[1].step, 10);
  EXPECT_EQ(ev[1].simple_value, -3.5f);
  EXPECT_EQ(ev[2].tag, "eval/success");
  EXPECT_EQ(ev[3].tag, "eval/steps");
  EXPECT_EQ(ev[2].step, 20);
  EXPECT_EQ(ev[3].step, 20);
  EXPECT_EQ(ev[3].wall_time, 102.0);
  EXPECT_EQ(ev[3].simple_value, 42.0f);
}

TEST(TensorBoard, NegativeStepAndNonFiniteValueRoundTrip) {
  const std::string dir = fresh_dir("tb_odd");
  std::string path;
  {
    EventWriter w(dir);
    path = w.path();
    w.add_scalar("x", std::nan(""), -5, 1.0);
    w.add_scalar("y", 1e300, 1LL << 40, 2.0);  // beyond float: +inf
  }
  const auto ev = read_scalar_events(path);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].step, -5);
  EXPECT_TRUE(std::isnan(ev[0].simple_value));
  EXPECT_EQ(ev[1].step, 1LL << 40);
  EXPECT_TRUE(std::isinf(ev[1].simple_value));
}

TEST(TensorBoard, SecondWriterInSameSecondGetsItsOwnFile) {
  const std::string dir = fresh_dir("tb_two");
  EventWriter a(dir), b(dir);
  EXPECT_NE(a.path(), b.path());
}

TEST(TensorBoard, AppendContinuesAFile) {
  const std::string dir = fresh_dir("tb_append");
  std::string name;
  {
    EventWriter w(dir);
    name = w.filename();
    w.add_scalar("a", 1, 1, 1);
  }
  {
    EventWriter w(dir, name);
    w.add_scalar("a", 2, 2, 2);
  }
  const std::string path = dir + "/" + name;
  const std::string raw = read_file(path);
  // one file_version record only
  EXPECT_EQ(raw.find("brain.Event:2"), raw.rfind("brain.Event:2"));
  const auto ev = read_scalar_events(path);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[1].step, 2);

  // a missing file is created, with its file_version record
  {
    EventWriter w(dir, "events.out.tfevents.resumed");
    w.add_scalar("b", 3, 3, 3);
  }
  EXPECT_NE(read_file(dir + "/events.out.tfevents.resumed").find("brain.Event:2"),
            std::string::npos);
  EXPECT_EQ(read_scalar_events(dir + "/events.out.tfevents.resumed").size(), 1u);
  EXPECT_NE(error_of([&] { EventWriter w(dir, "a/b"); }).find("plain file name"),
            std::string::npos);
}

TEST(TensorBoard, AppendCutsOffATornLastRecord) {
  const std::string dir = fresh_dir("tb_torn");
  std::string path, name;
  {
    EventWriter w(dir);
    path = w.path();
    name = w.filename();
    w.add_scalar("a", 1, 1, 1);
    w.add_scalar("a", 2, 2, 2);
  }
  // a kill in mid-write leaves part of the last record
  fs::resize_file(path, fs::file_size(path) - 5);
  EXPECT_NE(error_of([&] { read_scalar_events(path); }).find("record 2 is truncated"),
            std::string::npos);
  {
    EventWriter w(dir, name);
    w.add_scalar("a", 3, 3, 3);
  }
  const auto ev = read_scalar_events(path);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].step, 1);
  EXPECT_EQ(ev[1].step, 3);
}

TEST(TensorBoard, FlippedByteIsDetected) {
  const std::string dir = fresh_dir("tb_flip");
  std::string path, name;
  {
    EventWriter w(dir);
    path = w.path();
    name = w.filename();
    w.add_scalar("loss", 0.5, 7, 1);
    w.add_scalar("loss", 0.25, 8, 2);
  }
  const std::string good = read_file(path);
  const size_t at = good.find("loss");  // inside record 1's data
  ASSERT_NE(at, std::string::npos);
  std::string bad = good;
  bad[at] ^= 0x01;
  write_file_atomic(path, bad);
  const std::string e = error_of([&] { read_scalar_events(path); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("record 1 has a data CRC mismatch"), std::string::npos) << e;
  // appending after a damaged record would hide the new records from readers
  EXPECT_NE(error_of([&] { EventWriter w(dir, name); }).find("record 1"), std::string::npos);

  // a flipped length byte: record 2, the last one, starts its length field here
  bad = good;
  const size_t record2 =
      good.size() - tfrecord(encode_scalars_event({{"loss", 0.25}}, 8, 2)).size();
  bad[record2] ^= 0x40;
  write_file_atomic(path, bad);
  const std::string e2 = error_of([&] { read_scalar_events(path); });
  EXPECT_NE(e2.find("record 2 has a length CRC mismatch"), std::string::npos) << e2;
}

TEST(TensorBoard, TruncatedFileIsDetected) {
  const std::string dir = fresh_dir("tb_trunc");
  std::string path;
  {
    EventWriter w(dir);
    path = w.path();
    w.add_scalar("a", 1, 1, 1);
  }
  const auto full = fs::file_size(path);
  for (uintmax_t cut : {1u, 4u, 10u, 20u}) {
    fs::resize_file(path, full - cut);
    const std::string e = error_of([&] { read_scalar_events(path); });
    EXPECT_NE(e.find(path + ": record 1 is truncated"), std::string::npos) << cut << ": " << e;
    // restore for the next cut
    fs::resize_file(path, 0);
    {
      EventWriter w(dir, fs::path(path).filename().string());
      w.add_scalar("a", 1, 1, 1);
    }
  }
  EXPECT_NE(error_of([&] { read_scalar_events(dir + "/missing"); }).find("cannot read"),
            std::string::npos);
}

TEST(TensorBoard, EmptyTagIsAnError) {
  const std::string dir = fresh_dir("tb_tag");
  EventWriter w(dir);
  const std::string e = error_of([&] { w.add_scalar("", 1, 3, 1); });
  EXPECT_NE(e.find(w.path()), std::string::npos) << e;
  EXPECT_NE(e.find("empty tag"), std::string::npos) << e;
}

}  // namespace
}  // namespace dgrl
