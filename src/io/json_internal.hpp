// Private to uwb::io: strict JSON parsing on top of nlohmann-json for the JSON-lines and site
// readers, and the decode source that reads record fields from a parsed object.
//
// nlohmann accepts things a strict reader must not: a repeated key silently keeps the last
// value. `parse_json` therefore parses through a callback that rejects repeated keys and
// nesting deeper than kMaxDepth, counts lines (so site errors name the line of the key), and
// turns nlohmann's exceptions into InputError: NaN/Infinity literals and numbers that overflow
// a double become kind "non-finite" naming the key they follow, everything else "malformed".
// The record readers ask for NaN/Infinity literals to be read as null instead (a device log
// written by Python's json module carries them), so an optional field holding one is missing.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "codec_internal.hpp"

namespace uwb::io::detail {

using nlohmann::json;

inline constexpr int kMaxDepth = 8;

/// Where an object (depth <= 2) started and where each of its keys is.
struct ObjectLines {
  int depth = 0;
  std::size_t line = 0;
  std::map<std::string, std::size_t, std::less<>> key_lines;
};

/// Parses `text` whose first line is `first_line` of `file`. With `multiline`, errors name the
/// line the lexer is on; without, `text` is one record line and every error names first_line
/// (even if the text holds a raw newline). If `objects` is given, appends the objects of
/// depth <= 2 in document order. If `nonfinite_keys` is given, the bare tokens NaN, Infinity,
/// -Infinity (and inf, nan in any case; what Python's json.dumps writes for non-finite floats)
/// are read as null, and the key each followed is appended (decode then reads an optional
/// field as missing and rejects a required one as non-finite); without it they are errors.
json parse_json(std::string_view text, std::string_view file, std::size_t first_line,
                bool multiline, std::vector<ObjectLines>* objects = nullptr,
                std::vector<std::string>* nonfinite_keys = nullptr);

/// True when `text` ends inside a string or before its outermost object or array closes: a
/// line cut short (read_jsonl's "truncated" last line).
bool unclosed_json(std::string_view text);

/// Where a decode source notes what it read as missing: optional fields (null, "", a
/// non-finite token or string) by name, and the keys whose bare non-finite token parse_json
/// turned into null (for the messages of required fields).
struct MissingNotes {
  std::vector<std::string> fields;
  std::vector<std::string> nonfinite_keys;
};

/// `"..."` with JSON escapes.
void append_json_string(std::string& out, std::string_view s);

/// Reads record (or anchor) fields from a JSON object. Errors name `prefix + field` and the
/// line of that key when `key_lines` knows it, else `line`. A null value is an absent optional.
/// With `notes` (the record readers), an optional number given as null, "" or a non-finite
/// string ("nan", "-inf", ...) is absent too and noted in notes->fields; rx payload keys alike.
class JsonSource {
 public:
  JsonSource(const json& obj, std::string_view file, std::size_t line, std::string prefix = {},
             const std::map<std::string, std::size_t, std::less<>>* key_lines = nullptr,
             MissingNotes* notes = nullptr)
      : obj_(obj), file_(file), line_(line), prefix_(std::move(prefix)), key_lines_(key_lines),
        notes_(notes) {}

  [[noreturn]] void fail(std::string_view field, std::string rule, std::string_view kind) const;

  double num(std::string_view f) const { return as_num(f, req(f)); }
  std::optional<double> opt_num(std::string_view f) const {
    const json* v = opt(f);
    if (!v) return std::nullopt;
    if (missing_string(*v)) {
      note(f);
      return std::nullopt;
    }
    return as_num(f, *v);
  }
  std::int64_t integer(std::string_view f) const { return as_int(f, req(f)); }
  std::optional<std::int64_t> opt_integer(std::string_view f) const {
    const json* v = opt(f);
    return v ? std::optional(as_int(f, *v)) : std::nullopt;
  }
  std::string text(std::string_view f) const { return as_str(f, req(f)); }
  std::optional<std::string> opt_text(std::string_view f) const {
    const json* v = opt(f);
    return v ? std::optional(as_str(f, *v)) : std::nullopt;
  }
  std::string id(std::string_view f) const;
  std::optional<std::vector<double>> opt_arr(std::string_view f) const;
  CovUpper cov() const;
  std::string cov_field(int i) const { return "cov[" + std::to_string(i) + "]"; }
  void payload(RxPayload& out) const;

 private:
  const json* opt(std::string_view f) const;
  const json& req(std::string_view f) const;
  /// With notes: "" or a non-finite word ("nan", "-inf", "Infinity", ...) as a JSON string.
  bool missing_string(const json& v) const;
  void note(std::string_view f) const {
    if (notes_) notes_->fields.emplace_back(prefix_ + std::string(f));
  }
  double as_num(std::string_view f, const json& v) const;
  std::int64_t as_int(std::string_view f, const json& v) const;
  std::string as_str(std::string_view f, const json& v) const;

  const json& obj_;
  std::string_view file_;
  std::size_t line_;
  std::string prefix_;
  const std::map<std::string, std::size_t, std::less<>>* key_lines_;
  MissingNotes* notes_;
};

}  // namespace uwb::io::detail
