// Tables shared by the JSON-lines and CSV codecs (codec_internal.hpp): the field names of each
// record type, derived once from `encode` so that the writers, the readers' unknown-field and
// required-column checks, and the CSV header can never disagree.
#include <algorithm>

#include "codec_internal.hpp"

namespace uwb::io::detail {
namespace {

// Collects field names in encode order; `csv` expands cov into its six columns.
struct NameSink {
  bool csv;
  std::vector<FieldName> out;
  void add(std::string_view n, bool req) { out.push_back({std::string(n), req}); }
  void num(std::string_view n, double) { add(n, true); }
  void opt_num(std::string_view n, const std::optional<double>&) { add(n, false); }
  void integer(std::string_view n, std::int64_t) { add(n, true); }
  void opt_integer(std::string_view n, const std::optional<std::int64_t>&) { add(n, false); }
  void str(std::string_view n, std::string_view) { add(n, true); }
  void arr(std::string_view n, std::span<const double>, bool req) { add(n, req); }
  void cov(const CovUpper&) {
    if (!csv) return add("cov", true);
    for (auto c : kCovColumns) add(c, true);
  }
  void payload(const RxPayload&) {}
};

template <std::size_t... I>
std::array<Record, sizeof...(I)> default_records(std::index_sequence<I...>) {
  return {Record(std::in_place_index<I>)...};
}

}  // namespace

std::string name_rule(std::string_view s) {
  if (s.empty()) return "must not be empty";
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) return "must not contain control characters";
    // UTF-8: lead byte gives the length; continuation bytes are 10xxxxxx; no overlong forms,
    // no surrogates, nothing above U+10FFFF.
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    if (len == 0 || i + len > s.size()) return "must be valid UTF-8";
    std::uint32_t cp = len == 1 ? c : len == 2 ? (c & 0x1f) : len == 3 ? (c & 0x0f) : (c & 0x07);
    for (std::size_t k = 1; k < len; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc >> 6) != 0x2) return "must be valid UTF-8";
      cp = (cp << 6) | (cc & 0x3f);
    }
    static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMin[len] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
      return "must be valid UTF-8";
    i += len;
  }
  return {};
}

int type_index(std::string_view type) noexcept {
  const auto it = std::find(kRecordTypes.begin(), kRecordTypes.end(), type);
  return it == kRecordTypes.end() ? -1 : static_cast<int>(it - kRecordTypes.begin());
}

std::string type_list() {
  std::string s;
  for (auto t : kRecordTypes) s += (s.empty() ? "" : ", ") + std::string(t);
  return s;
}

const std::vector<FieldName>& fields(std::size_t type, bool csv) {
  using Table = std::array<std::vector<FieldName>, kRecordTypes.size()>;
  static const std::array<Table, 2> tables = [] {
    std::array<Table, 2> t;
    const auto recs = default_records(std::make_index_sequence<kRecordTypes.size()>{});
    for (int c = 0; c < 2; ++c)
      for (std::size_t i = 0; i < recs.size(); ++i) {
        NameSink k{c == 1, {}};
        encode(recs[i], k);
        t[c][i] = std::move(k.out);
      }
    return t;
  }();
  return tables[csv ? 1 : 0].at(type);
}

bool is_field(std::size_t type, std::string_view name, bool csv) {
  const auto& f = fields(type, csv);
  return std::any_of(f.begin(), f.end(), [&](const FieldName& n) { return n.name == name; });
}

}  // namespace uwb::io::detail
