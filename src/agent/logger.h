#pragma once
// The run's metrics log: the trainer records named values (record(key, value)) and dumps them
// as one row per evaluation (dump(step)); writers plugged into the logger put each row where it
// belongs. The agent library brings metrics.csv (CsvWriter) and the progress line on stderr
// (ProgressWriter); whoever builds the trainer for `dgrl train` plugs in more (the TensorBoard
// writer, src/cli/commands.h), so the agent depends on no file format beyond its own CSV.
//
// A run's columns are fixed when it starts (its metrics.csv header): the logger writes exactly
// those, in that order, whatever else was recorded, so a run started by an older dgrl keeps the
// columns its file began with.
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace dgrl {

// One row: every column but "step", in the run's order, by name.
struct MetricRow {
  long long step = 0;
  double wall_time = 0;  // unix seconds: the run's start (Logger::t0) + its elapsed training time
  std::vector<std::pair<std::string, double>> values;
  // the value of column `name`, or `fallback` when the run has no such column
  double get(const std::string& name, double fallback = 0) const;
};

// What a writer sees of the log it is plugged into.
struct LogContext {
  std::string run_dir;
  double t0 = 0;                       // unix time of the run's start
  const std::vector<MetricRow>* rows;  // the run's rows so far (a resumed run's kept ones)
};

class MetricWriter {
 public:
  virtual ~MetricWriter() = default;
  // The name under which the file this writer appends to is kept in checkpoints, so that a
  // resumed run continues the same file (e.g. "tb_file"); empty for writers without one.
  virtual std::string file_key() const { return {}; }
  // Plugged into a run, and again after a resume or rollback dropped rows: a writer that keeps
  // a file of its own makes it hold exactly ctx.rows. `file` is the name kept under file_key()
  // (empty: none yet); the writer sets it to the file it writes.
  virtual void attach(const LogContext& /*ctx*/, std::string& /*file*/) {}
  virtual void write(const MetricRow& row) = 0;
  // called before each checkpoint: what was written so far survives a power loss
  virtual void flush() {}
};

class Logger {
 public:
  // columns[0] must be "step"
  void set_columns(std::vector<std::string> columns);
  const std::vector<std::string>& columns() const { return columns_; }

  void record(const std::string& key, double value);
  // One row of the run's columns from the values recorded since the last dump, handed to every
  // writer at wall time t0 + elapsed; throws dgrl::Error for a column nothing recorded.
  void dump(long long step, double elapsed);

  // The directory writers' files go in; set before any writer is added.
  void set_run_dir(const std::string& dir) { run_dir_ = dir; }
  void add_writer(std::unique_ptr<MetricWriter> w);
  // The rows that stand after a resume or a rollback: every writer re-attaches to them.
  void restart(std::vector<MetricRow> rows);
  void flush();
  // t0 and the writers' files into / from the checkpoint's state section
  void save(nlohmann::json& state) const;
  void load(const nlohmann::json& state);

  // unix time of the run's start (checkpointed: wall times continue across resumes)
  double t0 = 0;
  // each writer's file (MetricWriter::file_key -> name), checkpointed
  std::map<std::string, std::string> files;

 private:
  void attach(MetricWriter& w);
  std::string run_dir_;
  std::vector<std::string> columns_;
  std::map<std::string, double> pending_;
  std::vector<MetricRow> rows_;  // every row of the run, for writers plugged in later
  std::vector<std::unique_ptr<MetricWriter>> writers_;
};

// RUN_DIR/metrics.csv: a header naming the run's columns, then one line per row.
class CsvWriter : public MetricWriter {
 public:
  explicit CsvWriter(std::string path) : path_(std::move(path)) {}
  void write(const MetricRow& row) override;

  // A new run's file: the header alone.
  static void create(const std::string& path, const std::vector<std::string>& columns);
  // A resumed run's file, cut back to the rows up to `step` (later rows, written after the
  // checkpoint, and partial ones, cut short by a kill, are dropped) and rewritten. Returns its
  // columns as the header names them; each must be one of `known` (a one-line dgrl::Error
  // otherwise). `rows` receives the kept rows, with wall time t0 + their time/elapsed_s.
  static std::vector<std::string> truncate(const std::string& path,
                                           const std::vector<std::string>& known, long long step,
                                           double t0, std::vector<MetricRow>* rows);

 private:
  std::string path_;
};

// The line on stderr after each evaluation: step, steps/s, success, graph size and ETA
// (rewritten in place on a terminal).
class ProgressWriter : public MetricWriter {
 public:
  // total_steps is the run's (a resume may extend it), so it must outlive the writer
  ProgressWriter(std::string env, const long long& total_steps)
      : env_(std::move(env)), total_steps_(total_steps) {}
  void write(const MetricRow& row) override;

 private:
  std::string env_;
  const long long& total_steps_;
};

// A number as metrics.csv writes it (10 significant digits).
std::string metric_text(double v);
bool stderr_is_tty();
// seconds since the Unix epoch (wall times of rows)
double unix_seconds();

}  // namespace dgrl
