// Helpers shared by uwbkit subcommands: reading record files by extension, writing records to
// a .jsonl or .csv sink, solver-name parsing, and a progress line on stderr for long runs.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/io/csv.hpp"
#include "uwb/io/error.hpp"
#include "uwb/sim/simulator.hpp"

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

/// A file to write a study's or command's output to; throws std::runtime_error naming it when it
/// cannot be opened (open_output) or when a write failed (close_output).
std::ofstream open_output(const std::filesystem::path& p);
void close_output(std::ofstream& f, const std::filesystem::path& p);

/// The machine's cores (for --threads defaults), 1 when unknown, at most 64.
int default_threads();

/// Runs fn(first, count) -> std::vector<T> over [0, n) in chunks of `chunk` on `threads` threads
/// (the calling one included) and stores each chunk's results at [first, first + count): with
/// per-item seeds the result is the same for any thread count. `progress(done)` is called from
/// the calling thread only, with the items finished so far.
template <class T, class Fn>
std::vector<T> parallel_chunks(std::int64_t n, int threads, std::int64_t chunk, Fn fn,
                               const std::function<void(std::int64_t)>& progress = {}) {
  std::vector<T> out(static_cast<std::size_t>(std::max<std::int64_t>(n, 0)));
  std::atomic<std::int64_t> next{0}, done{0};
  const auto work = [&](bool report) {
    for (;;) {
      const std::int64_t first = next.fetch_add(chunk);
      if (first >= n) return;
      const std::int64_t count = std::min(chunk, n - first);
      auto part = fn(first, count);
      std::move(part.begin(), part.end(), out.begin() + first);
      done += count;
      if (report && progress) progress(done.load());
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (progress) progress(n);
  return out;
}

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

/// uwb::sim::simulate the way every command runs it: with the --seed override if any,
/// reporting its progress (sim seconds) on `progress` unless null, and a scenario that reads
/// well but cannot run (a slot shorter than its frames) thrown as an InputError of kind
/// "inconsistent" naming `scenario_path`.
uwb::sim::SimStats simulate_scenario(const uwb::sim::Scenario& s, uwb::sim::Sink& sink,
                                     std::optional<std::uint64_t> seed, Progress* progress,
                                     const std::string& scenario_path);

}  // namespace uwbkit
