#pragma once
// MP4 video of RGB frames, through an ffmpeg child process.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace dgrl {

// An MP4 written by an ffmpeg child process fed raw RGB frames through a pipe:
//   ffmpeg -y -f rawvideo -pix_fmt rgb24 -s WxH -r FPS -i - -pix_fmt yuv420p -vcodec CODEC OUT
// CODEC is libx264 when this ffmpeg has it, else mpeg4. Odd sizes are padded by one pixel
// (yuv420p needs even ones). ffmpeg's messages go to OUT.ffmpeg.log, removed after a success.
// SIGPIPE is ignored while the writer is open (a dying ffmpeg is then an error, not a kill).
class VideoWriter {
 public:
  // Throws dgrl::Error if ffmpeg is not on PATH (with the fix: apt-get install ffmpeg) or does
  // not start.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();  // closes; errors are dropped (call close() to see them)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // width * height * 3 bytes, rows top-down.
  void write(const std::vector<uint8_t>& rgb);
  // Waits for ffmpeg; throws dgrl::Error with its last message if it failed. Idempotent.
  void close();
  int frames() const { return frames_; }
  const std::string& codec() const { return codec_; }

 private:
  std::string path_, log_, codec_;
  int width_, height_;
  int frames_ = 0;
  std::FILE* pipe_ = nullptr;
};

}  // namespace dgrl
