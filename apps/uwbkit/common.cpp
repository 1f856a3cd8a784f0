// Shared helpers of the uwbkit subcommands (see common.hpp).
#include "common.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <fstream>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include "uwb/io/jsonl.hpp"
#include "uwb/io/record_file.hpp"

namespace uwbkit {

namespace {
bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

std::vector<uwb::Record> read_records(const std::string& path, bool lenient,
                                      uwb::io::ReadReport& report) {
  return uwb::io::read_records(std::filesystem::path(path), {.lenient = lenient}, &report);
}

RecordSink::RecordSink(const std::string& path, std::string_view csv_type) : path_(path) {
  if (path == "-") {
    out_ = &std::cout;
    return;
  }
  file_.open(path);
  if (!file_) throw uwb::io::InputError(path, 0, "", "cannot open for writing");
  out_ = &file_;
  if (ends_with(path, ".csv"))
    csv_ = std::make_unique<uwb::io::CsvWriter>(file_, csv_type);
  else if (!ends_with(path, ".jsonl"))
    throw uwb::io::InputError(path, 0, "", "unknown extension: expected .jsonl or .csv");
}

void RecordSink::write(const uwb::Record& r) {
  if (csv_)
    csv_->write(r);
  else
    uwb::io::write_jsonl(*out_, r);
}

void RecordSink::close() {
  out_->flush();
  if (file_.is_open()) {
    file_.close();
    if (file_.fail()) throw std::runtime_error(path_ + ": write failed");
  }
}

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(std::size_t done) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200)) return;
  const bool tty = isatty(STDERR_FILENO) != 0;
  if (!tty && now - start_ < std::chrono::seconds(2)) return;
  last_ = now;
  shown_ = true;
  const double pct = total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0;
  std::fprintf(stderr, tty ? "\r%s: %3.0f %% (%zu/%zu)" : "%s: %3.0f %% (%zu/%zu)\n", label_.c_str(),
               pct, done, total_);
  std::fflush(stderr);
}

void Progress::finish() {
  if (shown_ && isatty(STDERR_FILENO)) std::fprintf(stderr, "\r\033[K");
}

std::ofstream open_output(const std::filesystem::path& p) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error(p.string() + ": cannot open for writing");
  return f;
}

void close_output(std::ofstream& f, const std::filesystem::path& p) {
  f.close();
  if (!f) throw std::runtime_error(p.string() + ": write failed");
}

int default_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(std::min(n, 64u));
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw uwb::io::InputError(path, 0, "", "cannot read").with_kind("io");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void run_gnuplot(const std::string& script, const std::string& what) {
  const std::string cmd = "gnuplot '" + script + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error(what + ": cannot run gnuplot");
  std::string output;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) output += buf;
  if (pclose(p) != 0)
    throw std::runtime_error(what + ": gnuplot failed (install Debian package gnuplot-nox): " + output);
}

uwb::sim::SimStats simulate_scenario(const uwb::sim::Scenario& s, uwb::sim::Sink& sink,
                                     std::optional<std::uint64_t> seed, Progress* progress,
                                     const std::string& scenario_path) {
  uwb::sim::RunOptions opt;
  opt.seed = seed;
  if (progress) opt.progress = [progress](double t) { progress->update(static_cast<std::size_t>(t * 1000)); };
  try {
    return uwb::sim::simulate(s, sink, opt);
  } catch (const std::invalid_argument& e) {
    throw uwb::io::InputError(scenario_path, 0, "", e.what()).with_kind("inconsistent");
  }
}

}  // namespace uwbkit
