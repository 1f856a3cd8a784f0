// Helpers shared by uwbkit subcommands: reading record files by extension, writing records to
// a .jsonl or .csv sink, solver-name parsing, and a progress line on stderr for long runs.
#pragma once

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/io/csv.hpp"
#include "uwb/io/error.hpp"

namespace uwbkit {

/// Reads a .jsonl or .csv record file (CSV: the type comes from the file name, see formats.md).
std::vector<uwb::Record> read_records(const std::string& path, bool lenient,
                                      uwb::io::ReadReport& report);

/// A file of records, JSON lines or CSV chosen by the extension ("-" is JSON lines on stdout).
/// CSV sinks hold one record type, given at construction.
class RecordSink {
 public:
  RecordSink(const std::string& path, std::string_view csv_type);
  void write(const uwb::Record& r);
  void close();

 private:
  std::string path_;
  std::ofstream file_;
  std::ostream* out_ = nullptr;
  std::unique_ptr<uwb::io::CsvWriter> csv_;
};

/// A progress line on stderr ("locate: 41 % (4100/10000)"), redrawn at most every 0.2 s,
/// only when stderr is a terminal or the run is longer than two seconds.
/// The whole file as text; throws InputError (kind io) naming it when it cannot be read.
std::string read_text(const std::string& path);

/// Runs gnuplot on the script file `script`; throws std::runtime_error starting with `what`
/// (the figure's path or the option that asked for it) when gnuplot is missing or fails.
void run_gnuplot(const std::string& script, const std::string& what);

class Progress {
 public:
  Progress(std::string label, std::size_t total);
  void set_total(std::size_t total) { total_ = total; }
  void update(std::size_t done);
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  std::chrono::steady_clock::time_point start_, last_;
  bool shown_ = false;
};

}  // namespace uwbkit
