// dgrl render of the grid tasks (src/cli/render_grid.cpp), through the dgrl executable.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;  // stdout and stderr
};

Result run(const std::string& args) {
  const std::string cmd = std::string(DGRL_BINARY_DIR) + "/bin/dgrl " + args + " 2>&1";
  Result r{0, ""};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Width and height from a PNG's IHDR chunk (big-endian, bytes 16..23).
std::array<int, 2> png_size(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char h[24] = {};
  f.read(reinterpret_cast<char*>(h), sizeof h);
  auto be = [&](int k) { return (h[k] << 24) | (h[k + 1] << 16) | (h[k + 2] << 8) | h[k + 3]; };
  return {{be(16), be(20)}};
}

TEST(RenderGrid, DrawsEachGridTaskWithoutGl) {
  const std::string dir =
      (fs::temp_directory_path() / ("dgrl_render_grid_" + std::to_string(getpid()))).string();
  fs::create_directories(dir);
  // the largest whole cell size within 480 x 480: 28 px for 13 x 17 cells, 48 for 10 x 10, and
  // 60 for the 6 x 6 mazes (plus their frame)
  const struct {
    const char* task;
    int w, h;
  } cases[] = {{"keychest", 17 * 28, 13 * 28},
               {"minigrid-keycorridor-s4r3", 480, 480},
               {"visual-spiral", 6 * 60 + 8, 6 * 60 + 8}};
  for (const auto& c : cases) {
    const std::string out = dir + "/" + c.task + ".png";
    Result r = run(std::string("render ") + c.task + " --out " + out + " --seed 3");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("drawn top-down without GL"), std::string::npos) << r.out;
    EXPECT_EQ(png_size(out), (std::array<int, 2>{{c.w, c.h}})) << c.task;
  }
  Result track = run("render keychest --out " + dir + "/t.png --camera track");
  EXPECT_EQ(track.code, 2);
  EXPECT_NE(track.out.find("use --camera top"), std::string::npos) << track.out;
  fs::remove_all(dir);
}

}  // namespace
