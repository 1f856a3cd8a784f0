// CSV codec (csv.hpp). The header row maps columns to fields (any order; required columns
// must be there, unknown ones are errors, except on rx where they are payload); each row is
// split quote-aware, must have exactly as many cells as the header, and goes through the same
// decoder as JSON lines (codec_internal.hpp), so both formats accept the same records.
// Numbers are parsed with std::from_chars (whole cell, locale-free) and written with
// std::to_chars (shortest round-trip). A non-finite value in an optional number is read as
// missing and counted (ReadReport::missing_optional); a last row cut short is skipped as
// "truncated", in strict mode too.
#include "uwb/io/csv.hpp"

#include <fstream>
#include <istream>
#include <ostream>
#include <stdexcept>

#include "codec_internal.hpp"

namespace uwb::io {
namespace {

using detail::fail;
using detail::quote_msg;

bool is_space(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (is_space(s.back()) || s.back() == '\r')) s.remove_suffix(1);
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  return s;
}

// Splits a line into cells. A cell is either unquoted (trimmed, no '"') or quoted, with ""
// for a quote inside. Returns the rule broken, or an empty string.
std::string split_cells(std::string_view line, std::vector<std::string>& cells) {
  cells.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (true) {
    while (i < n && is_space(line[i])) ++i;
    std::string cell;
    if (i < n && line[i] == '"') {
      bool closed = false;
      for (++i; i < n; ++i) {
        if (line[i] != '"') {
          cell += line[i];
        } else if (i + 1 < n && line[i + 1] == '"') {
          cell += '"';
          ++i;
        } else {
          closed = true;
          ++i;
          break;
        }
      }
      if (!closed) return "unterminated quoted cell " + std::to_string(cells.size() + 1);
      while (i < n && is_space(line[i])) ++i;
      if (i < n && line[i] != ',')
        return "text after the closing quote of cell " + std::to_string(cells.size() + 1);
    } else {
      const std::size_t j = std::min(line.find(',', i), n);
      cell = trim(line.substr(i, j - i));
      if (cell.find('"') != std::string::npos)
        return "stray quote in unquoted cell " + std::to_string(cells.size() + 1);
      i = j;
    }
    cells.push_back(std::move(cell));
    if (i >= n) return {};
    ++i;  // the comma
  }
}

bool needs_quotes(std::string_view s) {
  return s.find_first_of(",\"\r\n") != std::string_view::npos ||
         (!s.empty() && (is_space(s.front()) || is_space(s.back())));
}

void write_row(std::ostream& out, const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) line += ',';
    if (!needs_quotes(cells[i])) {
      line += cells[i];
      continue;
    }
    line += '"';
    for (char c : cells[i]) line += c == '"' ? std::string("\"\"") : std::string(1, c);
    line += '"';
  }
  out << line << '\n';
}

enum class NumParse { kOk, kSyntax, kRange };
NumParse parse_double(std::string_view s, double& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) return NumParse::kRange;
  if (ec != std::errc() || p != s.data() + s.size()) return NumParse::kSyntax;
  return NumParse::kOk;
}

struct Header {
  std::vector<std::string> names;
  std::map<std::string, std::size_t, std::less<>> index;
  std::vector<std::size_t> payload;  // rx payload columns
  std::optional<std::size_t> type_col;
};

Header parse_header(std::string_view line, std::string_view file, std::size_t line_no,
                    std::size_t type) {
  Header h;
  if (const std::string rule = split_cells(line, h.names); !rule.empty())
    fail(file, line_no, "", "header: " + rule, "malformed");
  for (std::size_t i = 0; i < h.names.size(); ++i) {
    const std::string& name = h.names[i];
    if (const std::string rule = detail::name_rule(name); !rule.empty())
      fail(file, line_no, "", "header column " + std::to_string(i + 1) + ": name " + rule,
           "malformed");
    if (!h.index.emplace(name, i).second)
      fail(file, line_no, name, "column appears more than once", "duplicate-field");
    if (name == "type") {
      h.type_col = i;
    } else if (!detail::is_field(type, name, true)) {
      if (type != detail::kRxIndex)
        fail(file, line_no, name,
             "unknown column for type " + quote_msg(kRecordTypes[type]), "unknown-field");
      h.payload.push_back(i);
    }
  }
  for (const auto& f : detail::fields(type, true))
    if (f.required && !h.index.contains(f.name))
      fail(file, line_no, f.name, "required column is missing", "missing-field");
  return h;
}

// Decode source over one row (codec_internal.hpp). An empty cell is an absent field. A
// non-finite number (nan, inf, -inf, beyond a double) in an optional numeric field or an rx
// payload column is absent too, and its name is appended to `missing`.
class CsvSource {
 public:
  CsvSource(const Header& h, const std::vector<std::string>& cells, std::string_view file,
            std::size_t line, std::vector<std::string>* missing = nullptr)
      : h_(h), cells_(cells), file_(file), line_(line), missing_(missing) {}

  [[noreturn]] void fail(std::string_view field, std::string rule, std::string_view kind) const {
    detail::fail(file_, line_, field, std::move(rule), kind);
  }
  double num(std::string_view f) const { return as_num(f, req(f)); }
  std::optional<double> opt_num(std::string_view f) const {
    const auto c = cell(f);
    return c ? opt_value(f, *c) : std::nullopt;
  }
  std::int64_t integer(std::string_view f) const { return as_int(f, req(f)); }
  std::optional<std::int64_t> opt_integer(std::string_view f) const {
    const auto c = cell(f);
    return c ? std::optional(as_int(f, *c)) : std::nullopt;
  }
  std::string text(std::string_view f) const { return std::string(req(f)); }
  std::string id(std::string_view f) const {
    std::string s = text(f);
    if (const std::string rule = detail::name_rule(s); !rule.empty()) fail(f, rule, "bad-value");
    return s;
  }
  std::optional<std::vector<double>> opt_arr(std::string_view f) const {
    const auto c = cell(f);
    if (!c) return std::nullopt;
    std::vector<double> out;
    for (std::size_t i = 0; i < c->size();) {
      if (is_space((*c)[i])) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < c->size() && !is_space((*c)[j])) ++j;
      out.push_back(as_num(std::string(f) + "[" + std::to_string(out.size()) + "]",
                           c->substr(i, j - i)));
      i = j;
    }
    return out;
  }
  CovUpper cov() const {
    CovUpper c;
    for (int i = 0; i < 6; ++i) c(i) = num(cov_field(i));
    return c;
  }
  std::string cov_field(int i) const { return std::string(detail::kCovColumns[static_cast<std::size_t>(i)]); }
  void payload(RxPayload& out) const {
    for (std::size_t col : h_.payload)
      if (!cells_[col].empty())
        if (const auto v = opt_value(h_.names[col], cells_[col])) out.emplace(h_.names[col], *v);
  }

 private:
  std::optional<std::string_view> cell(std::string_view f) const {
    const auto it = h_.index.find(f);
    if (it == h_.index.end() || cells_[it->second].empty()) return std::nullopt;
    return std::string_view(cells_[it->second]);
  }
  std::string_view req(std::string_view f) const {
    const auto c = cell(f);
    if (!c) fail(f, std::string(detail::kMissing) + " (empty cell)", "missing-field");
    return *c;
  }
  double as_num(std::string_view f, std::string_view s) const {
    double v = 0;
    switch (parse_double(s, v)) {
      case NumParse::kRange:
        fail(f, "must be finite (got " + quote_msg(s) + ", beyond the range of a double)",
             "non-finite");
      case NumParse::kSyntax: fail(f, "must be a number (got " + quote_msg(s) + ")", "wrong-type");
      case NumParse::kOk: break;
    }
    if (!std::isfinite(v)) fail(f, "must be finite (got " + quote_msg(s) + ")", "non-finite");
    return v;
  }
  // An optional number: non-finite is missing (noted), not a number is an error.
  std::optional<double> opt_value(std::string_view f, std::string_view s) const {
    double v = 0;
    const NumParse p = parse_double(s, v);
    if (p == NumParse::kSyntax) fail(f, "must be a number (got " + quote_msg(s) + ")", "wrong-type");
    if (p == NumParse::kRange || !std::isfinite(v)) {
      if (missing_) missing_->emplace_back(f);
      return std::nullopt;
    }
    return v;
  }
  std::int64_t as_int(std::string_view f, std::string_view s) const {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc() && p == s.data() + s.size()) return v;
    if (ec == std::errc::result_out_of_range)
      fail(f, "must fit a 64-bit signed integer (got " + quote_msg(s) + ")", "out-of-range");
    fail(f, "must be an integer (got " + quote_msg(s) + ")", "wrong-type");
  }

  const Header& h_;
  const std::vector<std::string>& cells_;
  std::string_view file_;
  std::size_t line_;
  std::vector<std::string>* missing_;
};

// Row writer: one cell per column in header order; absent optionals are empty cells.
struct CsvRowSink {
  const std::vector<std::string>& keys;
  std::vector<std::string> cells;
  static void finite(std::string_view n, double v) {
    if (!std::isfinite(v))
      throw std::invalid_argument(std::string(n) + ": cannot write a non-finite number");
  }
  void num(std::string_view n, double v) {
    finite(n, v);
    cells.push_back(detail::fmt_num(v));
  }
  void opt_num(std::string_view n, const std::optional<double>& v) {
    if (v) num(n, *v);
    else cells.emplace_back();
  }
  void integer(std::string_view, std::int64_t v) {
    cells.emplace_back();
    detail::append_int(cells.back(), v);
  }
  void opt_integer(std::string_view n, const std::optional<std::int64_t>& v) {
    if (v) integer(n, *v);
    else cells.emplace_back();
  }
  void str(std::string_view, std::string_view v) { cells.emplace_back(v); }
  void arr(std::string_view n, std::span<const double> v, bool) {
    std::string c;
    for (double x : v) {
      finite(n, x);
      if (!c.empty()) c += ' ';
      detail::append_num(c, x);
    }
    cells.push_back(std::move(c));
  }
  void cov(const CovUpper& c) {
    for (int i = 0; i < 6; ++i) num(detail::kCovColumns[static_cast<std::size_t>(i)], c(i));
  }
  void payload(const RxPayload& p) {
    std::size_t used = 0;
    for (const auto& k : keys) {
      const auto it = p.find(k);
      if (it == p.end()) {
        cells.emplace_back();
      } else {
        num(k, it->second);
        ++used;
      }
    }
    if (used != p.size())
      throw std::invalid_argument("CsvWriter: rx payload has a key that is not a column of this file");
  }
};

std::string type_from_file_name(std::string_view file) {
  const std::string stem = std::filesystem::path(file).stem().string();
  const auto dot = stem.rfind('.');
  return dot == std::string::npos ? stem : stem.substr(dot + 1);
}

}  // namespace

std::vector<Record> read_csv(std::istream& in, std::string_view file, std::string_view type,
                             const ReadOptions& opts, ReadReport* report) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = {};
  const std::string type_name = type.empty() ? type_from_file_name(file) : std::string(type);
  const int idx = detail::type_index(type_name);
  if (idx < 0)
    fail(file, 0, "",
         "unknown record type " + quote_msg(type_name) +
             (type.empty() ? " (taken from the file name; expected <name>.<type>.csv with type one of "
                           : " (expected one of ") + detail::type_list() + ")",
         "unknown-type");
  const auto index = static_cast<std::size_t>(idx);
  std::optional<Header> header;
  std::vector<Record> out;
  std::vector<std::string> cells, missing;
  std::string line;
  const std::string file_name(file);
  while (std::getline(in, line)) {
    ++rep.lines;
    // getline sets eof only when the last line has no newline: a recorder stopped mid-row.
    const bool unterminated = in.eof();
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files
    if (rep.lines == 1 && line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // UTF-8 BOM
    if (trim(line).empty()) continue;
    if (!header) {  // header errors are fatal even when lenient: no row could be read
      header = parse_header(line, file, rep.lines, index);
      continue;
    }
    cells.clear();
    try {
      if (const std::string rule = split_cells(line, cells); !rule.empty())
        fail(file, rep.lines, "", rule, "malformed");
      if (cells.size() != header->names.size())
        fail(file, rep.lines, "", "expected " + std::to_string(header->names.size()) +
                                      " cells, got " + std::to_string(cells.size()),
             "malformed");
      if (header->type_col && cells[*header->type_col] != type_name)
        fail(file, rep.lines, "type",
             "must be " + quote_msg(type_name) + " in this file (got " + quote_msg(cells[*header->type_col]) + ")",
             "unknown-type");
      missing.clear();
      CsvSource src(*header, cells, file, rep.lines, &missing);
      out.push_back(detail::decode(index, src));
      ++rep.records;
      rep.record_lines.push_back(rep.lines);
      for (const std::string& f : missing) rep.add_missing(file_name, f);
    } catch (const InputError& e) {
      // Cut short: fewer cells than the header, or its last cell is the one that failed.
      if (unterminated && (cells.size() < header->names.size() ||
                           (!e.field().empty() && e.field() == header->names.back()))) {
        rep.add_skip(InputError(file_name, rep.lines, e.field(),
                                "last row cut short (no final newline): " + e.rule())
                         .with_kind("truncated"));
        continue;
      }
      if (!opts.lenient) throw;
      rep.add_skip(e);
    }
  }
  if (!header) fail(file, 0, "", "empty file (no header row)", "empty");
  if (out.empty())
    fail(file, 0, "",
         rep.skipped ? "no valid record (" + std::to_string(rep.skipped) + " rows skipped)"
                     : std::string("no records after the header"),
         "empty");
  return out;
}

std::vector<Record> read_csv(const std::filesystem::path& path, std::string_view type,
                             const ReadOptions& opts, ReadReport* report) {
  std::ifstream in(path);
  if (!in) fail(path.string(), 0, "", "cannot open file", "io");
  return read_csv(in, path.string(), type, opts, report);
}

CsvWriter::CsvWriter(std::ostream& out, std::string_view type) : out_(out), type_(type) {
  if (detail::type_index(type) < 0)
    throw std::invalid_argument("CsvWriter: unknown record type \"" + type_ + "\"");
}

CsvWriter::CsvWriter(std::ostream& out, std::string_view type,
                     std::vector<std::string> payload_keys)
    : CsvWriter(out, type) {
  for (const auto& k : payload_keys)
    if (k == "type" || detail::is_field(detail::kRxIndex, k, true) || !detail::name_rule(k).empty())
      throw std::invalid_argument("CsvWriter: \"" + k + "\" cannot be an rx payload column");
  payload_keys_ = std::move(payload_keys);
  payload_fixed_ = true;
}

void CsvWriter::write(const Record& r) {
  if (record_type(r) != type_)
    throw std::invalid_argument("CsvWriter(" + type_ + "): got a " + std::string(record_type(r)) +
                                " record");
  if (!header_written_) {
    if (const auto* rx = std::get_if<RxRecord>(&r); rx && !payload_fixed_)
      for (const auto& kv : rx->payload) payload_keys_.push_back(kv.first);
    std::vector<std::string> head;
    for (const auto& f : detail::fields(r.index(), true)) head.push_back(f.name);
    head.insert(head.end(), payload_keys_.begin(), payload_keys_.end());
    write_row(out_, head);
    header_written_ = true;
  }
  CsvRowSink sink{payload_keys_, {}};
  detail::encode(r, sink);
  write_row(out_, sink.cells);
}

}  // namespace uwb::io
