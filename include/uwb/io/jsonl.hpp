/// @file jsonl.hpp
/// JSON-lines codec for the shared records (DESIGN.md): one object per line, always `type` and
/// `t`. Unknown fields are errors, except on `rx` records, where extra numeric fields are the
/// protocol's payload. Blank lines and lines starting with `#` are ignored.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io {

/// Parses one line; throws InputError naming `file`, `line_no` and the field. An optional number
/// given as null, "", a non-finite string ("nan", "-inf", "Infinity", any case) or a bare NaN /
/// Infinity / -Infinity token (not JSON, but what Python's json.dumps writes) is read as absent;
/// its field name is appended to `missing_optional` when given. For a required field each is an
/// error (docs/formats.md, "Optional values that are not numbers").
Record parse_jsonl_line(std::string_view text, std::string_view file, std::size_t line_no,
                        std::vector<std::string>* missing_optional = nullptr);

/// Parses a whole stream. An input with no record at all is an InputError (line 0). Optional
/// values read as missing are counted in ReadReport::missing_optional; a last line without its
/// newline whose object is not closed is skipped and counted as kind "truncated" (strict too).
std::vector<Record> read_jsonl(std::istream& in, std::string_view file,
                               const ReadOptions& opts = {}, ReadReport* report = nullptr);

/// Opens and reads `path` (a missing or unreadable file is an InputError).
std::vector<Record> read_jsonl(const std::filesystem::path& path, const ReadOptions& opts = {},
                               ReadReport* report = nullptr);

/// One record as a JSON object on one line (no trailing newline). Doubles round-trip exactly.
std::string to_jsonl(const Record& r);

/// Writes `to_jsonl(r)` and a newline.
void write_jsonl(std::ostream& out, const Record& r);

}  // namespace uwb::io
