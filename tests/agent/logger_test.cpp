// Logger: named metrics in the run's column order, writers plugged in at any time, and
// metrics.csv's header and truncation on resume (alone, and through a resumed Trainer).
#include "agent/logger.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "core/fs.h"
#include "fixtures.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

// A run started before the hl/ columns existed keeps the columns its metrics.csv began with; a
// header with a column dgrl does not know is a one-line error.
TEST(Trainer, ResumedRunKeepsTheColumnsItsMetricsFileBeganWith) {
  pin_compute_threads();
  RunConfig c = tiny_learned_config();
  c.train.total_steps = 800;
  std::string d = fresh_dir("old_columns");
  { Trainer(c, d).run(/*stop_after_steps=*/400); }
  // rewrite the file as an older dgrl wrote it: the base columns only
  std::string old_header;
  for (size_t i = 0; i < kMetricColumns.size(); ++i)
    old_header += (i ? "," : "") + kMetricColumns[i];
  write_file_atomic(d + "/metrics.csv", old_header + "\n");
  { Trainer::resume(d)->run(); }
  std::istringstream in(read_file(d + "/metrics.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, old_header);
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','),
              std::count(old_header.begin(), old_header.end(), ','));
  }
  EXPECT_GT(rows, 0);

  write_file_atomic(d + "/metrics.csv", old_header + ",bogus/column\n");
  try {
    Trainer::resume(d);
    ADD_FAILURE() << "an unknown column was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown column 'bogus/column'"), std::string::npos)
        << e.what();
  }
}

// Keeps what it is handed.
struct RecordingWriter : MetricWriter {
  std::vector<MetricRow>* rows;
  int* attached;
  RecordingWriter(std::vector<MetricRow>* r, int* a) : rows(r), attached(a) {}
  std::string file_key() const override { return "test_file"; }
  void attach(const LogContext& ctx, std::string& file) override {
    *rows = *ctx.rows;
    ++*attached;
    if (file.empty()) file = "rows.txt";
  }
  void write(const MetricRow& row) override { rows->push_back(row); }
};

TEST(Logger, RowsHoldTheRunsColumnsByNameInTheirOrder) {
  const std::string dir = fresh_dir("logger_rows");
  fs::create_directories(dir);
  Logger log;
  log.set_columns({"step", "b", "a"});
  log.set_run_dir(dir);
  log.t0 = 1000;
  CsvWriter::create(dir + "/metrics.csv", log.columns());
  log.add_writer(std::make_unique<CsvWriter>(dir + "/metrics.csv"));
  std::vector<MetricRow> seen;
  int attached = 0;
  log.add_writer(std::make_unique<RecordingWriter>(&seen, &attached));
  EXPECT_EQ(log.files.at("test_file"), "rows.txt");
  log.record("a", 1.5);
  log.record("extra", 9);  // not a column of this run: left out
  log.record("b", 0.25);
  log.dump(40, 2.5);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].step, 40);
  EXPECT_EQ(seen[0].wall_time, 1002.5);
  EXPECT_EQ(seen[0].values, (std::vector<std::pair<std::string, double>>{{"b", 0.25}, {"a", 1.5}}));
  EXPECT_EQ(seen[0].get("a"), 1.5);
  EXPECT_EQ(seen[0].get("none", -1), -1);
  EXPECT_EQ(read_file(dir + "/metrics.csv"), "step,b,a\n40,0.25,1.5\n");
  // every column needs a value in every row
  log.record("a", 1);
  const std::string e = error_of([&] { log.dump(80, 3); });
  EXPECT_NE(e.find("no value recorded for column 'b'"), std::string::npos) << e;
  // a writer plugged in later, or re-attached after a restart, starts from the rows that stand
  std::vector<MetricRow> late;
  int late_attached = 0;
  log.add_writer(std::make_unique<RecordingWriter>(&late, &late_attached));
  EXPECT_EQ(late.size(), 1u);
  log.restart({});
  EXPECT_TRUE(late.empty());
  EXPECT_EQ(attached, 2);
  nlohmann::json st;
  log.save(st);
  Logger back;
  back.load(st);
  EXPECT_EQ(back.t0, 1000);
  EXPECT_EQ(back.files.at("test_file"), "rows.txt");
  EXPECT_THROW(log.set_columns({"a", "step"}), Error);
}

TEST(CsvWriter, TruncateKeepsTheRowsUpToTheCheckpointAndDropsPartialOnes) {
  const std::string dir = fresh_dir("csv_truncate");
  fs::create_directories(dir);
  const std::string path = dir + "/metrics.csv";
  write_file_atomic(path, "step,x,time/elapsed_s\n100,1,10\n200,2,20\n300,3,30\n250,4\n400,5,40\n");
  std::vector<MetricRow> rows;
  const std::vector<std::string> known = {"step", "x", "y", "time/elapsed_s"};
  EXPECT_EQ(CsvWriter::truncate(path, known, 300, 1000, &rows),
            (std::vector<std::string>{"step", "x", "time/elapsed_s"}));
  EXPECT_EQ(read_file(path), "step,x,time/elapsed_s\n100,1,10\n200,2,20\n300,3,30\n");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].step, 200);
  EXPECT_EQ(rows[1].get("x"), 2);
  EXPECT_EQ(rows[1].wall_time, 1020);
  write_file_atomic(path, "step,x,bogus\n");
  const std::string e = error_of([&] { CsvWriter::truncate(path, known, 0, 0, &rows); });
  EXPECT_NE(e.find("unknown column 'bogus'"), std::string::npos) << e;
  write_file_atomic(path, "x,step\n");
  EXPECT_THROW(CsvWriter::truncate(path, known, 0, 0, &rows), Error);
}

}  // namespace
}  // namespace dgrl
