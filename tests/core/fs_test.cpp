// File helpers under a full disk: a file-size limit (RLIMIT_FSIZE, with SIGXFSZ ignored, as the
// dgrl CLI does) makes writes fail with EFBIG exactly where ENOSPC would hit on a full disk.
#include "core/fs.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>

#include "test_util.h"

namespace dgrl {
namespace {

namespace fs = std::filesystem;

// Limits the size of files this process writes while alive.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit r = saved_;
    r.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &r);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = nullptr;
};

std::string fresh_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("dgrl_fs_" + name)).string();
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Fs, AtomicWriteOnAFullDiskKeepsTheOldFile) {
  std::string dir = fresh_dir("atomic");
  std::string path = dir + "/state.bin";
  write_file_atomic(path, "old contents");
  std::string err;
  {
    FileSizeLimit limit(4096);
    err = error_of([&] { write_file_atomic(path, std::string(100000, 'x')); });
  }
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find("write failed: File too large"), std::string::npos) << err;
  EXPECT_EQ(read_file(path), "old contents");
  EXPECT_FALSE(file_exists(path + ".tmp"));  // no half-written temporary is left behind
}

TEST(Fs, AppendOnAFullDiskLeavesOnlyWholeLines) {
  std::string dir = fresh_dir("append");
  std::string path = dir + "/metrics.csv";
  append_line(path, "a,b");
  std::string err;
  {
    FileSizeLimit limit(64);
    err = error_of([&] { append_line(path, std::string(200, '1')); });
  }
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  EXPECT_EQ(read_file(path), "a,b\n");
}

TEST(Fs, UnwritablePlacesAreReported) {
  // /proc refuses new entries even for root, so this holds whoever runs the tests
  std::string err = error_of([] { make_dirs("/proc/dgrl_no_such_dir/run"); });
  EXPECT_NE(err.find("/proc/dgrl_no_such_dir/run: cannot create directory"), std::string::npos)
      << err;
  err = error_of([] { write_file_atomic("/proc/dgrl_no_file", "x"); });
  EXPECT_NE(err.find("/proc/dgrl_no_file: cannot write"), std::string::npos) << err;
}

}  // namespace
}  // namespace dgrl
