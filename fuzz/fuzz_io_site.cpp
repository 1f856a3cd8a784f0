// libFuzzer target for the site parser (uwb::io::parse_site). Rejection must be an InputError;
// an accepted site must write and re-parse to exactly itself, and check_anchors must accept a
// range to each of its anchors and reject one to an id it does not hold.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.hpp"
#include "uwb/io/site.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  uwb::Site site;
  try {
    site = uwb::io::parse_site(text, "fuzz.json");
  } catch (const uwb::io::InputError& e) {
    if (e.file() != "fuzz.json") uwb::fuzz::bug("error names the wrong file", e.what());
    return 0;
  }
  if (site.anchors.empty()) uwb::fuzz::bug("accepted a site without anchors", text);
  const std::string json = uwb::io::to_json(site);
  uwb::Site back;
  try {
    back = uwb::io::parse_site(json, "rewritten.json");
  } catch (const uwb::io::InputError& e) {
    uwb::fuzz::bug("site reader rejects what the writer wrote", json + "\n" + e.what());
  }
  if (!uwb::testing::same(site, back) || uwb::io::to_json(back) != json)
    uwb::fuzz::bug("site round trip changed the site", json);

  std::vector<uwb::Record> recs;
  for (const auto& a : site.anchors) recs.push_back(uwb::RangeRecord{.tag = "T", .anchor = a.id});
  uwb::io::check_anchors(recs, site, "r.jsonl");  // must not throw
  if (recs.size() != site.anchors.size()) uwb::fuzz::bug("check_anchors dropped a known anchor", json);
  std::string unknown = "?";
  while (site.find(unknown) >= 0) unknown += "?";
  recs.push_back(uwb::RangeRecord{.tag = "T", .anchor = unknown});
  uwb::io::ReadReport rep;
  uwb::io::check_anchors(recs, site, "r.jsonl", {.lenient = true}, &rep);
  if (recs.size() != site.anchors.size() || rep.skipped_by_kind["unknown-anchor"] != 1)
    uwb::fuzz::bug("check_anchors kept an unknown anchor", json);
  return 0;
}
