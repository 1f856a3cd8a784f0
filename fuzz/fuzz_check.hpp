// Shared by the io fuzz targets: what counts as a bug. An InputError is the expected answer to
// bad input; a crash, any other exception, or a record that does not survive
// write -> read unchanged is a bug, reported here by printing the evidence and aborting so
// that libFuzzer (or the corpus replay test) stops on it.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <string_view>

#include "record_equal.hpp"
#include "uwb/io/csv.hpp"
#include "uwb/io/jsonl.hpp"

namespace uwb::fuzz {

[[noreturn]] inline void bug(std::string_view what, std::string_view detail) {
  std::fprintf(stderr, "BUG: %.*s\n%.*s\n", static_cast<int>(what.size()), what.data(),
               static_cast<int>(detail.size()), detail.data());
  std::abort();
}

/// A record that a reader accepted must re-serialise (JSON lines and CSV) and re-parse to
/// exactly itself, and its JSON text must be a fixed point.
inline void check_round_trip(const Record& r) {
  const std::string line = io::to_jsonl(r);  // a throw here escapes: also a bug
  Record back;
  try {
    back = io::parse_jsonl_line(line, "rewritten.jsonl", 1);
  } catch (const io::InputError& e) {
    bug("JSON lines reader rejects what the writer wrote", line + "\n" + e.what());
  }
  if (!testing::same(r, back) || io::to_jsonl(back) != line)
    bug("JSON lines round trip changed the record", line + "\n" + io::to_jsonl(back));
}

/// Writes records of one type as CSV (payload columns = union of the keys) and reads them back.
inline void check_csv_round_trip(const std::vector<Record>& recs) {
  if (recs.empty()) return;
  const std::string type(record_type(recs.front()));
  std::set<std::string> keys;
  for (const Record& r : recs)
    if (const auto* rx = std::get_if<RxRecord>(&r))
      for (const auto& kv : rx->payload) keys.insert(kv.first);
  std::stringstream out;
  io::CsvWriter w(out, type, std::vector<std::string>(keys.begin(), keys.end()));
  for (const Record& r : recs) w.write(r);
  const std::string text = out.str();
  std::vector<Record> back;
  try {
    back = io::read_csv(out, "rewritten.csv", type);
  } catch (const io::InputError& e) {
    bug("CSV reader rejects what the writer wrote", text + "\n" + e.what());
  }
  if (back.size() != recs.size()) bug("CSV round trip changed the number of records", text);
  for (std::size_t i = 0; i < recs.size(); ++i)
    if (!testing::same(recs[i], back[i])) bug("CSV round trip changed a record", text);
}

}  // namespace uwb::fuzz
