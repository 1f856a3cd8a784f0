/// @file error.hpp
/// Bad external input (STYLE.md habit 5, second channel): one exception type whose message
/// names the file, the line, the field and the rule broken, e.g.
/// `walk.jsonl:12: range_m: must be >= 0 (got -0.3)`.
#pragma once

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace uwb::io {

class InputError : public std::runtime_error {
 public:
  /// `line` is 1-based; 0 means "the whole file". `field` may be empty.
  InputError(std::string file, std::size_t line, std::string field, std::string rule);
  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  const std::string& field() const noexcept { return field_; }
  const std::string& rule() const noexcept { return rule_; }
  /// A short category for lenient-mode counts: "malformed", "unknown-field", "missing-field",
  /// "duplicate-field", "wrong-type", "non-finite", "out-of-range", "bad-value", "inconsistent",
  /// "unknown-type", "unknown-anchor", "duplicate-id", "empty", "io", and "truncated" (a last
  /// line cut short, skipped and counted even in strict mode) (docs/formats.md).
  const std::string& kind() const noexcept { return kind_; }
  InputError& with_kind(std::string kind) { kind_ = std::move(kind); return *this; }

 private:
  std::string file_;
  std::size_t line_;
  std::string field_;
  std::string rule_;
  std::string kind_ = "malformed";
};

/// How readers treat a bad line: strict (default) throws the first InputError; lenient skips
/// the line and counts it in a ReadReport. Nothing is skipped silently. In both modes a last
/// line without its newline that cannot be read (the recorder stopped mid-write) is skipped and
/// counted as kind "truncated".
struct ReadOptions {
  bool lenient = false;
};

/// What a read did: lines seen, records kept, lines skipped by kind, the first few errors, and
/// the optional values read as missing. The record-file readers (read_jsonl, read_csv, the MILUV
/// file readers) reset the report they are given, so it describes that one read; the Hanyang
/// readers and read_experiment add to it, so one report describes a whole case.
struct ReadReport {
  std::size_t lines = 0;    ///< physical lines of the file, blank, comment and header included
  std::size_t records = 0;
  std::size_t skipped = 0;
  std::map<std::string, std::size_t> skipped_by_kind;
  std::vector<std::string> first_errors;  ///< up to kMaxKeptErrors messages
  static constexpr std::size_t kMaxKeptErrors = 10;
  /// 1-based source line of each kept record (same order as the returned records), so later
  /// checks (check_anchors) can name the line. Filled by the readers.
  std::vector<std::size_t> record_lines;
  /// Optional values read as missing (std::nullopt) in the records kept, per (file, field): a
  /// non-finite value (nan, inf, -inf, a number beyond a double), an empty cell of a dataset
  /// file, a JSON null or "" (docs/formats.md, "Optional values that are not numbers"). A
  /// record skipped for another reason adds nothing here.
  std::map<std::pair<std::string, std::string>, std::size_t> missing_optional;

  void add_skip(const InputError& e);
  void add_missing(const std::string& file, const std::string& field, std::size_t n = 1);
  /// Optional values of `field` in `file` read as missing.
  std::size_t missing(const std::string& file, const std::string& field) const;
  std::size_t missing_total() const;
  /// Adds another read's counts (lines, records, skips, first errors, missing values; not
  /// record_lines, which belong to one file).
  void merge(const ReadReport& other);
  /// One line, e.g. "read 1200 lines: 1195 records, 5 skipped (3 non-finite, 2 unknown-anchor)",
  /// then, when any, "; optional values read as missing: 4 field.rssi, 3 field.rssi_fp in A5.csv".
  std::string summary() const;
};

}  // namespace uwb::io
