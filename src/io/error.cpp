// InputError and ReadReport (error.hpp): the one message format every reader uses,
// `FILE:LINE: FIELD: RULE`, and the lenient-mode tally of skipped lines by kind.
#include "uwb/io/error.hpp"

#include <algorithm>
#include <utility>

namespace uwb::io {
namespace {

// Control characters in a message would break the one-line contract of the CLI.
std::string printable(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return s;
}

std::string make_message(const std::string& file, std::size_t line, const std::string& field,
                         const std::string& rule) {
  std::string m = file.empty() ? std::string("<input>") : file;
  if (line > 0) m.append(":").append(std::to_string(line));
  m.append(": ");
  if (!field.empty()) m.append(field).append(": ");
  m.append(rule);
  return printable(std::move(m));
}

}  // namespace

InputError::InputError(std::string file, std::size_t line, std::string field, std::string rule)
    : std::runtime_error(make_message(file, line, field, rule)),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)),
      rule_(std::move(rule)) {}

void ReadReport::add_skip(const InputError& e) {
  ++skipped;
  ++skipped_by_kind[e.kind()];
  if (first_errors.size() < kMaxKeptErrors) first_errors.emplace_back(e.what());
}

void ReadReport::add_missing(const std::string& file, const std::string& field, std::size_t n) {
  missing_optional[{file, field}] += n;
}

std::size_t ReadReport::missing(const std::string& file, const std::string& field) const {
  const auto it = missing_optional.find({file, field});
  return it == missing_optional.end() ? 0 : it->second;
}

std::size_t ReadReport::missing_total() const {
  std::size_t n = 0;
  for (const auto& [key, count] : missing_optional) n += count;
  return n;
}

void ReadReport::merge(const ReadReport& o) {
  lines += o.lines;
  records += o.records;
  skipped += o.skipped;
  for (const auto& [k, n] : o.skipped_by_kind) skipped_by_kind[k] += n;
  for (const auto& m : o.first_errors)
    if (first_errors.size() < kMaxKeptErrors) first_errors.push_back(m);
  for (const auto& [key, n] : o.missing_optional) missing_optional[key] += n;
}

std::string ReadReport::summary() const {
  std::string s = "read " + std::to_string(lines) + " lines: " + std::to_string(records) +
                  " records, " + std::to_string(skipped) + " skipped";
  if (!skipped_by_kind.empty()) {
    // Most frequent kind first, ties by name, so the line reads the same on every run.
    std::vector<std::pair<std::string, std::size_t>> kinds(skipped_by_kind.begin(),
                                                           skipped_by_kind.end());
    std::stable_sort(kinds.begin(), kinds.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    s += " (";
    for (std::size_t i = 0; i < kinds.size(); ++i)
      s += (i ? ", " : "") + std::to_string(kinds[i].second) + " " + kinds[i].first;
    s += ")";
  }
  if (missing_optional.empty()) return s;
  // Grouped by file (in name order), fields in name order: "4 field.rssi, 3 field.rssi_fp in A5.csv".
  s += "; optional values read as missing: ";
  const std::string* file = nullptr;
  for (const auto& [key, n] : missing_optional) {
    if (file && *file != key.first) s += " in " + *file + "; ";
    else if (file) s += ", ";
    s += std::to_string(n) + " " + key.second;
    file = &key.first;
  }
  return s + " in " + *file;
}

}  // namespace uwb::io
