// JSON-lines codec (jsonl.hpp): each line is parsed strictly (json_internal.hpp), its `type`
// picks the record, unknown keys are rejected before any field is read (rx keeps extra
// numeric keys as payload), and the shared decoder (codec_internal.hpp) applies the value
// rules. An optional number given as null, "", a non-finite string or a bare NaN / Infinity
// token is read as missing and counted (ReadReport::missing_optional); a last line cut short
// is skipped as "truncated". The writer emits the fields in their documented order with shortest round-trip
// doubles, so write -> read gives back the same bits.
#include "uwb/io/jsonl.hpp"

#include <fstream>
#include <istream>
#include <ostream>
#include <stdexcept>

#include "json_internal.hpp"

namespace uwb::io {
namespace {

using detail::fail;
using detail::json;

struct JsonSink {
  std::string& out;
  void key(std::string_view n) {
    out += ',';
    detail::append_json_string(out, n);
    out += ':';
  }
  static void finite(std::string_view n, double v) {
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(n) + ": cannot write a non-finite number");
  }
  void num(std::string_view n, double v) {
    finite(n, v);
    key(n);
    detail::append_num(out, v);
  }
  void opt_num(std::string_view n, const std::optional<double>& v) {
    if (v) num(n, *v);
  }
  void integer(std::string_view n, std::int64_t v) {
    key(n);
    detail::append_int(out, v);
  }
  void opt_integer(std::string_view n, const std::optional<std::int64_t>& v) {
    if (v) integer(n, *v);
  }
  void str(std::string_view n, std::string_view v) {
    key(n);
    detail::append_json_string(out, v);
  }
  void arr(std::string_view n, std::span<const double> v, bool required) {
    if (!required && v.empty()) return;
    for (double x : v) finite(n, x);
    key(n);
    out += '[';
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) out += ',';
      detail::append_num(out, v[i]);
    }
    out += ']';
  }
  void cov(const CovUpper& c) { arr("cov", std::span<const double>(c.data(), 6), true); }
  void payload(const RxPayload& p) {
    for (const auto& [k, v] : p) {
      if (k == "type" || detail::is_field(detail::kRxIndex, k, false))
        throw std::invalid_argument("rx payload key \"" + k + "\" is a field name");
      num(k, v);
    }
  }
};

}  // namespace

namespace {

Record parse_line(std::string_view text, std::string_view file, std::size_t line_no,
                  detail::MissingNotes& notes) {
  const json j = detail::parse_json(text, file, line_no, false, nullptr, &notes.nonfinite_keys);
  if (!j.is_object()) fail(file, line_no, "", "a record must be a JSON object", "wrong-type");
  const auto t = j.find("type");
  if (t == j.end()) fail(file, line_no, "type", std::string(detail::kMissing), "missing-field");
  if (!t->is_string()) fail(file, line_no, "type", "must be a string", "wrong-type");
  const std::string& type = t->get_ref<const std::string&>();
  const int idx = detail::type_index(type);
  if (idx < 0)
    fail(file, line_no, "type",
         "unknown record type " + detail::quote_msg(type) + " (expected one of " +
             detail::type_list() + ")", "unknown-type");
  const auto index = static_cast<std::size_t>(idx);
  if (index != detail::kRxIndex)
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "type" && !detail::is_field(index, it.key(), false))
        fail(file, line_no, it.key(), "unknown field for type " + detail::quote_msg(type),
             "unknown-field");
  detail::JsonSource src(j, file, line_no, {}, nullptr, &notes);
  return detail::decode(index, src);
}

}  // namespace

Record parse_jsonl_line(std::string_view text, std::string_view file, std::size_t line_no,
                        std::vector<std::string>* missing_optional) {
  detail::MissingNotes notes;
  Record r = parse_line(text, file, line_no, notes);
  if (missing_optional)
    missing_optional->insert(missing_optional->end(), notes.fields.begin(), notes.fields.end());
  return r;
}

std::vector<Record> read_jsonl(std::istream& in, std::string_view file, const ReadOptions& opts,
                               ReadReport* report) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = {};
  std::vector<Record> out;
  std::string line;
  std::size_t content_lines = 0;
  const std::string file_name(file);
  while (std::getline(in, line)) {
    ++rep.lines;
    // getline sets eof only when the last line has no newline: a logger stopped mid-write.
    const bool unterminated = in.eof();
    std::string_view s = line;
    while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    if (s.empty() || s.front() == '#') continue;
    ++content_lines;
    try {
      detail::MissingNotes notes;
      out.push_back(parse_line(s, file, rep.lines, notes));
      ++rep.records;
      rep.record_lines.push_back(rep.lines);
      for (const std::string& f : notes.fields) rep.add_missing(file_name, f);
    } catch (const InputError& e) {
      if (unterminated && detail::unclosed_json(s)) {  // cut short: skipped in both modes
        rep.add_skip(InputError(file_name, rep.lines, "",
                                "last line cut short (no final newline, the object not closed)")
                         .with_kind("truncated"));
        continue;
      }
      if (!opts.lenient) throw;
      rep.add_skip(e);
    }
  }
  if (out.empty())
    fail(file, 0, "",
         content_lines ? "no valid record (" + std::to_string(rep.skipped) + " lines skipped)"
                       : std::string("empty file (no records)"),
         "empty");
  return out;
}

std::vector<Record> read_jsonl(const std::filesystem::path& path, const ReadOptions& opts,
                               ReadReport* report) {
  std::ifstream in(path);
  if (!in) fail(path.string(), 0, "", "cannot open file", "io");
  return read_jsonl(in, path.string(), opts, report);
}

std::string to_jsonl(const Record& r) {
  std::string out = "{\"type\":\"";
  out += record_type(r);
  out += '"';
  JsonSink sink{out};
  detail::encode(r, sink);
  out += '}';
  return out;
}

void write_jsonl(std::ostream& out, const Record& r) { out << to_jsonl(r) << '\n'; }

}  // namespace uwb::io
