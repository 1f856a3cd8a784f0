/// @file csv.hpp
/// CSV codec for the shared records: one file per record type, a header row of the field
/// names, the same fields as JSON lines. Array fields (cir `re`/`im`/`mag`, imu vectors) are one
/// cell of space-separated numbers; rx payload fields are extra columns; an empty cell is an
/// absent optional field. See docs/formats.md.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io {

/// Reads a CSV of records of type `type` ("range", ...). An empty `type` takes it from the file
/// name's stem (`range.csv`, `walk.range.csv`). Header errors name line 1 and the column.
std::vector<Record> read_csv(std::istream& in, std::string_view file, std::string_view type,
                             const ReadOptions& opts = {}, ReadReport* report = nullptr);
std::vector<Record> read_csv(const std::filesystem::path& path, std::string_view type = {},
                             const ReadOptions& opts = {}, ReadReport* report = nullptr);

/// Writes records of one type; the header is written before the first row.
class CsvWriter {
 public:
  /// Throws std::invalid_argument for an unknown `type`.
  CsvWriter(std::ostream& out, std::string_view type);
  /// For `rx`: fixes the payload columns up front (e.g. the union over all records).
  CsvWriter(std::ostream& out, std::string_view type, std::vector<std::string> payload_keys);
  /// Throws std::invalid_argument if `r` is not of this writer's type or holds a non-finite
  /// number. For `rx`, the payload keys of the first record fix the extra columns unless the
  /// constructor did; a later record may lack some (empty cells) but must not add new ones.
  void write(const Record& r);

 private:
  std::ostream& out_;
  std::string type_;
  bool header_written_ = false;
  std::vector<std::string> payload_keys_;
  bool payload_fixed_ = false;
};

}  // namespace uwb::io
