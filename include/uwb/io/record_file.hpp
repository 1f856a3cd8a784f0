/// @file record_file.hpp
/// One record file by its extension, as every face reads and writes them: `.jsonl` (also
/// `.json`, `.ndjson`) holds records of any types in one file (jsonl.hpp); `.csv` holds records
/// of one type (csv.hpp; the type from the file name's stem, `range.csv`, `walk.range.csv`, or
/// from the records written).
#pragma once

#include <filesystem>
#include <span>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io {

/// Reads `path` by its extension. An unknown extension is an InputError (line 0, kind "io")
/// naming the extensions it knows; other errors as read_jsonl / read_csv.
std::vector<Record> read_records(const std::filesystem::path& path, const ReadOptions& opts = {},
                                 ReadReport* report = nullptr);

/// Writes `records` to `path` by its extension (created or truncated). A `.csv` takes records of
/// one type only (std::invalid_argument naming the second type otherwise; rx payload columns are
/// the union over the records, in key order). InputError (kind "io") when the file cannot be
/// opened or written, or the extension is unknown.
void write_records(const std::filesystem::path& path, std::span<const Record> records);

}  // namespace uwb::io
