// dgrl report in a real browser: headless Chromium loads the page, its DOM holds the expected
// sections, and a screenshot of it is not blank. Also dgrl plot and graph export formats.
#include <gtest/gtest.h>
#include <png.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "core/fs.h"

namespace {

namespace fs = std::filesystem;

std::pair<int, std::string> sh(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::string dgrl() { return std::string(DGRL_BINARY_DIR) + "/bin/dgrl "; }

// Distinct RGB colours in a PNG (a blank page has one or two).
int distinct_colours(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return -1;
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> px(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, px.data(), 0, nullptr)) return -1;
  std::set<int> colours;
  for (size_t i = 0; i + 2 < px.size() && colours.size() < 1000; i += 3)
    colours.insert(px[i] << 16 | px[i + 1] << 8 | px[i + 2]);
  return static_cast<int>(colours.size());
}

class Report : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in its own process, in parallel: one directory per process
    root_ =
        (fs::temp_directory_path() / ("dgrl_report_test_" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    const std::string tiny =
        "total_steps=1200 train.warmup_steps=300 train.eval_interval=400 train.eval_episodes=2 "
        "train.final_eval_episodes=2 train.checkpoint_interval=400 train.graph_interval=300 "
        "low.actor_critic.hidden=32 low.actor_critic.batch_size=32 planner.min_nodes=2 "
        "replay.capacity=20000";
    for (const char* name : {"g0", "g1", "n0"}) {
      std::string hl = name[0] == 'g' ? "graph" : "none";
      std::string seed = std::string(1, name[1]);
      auto [rc, out] =
          sh(dgrl() + "train " + DGRL_SOURCE_DIR + "/configs/pointmaze_u.yaml " + tiny +
             " high_level=" + hl + " seed=" + seed + " --out " + root_ + "/" + name);
      if (rc != 0) {
        setup_error_ = out;  // reported by each test: a failure here must fail, not skip, them
        return;
      }
    }
  }
  void SetUp() override { ASSERT_EQ(setup_error_, "") << "training the runs failed"; }
  static std::string root_, setup_error_;
};
std::string Report::root_, Report::setup_error_;

TEST_F(Report, PageLoadsInChromiumWithItsSections) {
  if (sh("command -v chromium").first != 0) GTEST_SKIP() << "chromium is not installed";
  const std::string html = root_ + "/report.html";
  auto [rc, out] =
      sh(dgrl() + "report " + root_ + "/g0 " + root_ + "/g1 " + root_ + "/n0 --out " + html);
  ASSERT_EQ(rc, 0) << out;
  const std::string flags =
      "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1200,1600 ";
  auto [drc, dom] = sh("timeout 120 " + flags + "--dump-dom file://" + html);
  ASSERT_EQ(drc, 0) << dom;
  for (const char* id : {"summary", "curves", "graphs", "codebook", "configs"})
    EXPECT_NE(dom.find("<section id=\"" + std::string(id) + "\""), std::string::npos) << id;
  EXPECT_NE(dom.find("class=\"node\""), std::string::npos);    // graph pictures came through
  EXPECT_NE(dom.find("high_level=graph"), std::string::npos);  // the compare table's groups
  const std::string png = root_ + "/report.png";
  auto [src, sout] = sh("timeout 120 " + flags + "--screenshot=" + png + " file://" + html);
  ASSERT_EQ(src, 0) << sout;
  EXPECT_GT(distinct_colours(png), 20);
}

TEST_F(Report, PlotAndGraphExportsAgreeWithGraphStats) {
  auto [rc, out] = sh(dgrl() + "plot " + root_ + "/g0 " + root_ + "/g1 " + root_ +
                      "/n0 --metric eval/success_rate --out " + root_ + "/curves.svg");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("2 groups, 3 runs"), std::string::npos) << out;
  std::string svg = dgrl::read_file(root_ + "/curves.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("high_level=graph (2 seeds)"), std::string::npos);

  auto [grc, stats] = sh(dgrl() + "graph stats " + root_ + "/g0");
  ASSERT_EQ(grc, 0) << stats;
  int nodes = 0, edges = 0;
  ASSERT_EQ(std::sscanf(stats.c_str(), "nodes %d edges %d", &nodes, &edges), 2) << stats;
  for (const char* f : {"dot", "graphml", "svg", "json"}) {
    auto [xrc, xout] = sh(dgrl() + "graph export " + root_ + "/g0 --format " + f + " --plan 0 " +
                          "--out " + root_ + "/graph." + f);
    ASSERT_EQ(xrc, 0) << xout;
  }
  if (sh("command -v dot").first != 0) GTEST_SKIP() << "graphviz is not installed";
  // Graphviz reads both exports, and their node and edge counts match graph stats
  auto [drc, counts] =
      sh("gvpr 'BEG_G { printf(\"%d %d\\n\", nNodes($G), nEdges($G)); }' " + root_ + "/graph.dot");
  ASSERT_EQ(drc, 0) << counts;
  auto [mrc, mcounts] = sh("graphml2gv " + root_ + "/graph.graphml 2>/dev/null | gvpr " +
                           "'BEG_G { printf(\"%d %d\\n\", nNodes($G), nEdges($G)); }'");
  ASSERT_EQ(mrc, 0) << mcounts;
  EXPECT_EQ(mcounts, std::to_string(nodes) + " " + std::to_string(edges) + "\n");
  auto [src, svgout] = sh("dot -Tsvg " + root_ + "/graph.dot -o " + root_ + "/graph_dot.svg");
  EXPECT_EQ(src, 0) << svgout;
  int dn = 0, de = 0;
  ASSERT_EQ(std::sscanf(counts.c_str(), "%d %d", &dn, &de), 2) << counts;
  EXPECT_EQ(dn, nodes);
  EXPECT_LE(de, edges);  // DOT leaves out unusable edges, as search does
}

}  // namespace
