#pragma once
// File helpers. Every file a run writes goes through write_file_atomic, so that a kill or a full
// disk leaves either the old file or the new one, never half of one.
#include <string>
#include <string_view>
#include <vector>

namespace dgrl {

// Writes to PATH.tmp, fsyncs it, renames it over PATH and fsyncs the directory. Throws dgrl::Error
// naming the path and the OS error (e.g. "No space left on device") on failure; PATH is untouched.
void write_file_atomic(const std::string& path, const std::string& data);
// The same with the file's bytes given as consecutive pieces, so that a large file (a checkpoint:
// header, replay, graph) is written without first copying its parts into one string.
void write_file_atomic(const std::string& path, const std::vector<std::string_view>& parts);
// Whole file as bytes; throws dgrl::Error naming the path if it cannot be read.
std::string read_file(const std::string& path);
bool file_exists(const std::string& path);
// mkdir -p; throws dgrl::Error naming the path if it cannot be created or is not writable.
void make_dirs(const std::string& path);
// Appends one line (with '\n') and flushes; used for metrics.csv, whose rows are whole lines.
void append_line(const std::string& path, const std::string& line);

}  // namespace dgrl
