#include "agent/logger.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include "core/error.h"
#include "core/fs.h"

namespace dgrl {

std::string metric_text(double v) {
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

bool stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

double unix_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double MetricRow::get(const std::string& name, double fallback) const {
  for (const auto& [k, v] : values)
    if (k == name) return v;
  return fallback;
}

void Logger::set_columns(std::vector<std::string> columns) {
  if (columns.empty() || columns[0] != "step")
    throw Error("metrics: the first column must be 'step'");
  columns_ = std::move(columns);
}

void Logger::record(const std::string& key, double value) { pending_[key] = value; }

void Logger::dump(long long step, double elapsed) {
  MetricRow row;
  row.step = step;
  row.wall_time = t0 + elapsed;
  for (size_t i = 1; i < columns_.size(); ++i) {
    auto it = pending_.find(columns_[i]);
    if (it == pending_.end())
      throw Error(run_dir_ + "/metrics.csv: no value recorded for column '" + columns_[i] + "'");
    row.values.emplace_back(columns_[i], it->second);
  }
  pending_.clear();
  for (auto& w : writers_) w->write(row);
  rows_.push_back(std::move(row));
}

void Logger::attach(MetricWriter& w) {
  const LogContext ctx{run_dir_, t0, &rows_};
  const std::string key = w.file_key();
  std::string file = key.empty() ? "" : files[key];
  w.attach(ctx, file);
  if (!key.empty()) files[key] = file;
}

void Logger::add_writer(std::unique_ptr<MetricWriter> w) {
  attach(*w);
  writers_.push_back(std::move(w));
}

void Logger::restart(std::vector<MetricRow> rows) {
  rows_ = std::move(rows);
  pending_.clear();
  for (auto& w : writers_) attach(*w);
}

void Logger::flush() {
  for (auto& w : writers_) w->flush();
}

// "tb_t0", "tb_file": the names checkpoints have always kept them under
void Logger::save(nlohmann::json& st) const {
  st["tb_t0"] = t0;
  for (const auto& [key, file] : files) st[key] = file;
}

void Logger::load(const nlohmann::json& st) {
  t0 = st.value("tb_t0", 0.0);
  if (t0 == 0) t0 = unix_seconds();  // a run from before wall times were kept
  files.clear();
  for (auto it = st.begin(); it != st.end(); ++it) {
    const std::string& k = it.key();
    if (it->is_string() && k.size() > 5 && k.compare(k.size() - 5, 5, "_file") == 0 &&
        !it->get<std::string>().empty())
      files[k] = it->get<std::string>();
  }
}

void CsvWriter::write(const MetricRow& row) {
  std::string line = metric_text(static_cast<double>(row.step));
  for (const auto& kv : row.values) line += "," + metric_text(kv.second);
  append_line(path_, line);
}

void CsvWriter::create(const std::string& path, const std::vector<std::string>& columns) {
  std::string header;
  for (size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
  write_file_atomic(path, header + "\n");
}

namespace {
std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}
}  // namespace

std::vector<std::string> CsvWriter::truncate(const std::string& path,
                                             const std::vector<std::string>& known, long long step,
                                             double t0, std::vector<MetricRow>* rows) {
  std::istringstream in(read_file(path));
  std::string line, kept;
  std::vector<std::string> columns = known;
  if (std::getline(in, line) && !line.empty()) {
    std::vector<std::string> header = split_csv_line(line);
    for (const auto& c : header)
      if (std::find(known.begin(), known.end(), c) == known.end())
        throw Error(path + ": unknown column '" + c +
                    "' in the header (restore the file's first line from another run of the "
                    "same agent)");
    if (header.empty() || header[0] != "step")
      throw Error(path +
                  ": the header must start with 'step' (restore its first line from another "
                  "run of the same agent)");
    columns = header;
  }
  in.clear();
  in.seekg(0);
  const auto n = static_cast<long>(columns.size());
  const auto elapsed = std::find(columns.begin(), columns.end(), "time/elapsed_s");
  bool first = true;
  rows->clear();
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (!first) {
      if (std::count(line.begin(), line.end(), ',') + 1 != n) continue;  // a partial row
      if (std::atoll(line.substr(0, line.find(',')).c_str()) > step) continue;
      std::vector<std::string> cells = split_csv_line(line);
      if (static_cast<long>(cells.size()) == n) {  // (a trailing empty cell splits short)
        MetricRow row;
        row.step = static_cast<long long>(std::atof(cells[0].c_str()));
        for (size_t i = 1; i < cells.size(); ++i)
          row.values.emplace_back(columns[i], std::atof(cells[i].c_str()));
        const double t =
            elapsed != columns.end() ? std::atof(cells[elapsed - columns.begin()].c_str()) : 0;
        row.wall_time = t0 + t;
        rows->push_back(std::move(row));
      }
    }
    first = false;
    kept += line + "\n";
  }
  write_file_atomic(path, kept);
  return columns;
}

void ProgressWriter::write(const MetricRow& row) {
  const double rate = row.get("time/steps_per_s");
  const double eta = rate > 0 ? (total_steps_ - row.step) / rate : 0;
  std::fprintf(stderr,
               "%s[%s] step %lld/%lld  %.0f steps/s  eval success %.2f  rollout %.2f  graph %d "
               "nodes  ETA %.0fs%s",
               stderr_is_tty() ? "\r\033[K" : "", env_.c_str(), row.step, total_steps_, rate,
               row.get("eval/success_rate"), row.get("rollout/success_rate"),
               static_cast<int>(row.get("graph/nodes")), eta, stderr_is_tty() ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace dgrl
