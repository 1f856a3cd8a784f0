/// @file error.hpp
/// Bad external input (STYLE.md habit 5, second channel): one exception type whose message
/// names the file, the line, the field and the rule broken, e.g.
/// `walk.jsonl:12: range_m: must be >= 0 (got -0.3)`.
#pragma once

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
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
  /// "unknown-type", "unknown-anchor", "duplicate-id", "empty", "io" (docs/formats.md).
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
/// the line and counts it in a ReadReport. Nothing is skipped silently.
struct ReadOptions {
  bool lenient = false;
};

/// What a read did: lines seen, records kept, lines skipped by kind, the first few errors.
/// A reader resets the report it is given, so it describes that one read.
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

  void add_skip(const InputError& e);
  /// One line, e.g. "read 1200 lines: 1195 records, 5 skipped (3 non-finite, 2 unknown-anchor)".
  std::string summary() const;
};

}  // namespace uwb::io
