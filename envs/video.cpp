#include "envs/video.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>

#include "core/error.h"
#include "envs/frame_checks.h"

namespace dgrl {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool on_path(const std::string& exe) {
  const char* p = std::getenv("PATH");
  std::stringstream ss(p ? p : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    if (::access((dir + "/" + exe).c_str(), X_OK) == 0) return true;
  }
  return false;
}

bool ffmpeg_has_libx264() {
  static std::once_flag once;
  static bool has = false;
  std::call_once(once, [] {
    std::FILE* f = ::popen("ffmpeg -hide_banner -encoders 2>/dev/null", "r");
    if (!f) return;
    std::string text;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) text.append(buf, n);
    ::pclose(f);
    has = text.find(" libx264 ") != std::string::npos;
  });
  return has;
}

std::string last_line(const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "r");
  if (!f) return "";
  std::string line, last;
  char buf[1024];
  while (std::fgets(buf, sizeof(buf), f)) {
    line = buf;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (!line.empty()) last = line;
  }
  std::fclose(f);
  return last;
}

// SIGPIPE is ignored while any VideoWriter is open, and restored after the last one closes.
std::mutex sigpipe_mu;
int sigpipe_users = 0;
struct sigaction sigpipe_old;

void hold_sigpipe() {
  std::lock_guard<std::mutex> lock(sigpipe_mu);
  if (sigpipe_users++ == 0) {
    struct sigaction ign;
    std::memset(&ign, 0, sizeof(ign));
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &sigpipe_old);
  }
}

void release_sigpipe() {
  std::lock_guard<std::mutex> lock(sigpipe_mu);
  if (--sigpipe_users == 0) sigaction(SIGPIPE, &sigpipe_old, nullptr);
}

}  // namespace

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : path_(path), log_(path + ".ffmpeg.log"), width_(width), height_(height) {
  check_frame_size(path, width, height);
  if (!(fps > 0) || !std::isfinite(fps))
    throw Error(path + ": video frame rate must be > 0 (got " + std::to_string(fps) + ")");
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  struct stat st;
  if (!dir.empty() && (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)))
    throw Error(path + ": directory '" + dir + "' does not exist (create it first)");
  if (!on_path("ffmpeg")) {
    throw Error(path +
                ": writing MP4 needs ffmpeg, which is not on PATH (apt-get install ffmpeg, or "
                "write a .png)");
  }
  codec_ = ffmpeg_has_libx264() ? "libx264" : "mpeg4";
  std::ostringstream cmd;
  char rate[32];
  std::snprintf(rate, sizeof(rate), "%.6g", fps);
  cmd << "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " << width << "x" << height
      << " -r " << rate << " -i - ";
  if (width % 2 || height % 2) cmd << "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' ";
  cmd << "-pix_fmt yuv420p -vcodec " << codec_ << (codec_ == "mpeg4" ? " -q:v 3" : "") << " "
      << shell_quote(path) << " 2> " << shell_quote(log_);
  hold_sigpipe();
  pipe_ = ::popen(cmd.str().c_str(), "w");
  if (!pipe_) {
    release_sigpipe();
    throw Error(path + ": cannot start ffmpeg (" + std::strerror(errno) + ")");
  }
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // dropped, as documented; close() reports it
  }
}

void VideoWriter::write(const std::vector<uint8_t>& rgb) {
  if (!pipe_) throw Error(path_ + ": VideoWriter::write after close()");
  if (rgb.size() != static_cast<size_t>(width_) * height_ * 3) {
    throw Error(path_ + ": video frame has " + std::to_string(rgb.size()) + " bytes, expected " +
                std::to_string(static_cast<size_t>(width_) * height_ * 3) + " (" +
                std::to_string(width_) + "x" + std::to_string(height_) + " RGB)");
  }
  if (std::fwrite(rgb.data(), 1, rgb.size(), pipe_) != rgb.size()) {
    ::pclose(pipe_);
    pipe_ = nullptr;
    release_sigpipe();
    const std::string why = last_line(log_);
    throw Error(path_ + ": ffmpeg stopped taking frames (" +
                (why.empty() ? std::string("no message") : why) + "; see " + log_ + ")");
  }
  ++frames_;
}

void VideoWriter::close() {
  if (!pipe_) return;
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  release_sigpipe();
  if (status != 0) {
    const std::string why = last_line(log_);
    throw Error(path_ + ": ffmpeg failed (status " + std::to_string(status) + ": " +
                (why.empty() ? std::string("no message") : why) + "; see " + log_ + ")");
  }
  std::remove(log_.c_str());
}

}  // namespace dgrl
