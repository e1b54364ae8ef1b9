#pragma once
// TensorBoard event files without protobuf or TensorFlow: scalars only, which is all training
// logs need. An event file is a sequence of TFRecords
//   uint64 length (LE) | uint32 masked_crc32c(length bytes) | data | uint32 masked_crc32c(data)
// whose data is a serialized tensorflow.Event, encoded here by hand:
//   Event   { double wall_time = 1; int64 step = 2; string file_version = 3; Summary summary = 5; }
//   Summary { repeated Value value = 1; }
//   Value   { string tag = 1; float simple_value = 2; }
// The first record of a file carries file_version "brain.Event:2"; every later one a Summary.
// wall_time and step are written even when zero (a proto3 parser accepts that), simple_value
// always (it sits in a oneof, so leaving it out would drop the value).
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace dgrl {

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), as TFRecord uses.
uint32_t crc32c(const void* data, size_t n);
// TFRecord's masked form: ((crc >> 15) | (crc << 17)) + 0xa282ead8, so that a CRC of data that
// itself contains CRCs does not degenerate.
uint32_t masked_crc32c(const void* data, size_t n);

// One TFRecord: length, its masked CRC, data, the data's masked CRC.
std::string tfrecord(const std::string& data);
// Serialized tensorflow.Event with file_version "brain.Event:2" (the first record of a file).
std::string encode_file_version_event(double wall_time);
// Serialized tensorflow.Event with one Summary holding a Value per (tag, value), in order.
// Values are stored as float (TensorBoard's simple_value). Throws dgrl::Error on an empty tag.
std::string encode_scalars_event(const std::vector<std::pair<std::string, double>>& values,
                                 int64_t step, double wall_time);

// Seconds since the Unix epoch, with sub-second resolution, for wall_time arguments.
double unix_time_now();

// Appends scalar events to one event file. Every add_* call encodes its record and write()s it
// straight to the file (nothing is buffered in the process), so a killed process leaves every
// completed record readable; flush() and the destructor fsync the file. If a write fails (e.g.
// disk full) the partial record is cut off again and dgrl::Error names the file. Not
// thread-safe.
class EventWriter {
 public:
  // Creates `dir` if needed and a new file events.out.tfevents.<unix seconds>.<hostname> in it
  // (".<n>" is appended if that name is taken, e.g. by a second writer in the same second) and
  // writes the file_version record.
  explicit EventWriter(const std::string& dir);
  // Appends to dir/filename (a plain file name, no '/'), e.g. to continue the file of a resumed
  // run: the file is created with a file_version record if missing or empty. An existing file is
  // checked record by record first: a torn last record (a kill or full disk in mid-write) is cut
  // off so new records follow complete ones; any other damage throws dgrl::Error naming the file
  // and record, as appending after it would hide the new records from readers.
  EventWriter(const std::string& dir, const std::string& filename);
  ~EventWriter();
  EventWriter(const EventWriter&) = delete;
  EventWriter& operator=(const EventWriter&) = delete;

  void add_scalar(const std::string& tag, double value, int64_t step, double wall_time);
  // One Event whose Summary holds every (tag, value), all at the same step and wall time.
  // An empty list writes nothing.
  void add_scalars(const std::vector<std::pair<std::string, double>>& values, int64_t step,
                   double wall_time);
  // fsync: the records written so far survive a power loss, not just a killed process.
  void flush();

  const std::string& path() const { return path_; }
  // the file's name inside the directory, for EventWriter(dir, filename) after a resume
  const std::string& filename() const { return filename_; }

 private:
  std::string path_;
  std::string filename_;
  int fd_ = -1;
  long long size_ = 0;  // bytes of complete records in the file

  void open_append(const std::string& dir, const std::string& filename);
  void write_record(const std::string& event);
};

struct ScalarEvent {
  int64_t step = 0;
  double wall_time = 0;
  std::string tag;
  float simple_value = 0;
};

// Every simple_value in an event file, in file order (one entry per Value; an Event with several
// Values gives several entries with the same step and wall_time). Checks both CRCs of every
// record; throws dgrl::Error naming the file and the record index (0-based) on a CRC mismatch,
// a truncated record or an undecodable Event. Values that are not simple_value are skipped.
std::vector<ScalarEvent> read_scalar_events(const std::string& path);

}  // namespace dgrl
