// Internal to uwb::io: a line-oriented CSV source with a header row, for the dataset readers
// (Hanyang, MILUV). Columns are resolved by name; every cell a reader uses is parsed strictly
// (the whole cell must be a finite number or an integer id), and each error is an InputError
// naming the file, the 1-based line and the column. Lenient reads skip and count (ReadReport).
// Cells may be double-quoted (RFC 4180: a quoted cell may hold commas, "" is a literal quote),
// as MILUV's `pair` column "(11, 2)" is.
//
// Real devices' oddities (issue 22): an optional cell (opt_number) that is empty or non-finite
// (`nan`, `-nan`, `inf`, `-inf`, `infinity`, a number beyond a double) is read as missing and
// counted per file and column once its row is kept; text that is no number at all is still an
// error. CRLF line ends are read as LF. A last line without its newline that fails to read
// (the recorder stopped mid-row) is skipped and counted as "truncated", in strict mode too.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/io/error.hpp"

namespace uwb::io::detail {

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// Splits on `sep`, trimming each cell.
inline std::vector<std::string_view> split(std::string_view line, char sep = ',') {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = line.find(sep, start);
    cells.push_back(trim(line.substr(start, at == std::string_view::npos ? at : at - start)));
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  return cells;
}

/// Splits a CSV line on commas outside double quotes; cells are trimmed (unquoted ones) and
/// unquoted. False for an unterminated quote.
inline bool split_quoted(std::string_view line, std::vector<std::string>& cells) {
  cells.clear();
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c != '"') cur += c;
      else if (i + 1 < line.size() && line[i + 1] == '"') cur += line[++i];
      else quoted = false;
    } else if (c == '"') {
      quoted = was_quoted = true;
    } else if (c == ',') {
      cells.emplace_back(was_quoted ? std::string_view(cur) : trim(cur));
      cur.clear();
      was_quoted = false;
    } else {
      cur += c;
    }
  }
  cells.emplace_back(was_quoted ? std::string_view(cur) : trim(cur));
  return !quoted;
}

/// The first 40 characters of `s` with control characters escaped, for messages.
inline std::string printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) {
    if (static_cast<unsigned char>(c) < 0x20) {
      out += "\\x";
      out += std::to_string(int(c));
    } else {
      out += c;
    }
  }
  if (s.size() > 40) out += "...";
  return out;
}

class CsvTable {
 public:
  CsvTable(const std::filesystem::path& path, const ReadOptions& opts, ReadReport* report)
      : name_(path.string()), in_(path, std::ios::binary), opts_(opts), report_(report) {
    if (!in_) throw InputError(name_, 0, "", "cannot open file").with_kind("io");
  }

  const std::string& name() const { return name_; }
  std::size_t line_no() const { return line_no_; }

  /// Reads the header row; false when the file is empty.
  bool read_header() {
    if (!next_raw()) return false;
    if (!split_quoted(line_, cells_))
      throw InputError(name_, line_no_, "", "unterminated quote in the header");
    for (std::size_t i = 0; i < cells_.size(); ++i) columns_[cells_[i]] = i;
    header_cells_ = cells_.size();
    return true;
  }

  std::size_t column(const std::string& name) const {
    const auto it = columns_.find(name);
    if (it == columns_.end())
      throw InputError(name_, 1, name, "missing column").with_kind("missing-field");
    return it->second;
  }

  /// Next non-empty data row, split into cells; false at end of file. A row with an
  /// unterminated quote is an error (counted and skipped when lenient).
  bool next_row() {
    pending_missing_.clear();
    while (next_raw()) {
      if (trim(line_).empty()) continue;
      if (split_quoted(line_, cells_)) return true;
      fail(InputError(name_, line_no_, "", "unterminated quote"));
    }
    return false;
  }
  const std::vector<std::string>& cells() const { return cells_; }
  /// The cell, or an empty view when the row is shorter.
  std::string_view cell(std::size_t col) const {
    return col < cells_.size() ? std::string_view(cells_[col]) : std::string_view{};
  }
  /// The cell of column `col` (named `name`); a missing cell is an error.
  std::string_view cell(std::size_t col, const std::string& name) const {
    if (col >= cells_.size())
      throw InputError(name_, line_no_, name,
                       "missing cell (row has " + std::to_string(cells_.size()) + " cells)")
          .with_kind("missing-field");
    return cells_[col];
  }

  /// The cell as a finite double.
  double number(std::size_t col, const std::string& name) const {
    const std::string_view s = cell(col, name);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc{} || ptr != s.data() + s.size())
      throw InputError(name_, line_no_, name, "must be a number (got '" + printable(s) + "')");
    if (!std::isfinite(v))
      throw InputError(name_, line_no_, name, "must be finite").with_kind("non-finite");
    return v;
  }

  /// An optional cell: empty or non-finite (nan, inf, -inf, beyond a double) is missing, counted
  /// for (file, column) when the row is kept; a cell the row does not have, or text that is no
  /// number, is an error (it is a corrupt row, not a missing reading).
  std::optional<double> opt_number(std::size_t col, const std::string& name) {
    const std::string_view s = cell(col, name);
    if (s.empty()) {
      pending_missing_.push_back(name);
      return std::nullopt;
    }
    double v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if ((ec != std::errc{} && ec != std::errc::result_out_of_range) || ptr != s.data() + s.size())
      throw InputError(name_, line_no_, name, "must be a number (got '" + printable(s) + "')");
    if (ec == std::errc::result_out_of_range || !std::isfinite(v)) {
      pending_missing_.push_back(name);
      return std::nullopt;
    }
    return v;
  }

  /// The cell as a non-negative integer id.
  int id(std::size_t col, const std::string& name) const {
    const std::string_view s = cell(col, name);
    int v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc{} || ptr != s.data() + s.size() || v < 0)
      throw InputError(name_, line_no_, name,
                       "must be a non-negative integer id (got '" + printable(s) + "')")
          .with_kind("bad-value");
    return v;
  }

  /// Strict mode rethrows; lenient mode counts the skip. A last line without its newline is
  /// taken for a row the recorder cut short when it has fewer cells than the header or its last
  /// cell is the one that failed: skipped and counted as "truncated" in both modes.
  void fail(const InputError& e) const {
    if (unterminated_ && truncated_row(e)) {
      if (report_)
        report_->add_skip(InputError(name_, line_no_, e.field(),
                                     "last row cut short (no final newline): " + e.rule())
                              .with_kind("truncated"));
      return;
    }
    if (!opts_.lenient) throw e;
    if (report_) report_->add_skip(e);
  }
  /// The current row is kept: count it and its optional cells read as missing.
  void kept() {
    if (report_) {
      ++report_->records;
      report_->record_lines.push_back(line_no_);
      for (const std::string& f : pending_missing_) report_->add_missing(name_, f);
    }
    pending_missing_.clear();
  }

 private:
  bool truncated_row(const InputError& e) const {
    if (e.line() != line_no_) return false;
    if (cells_.size() < header_cells_) return true;
    const auto last = std::find_if(columns_.begin(), columns_.end(), [&](const auto& c) {
      return c.second + 1 == cells_.size();
    });
    return last != columns_.end() && last->first == e.field();
  }

  bool next_raw() {
    if (!std::getline(in_, line_)) return false;
    // getline stops at end of file without a newline only on the last line: eof is set then.
    unterminated_ = in_.eof();
    ++line_no_;
    if (report_) ++report_->lines;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    return true;
  }

  std::string name_;
  std::ifstream in_;
  ReadOptions opts_;
  ReadReport* report_;
  std::string line_;
  std::size_t line_no_ = 0;
  std::map<std::string, std::size_t> columns_;
  std::size_t header_cells_ = 0;
  std::vector<std::string> cells_;
  bool unterminated_ = false;                  ///< the current line had no newline
  std::vector<std::string> pending_missing_;   ///< optional cells of this row read as missing
};

}  // namespace uwb::io::detail
