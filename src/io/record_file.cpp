// A record file by its extension (record_file.hpp).
#include "uwb/io/record_file.hpp"

#include <fstream>
#include <set>
#include <string>

#include "uwb/io/csv.hpp"
#include "uwb/io/jsonl.hpp"

namespace uwb::io {
namespace {

enum class Format { kJsonl, kCsv, kUnknown };

Format format_of(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".csv") return Format::kCsv;
  if (ext == ".jsonl" || ext == ".json" || ext == ".ndjson") return Format::kJsonl;
  return Format::kUnknown;
}

InputError unknown_extension(const std::filesystem::path& path) {
  return InputError(path.string(), 0, "", "unknown extension: expected .jsonl or .csv").with_kind("io");
}

}  // namespace

std::vector<Record> read_records(const std::filesystem::path& path, const ReadOptions& opts,
                                 ReadReport* report) {
  switch (format_of(path)) {
    case Format::kCsv: return read_csv(path, {}, opts, report);
    case Format::kJsonl: return read_jsonl(path, opts, report);
    case Format::kUnknown: break;
  }
  throw unknown_extension(path);
}

void write_records(const std::filesystem::path& path, std::span<const Record> records) {
  const Format f = format_of(path);
  if (f == Format::kUnknown) throw unknown_extension(path);
  std::ofstream out(path);
  if (!out) throw InputError(path.string(), 0, "", "cannot open for writing").with_kind("io");
  if (f == Format::kJsonl) {
    for (const Record& r : records) write_jsonl(out, r);
  } else if (!records.empty()) {
    const std::string_view type = record_type(records.front());
    std::set<std::string> keys;
    for (const Record& r : records) {
      if (record_type(r) != type)
        throw std::invalid_argument(path.string() + ": a csv file holds one record type (" + std::string(type) +
                                    "), got " + std::string(record_type(r)));
      if (const auto* rx = std::get_if<RxRecord>(&r))
        for (const auto& kv : rx->payload) keys.insert(kv.first);
    }
    CsvWriter w(out, type, std::vector<std::string>(keys.begin(), keys.end()));
    for (const Record& r : records) w.write(r);
  }
  out.flush();
  if (!out) throw InputError(path.string(), 0, "", "write failed").with_kind("io");
}

}  // namespace uwb::io
