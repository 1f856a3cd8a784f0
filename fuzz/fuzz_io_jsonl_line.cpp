// libFuzzer target for the JSON-lines line parser (uwb::io::parse_jsonl_line): any bytes as one
// line. Rejection must be an InputError; an accepted record must round-trip through both
// writers (fuzz_check.hpp).
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  uwb::Record r;
  try {
    r = uwb::io::parse_jsonl_line(text, "fuzz.jsonl", 1);
  } catch (const uwb::io::InputError& e) {
    if (e.line() != 1 || e.file() != "fuzz.jsonl") uwb::fuzz::bug("error names the wrong place", e.what());
    return 0;
  }
  uwb::fuzz::check_round_trip(r);
  uwb::fuzz::check_csv_round_trip({r});
  return 0;
}
