// Site file reader and writer (site.hpp), and the anchor check that ties records to a site.
// Errors name the line of the offending key (parse_json counts lines) and its path,
// e.g. `site.json:7: anchors[2].z: must be a number (got "2.5")`.
#include "uwb/io/site.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "json_internal.hpp"

namespace uwb::io {
namespace {

using detail::fail;
using detail::json;

constexpr std::array<std::string_view, 8> kAnchorFields = {
    "id", "x", "y", "z", "role", "bias_m", "sigma_m", "antenna_delay_s"};

std::size_t key_line(const detail::ObjectLines* o, std::string_view key, std::size_t fallback) {
  if (!o) return fallback;
  const auto it = o->key_lines.find(key);
  return it == o->key_lines.end() ? fallback : it->second;
}

}  // namespace

Site parse_site(std::string_view json_text, std::string_view file) {
  std::vector<detail::ObjectLines> objects;
  const json j = detail::parse_json(json_text, file, 1, true, &objects);
  if (!j.is_object())
    fail(file, 1, "", "a site file must be a JSON object {\"anchors\": [...]}", "wrong-type");
  const detail::ObjectLines* top = &objects.front();
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "anchors")
      fail(file, key_line(top, it.key(), 1), it.key(), "unknown field in a site file",
           "unknown-field");
  const auto a = j.find("anchors");
  if (a == j.end()) fail(file, 1, "anchors", std::string(detail::kMissing), "missing-field");
  const std::size_t a_line = key_line(top, "anchors", 1);
  if (!a->is_array()) fail(file, a_line, "anchors", "must be an array of anchors", "wrong-type");
  if (a->empty()) fail(file, a_line, "anchors", "a site needs at least one anchor", "empty");
  for (std::size_t i = 0; i < a->size(); ++i)
    if (!(*a)[i].is_object())
      fail(file, a_line, "anchors[" + std::to_string(i) + "]", "must be an object", "wrong-type");

  // Every depth-2 object is an anchor now (other top-level keys were rejected above).
  std::vector<const detail::ObjectLines*> lines;
  for (const auto& o : objects)
    if (o.depth == 2) lines.push_back(&o);
  Site site;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const json& obj = (*a)[i];
    const detail::ObjectLines* ol = lines.size() == a->size() ? lines[i] : nullptr;
    const std::string prefix = "anchors[" + std::to_string(i) + "].";
    detail::JsonSource s(obj, file, ol ? ol->line : a_line, prefix, ol ? &ol->key_lines : nullptr);
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (std::find(kAnchorFields.begin(), kAnchorFields.end(), it.key()) == kAnchorFields.end())
        s.fail(it.key(), "unknown field of an anchor", "unknown-field");
    Anchor an;
    an.id = s.id("id");
    an.p_world = Vec3(s.num("x"), s.num("y"), s.num("z"));
    an.role = s.opt_text("role");
    if (an.role)
      if (const std::string rule = detail::name_rule(*an.role); !rule.empty())
        s.fail("role", rule, "bad-value");
    an.bias_m = s.opt_num("bias_m");
    an.sigma_m = detail::nonneg(s, "sigma_m", s.opt_num("sigma_m"));
    an.antenna_delay_s = detail::nonneg(s, "antenna_delay_s", s.opt_num("antenna_delay_s"));
    if (const int k = site.find(an.id); k >= 0)
      s.fail("id", "duplicate anchor id " + detail::quote_msg(an.id) + " (also anchors[" +
                       std::to_string(k) + "])", "duplicate-id");
    site.anchors.push_back(std::move(an));
  }
  return site;
}

Site read_site(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), 0, "", "cannot open file", "io");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_site(ss.str(), path.string());
}

std::string to_json(const Site& site) {
  std::string out = "{\"anchors\": [";
  for (std::size_t i = 0; i < site.anchors.size(); ++i) {
    const Anchor& a = site.anchors[i];
    const auto num = [&](std::string_view k, double v) {
      if (!std::isfinite(v))
        throw std::invalid_argument("anchor " + a.id + ": " + std::string(k) + " is not finite");
      out += ", \"" + std::string(k) + "\": ";
      detail::append_num(out, v);
    };
    out += i ? ",\n  {\"id\": " : "\n  {\"id\": ";
    detail::append_json_string(out, a.id);
    num("x", a.p_world.x());
    num("y", a.p_world.y());
    num("z", a.p_world.z());
    if (a.role) {
      out += ", \"role\": ";
      detail::append_json_string(out, *a.role);
    }
    if (a.bias_m) num("bias_m", *a.bias_m);
    if (a.sigma_m) num("sigma_m", *a.sigma_m);
    if (a.antenna_delay_s) num("antenna_delay_s", *a.antenna_delay_s);
    out += '}';
  }
  return out + "\n]}\n";
}

void check_anchors(std::vector<Record>& records, const Site& site, std::string_view file,
                   const ReadOptions& opts, ReadReport* report,
                   const std::vector<std::size_t>* lines) {
  // Without explicit lines, the reader's record_lines name the source line if they match.
  if (!lines && report && report->record_lines.size() == records.size())
    lines = &report->record_lines;
  if (lines && lines->size() != records.size())
    throw std::invalid_argument("check_anchors: lines and records differ in size");
  std::vector<char> keep(records.size(), 1);
  for (std::size_t i = 0; i < records.size(); ++i) {
    std::vector<std::pair<std::string_view, const std::string*>> named;
    if (const auto* r = std::get_if<RangeRecord>(&records[i])) named = {{"anchor", &r->anchor}};
    if (const auto* r = std::get_if<TdoaRecord>(&records[i]))
      named = {{"anchor_a", &r->anchor_a}, {"anchor_b", &r->anchor_b}};
    for (const auto& [field, id] : named) {
      if (site.find(*id) >= 0) continue;
      InputError e(std::string(file), lines ? (*lines)[i] : i + 1, std::string(field),
                   "unknown anchor " + detail::quote_msg(*id) + " (not in the site)");
      e.with_kind("unknown-anchor");
      if (!opts.lenient) throw e;
      if (report) report->add_skip(e);
      keep[i] = 0;
      break;
    }
  }
  // Compact the records, and the report's line list alongside when it describes them.
  const bool compact_lines = report && report->record_lines.size() == records.size();
  std::size_t n = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (!keep[i]) continue;
    if (compact_lines) report->record_lines[n] = report->record_lines[i];
    if (n != i) records[n] = std::move(records[i]);
    ++n;
  }
  if (report && report->records >= records.size() - n) report->records -= records.size() - n;
  if (compact_lines) report->record_lines.resize(n);
  records.resize(n);
}

}  // namespace uwb::io
