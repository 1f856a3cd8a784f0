// libFuzzer target for the CSV reader (uwb::io::read_csv). The first byte picks the record type
// (low three bits) and lenient mode (bit 3); the rest is the file. Rejection must be an
// InputError; the report must add up; every record kept must round-trip through both writers.
#include <cstddef>
#include <cstdint>
#include <numeric>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view type = uwb::kRecordTypes[data[0] % uwb::kRecordTypes.size()];
  const uwb::io::ReadOptions opts{.lenient = (data[0] & 8) != 0};
  std::stringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  uwb::io::ReadReport rep;
  std::vector<uwb::Record> recs;
  try {
    recs = uwb::io::read_csv(in, "fuzz.csv", type, opts, &rep);
  } catch (const uwb::io::InputError& e) {
    if (e.file() != "fuzz.csv" || e.line() > rep.lines) uwb::fuzz::bug("error names the wrong place", e.what());
    return 0;
  }
  std::size_t by_kind = 0;
  for (const auto& kv : rep.skipped_by_kind) by_kind += kv.second;
  if (rep.records != recs.size() || rep.record_lines.size() != recs.size() ||
      rep.records + rep.skipped >= rep.lines + 1 || by_kind != rep.skipped ||
      (!opts.lenient && rep.skipped != 0))
    uwb::fuzz::bug("read report does not add up", rep.summary());
  for (const auto& r : recs)
    if (record_type(r) != type) uwb::fuzz::bug("record of another type", type);
  for (const auto& r : recs) uwb::fuzz::check_round_trip(r);
  uwb::fuzz::check_csv_round_trip(recs);
  return 0;
}
