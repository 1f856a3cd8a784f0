// Private to uwb::io: the one description of every record type that both codecs share.
//
// `encode(record, sink)` walks a record's fields in their documented order and hands each to a
// sink (JSON writer, CSV row writer, or a name collector that yields the CSV header and the set
// of known fields). `decode(type, source)` builds a record from a source (a JSON object or a
// CSV row) and applies every value rule (>= 0, scheme/tx3 consistency, array shapes, status
// names) in one place, so JSON lines and CSV accept and reject exactly the same records.
// Sources and sinks are duck-typed; their methods are listed above `decode` and `encode`.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/core/status.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io::detail {

inline constexpr std::string_view kMissing = "required field is missing";
inline constexpr std::size_t kRxIndex = 2;  // position of RxRecord in uwb::Record
static_assert(std::is_same_v<std::variant_alternative_t<kRxIndex, Record>, RxRecord>);

[[noreturn]] inline void fail(std::string_view file, std::size_t line, std::string_view field,
                              std::string rule, std::string_view kind) {
  throw InputError(std::string(file), line, std::string(field), std::move(rule))
      .with_kind(std::string(kind));
}

/// Shortest text that reads back to exactly `v` (std::to_chars). Negative zero is written
/// "-0.0": a JSON reader takes "-0" for the integer 0 and would lose the sign.
inline void append_num(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
  if (v == 0 && std::signbit(v)) out += ".0";
}
inline std::string fmt_num(double v) {
  std::string s;
  append_num(s, v);
  return s;
}
inline void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

/// `"text"` for a message: at most 40 bytes, then "...".
inline std::string quote_msg(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string q(1, '"');
  q.append(s.substr(0, kMax)).append(s.size() > kMax ? "...\"" : "\"");
  return q;
}

/// Empty when `s` is a usable id or key (non-empty, valid UTF-8, no control characters), else
/// the rule it breaks.
std::string name_rule(std::string_view s);

/// Index of `type` in kRecordTypes, or -1; and the list "range, twr, ..." for messages.
int type_index(std::string_view type) noexcept;
std::string type_list();

struct FieldName {
  std::string name;
  bool required;
};
/// The fields of record type `type` in order, as JSON keys (`cov`) or CSV columns (`cov_xx`..);
/// neither includes `type` or rx payload keys.
const std::vector<FieldName>& fields(std::size_t type, bool csv);
bool is_field(std::size_t type, std::string_view name, bool csv);

inline constexpr std::array<std::string_view, 6> kCovColumns = {"cov_xx", "cov_xy", "cov_xz",
                                                                "cov_yy", "cov_yz", "cov_zz"};

// ---- encode: Sink has num, opt_num, integer, opt_integer, str, arr(name, span, required),
// ---- cov(CovUpper), payload(map)

inline std::span<const double> as_span(const std::optional<std::array<double, 3>>& a) {
  return a ? std::span<const double>(*a) : std::span<const double>();
}

template <class K>
void encode_fields(const RangeRecord& r, K& k) {
  k.num("t", r.t);
  k.str("tag", r.tag);
  k.str("anchor", r.anchor);
  k.num("range_m", r.range_m);
  k.opt_num("sigma_m", r.sigma_m);
  k.opt_num("rssi_dbm", r.rssi_dbm);
  k.opt_num("fp_dbm", r.fp_dbm);
  k.opt_integer("seq", r.seq);
}
template <class K>
void encode_fields(const TwrRecord& r, K& k) {
  k.num("t", r.t);
  k.str("initiator", r.initiator);
  k.str("responder", r.responder);
  k.str("scheme", r.scheme == TwrRecord::Scheme::kDoubleSided ? "ds" : "ss");
  k.integer("tx1", r.tx1);
  k.integer("rx1", r.rx1);
  k.integer("tx2", r.tx2);
  k.integer("rx2", r.rx2);
  k.opt_integer("tx3", r.tx3);
  k.opt_integer("rx3", r.rx3);
}
template <class K>
void encode_fields(const RxRecord& r, K& k) {
  k.num("t", r.t);
  k.str("rx", r.rx);
  k.str("tx", r.tx);
  k.integer("seq", r.seq);
  k.integer("tx_ticks", r.tx_ticks);
  k.integer("rx_ticks", r.rx_ticks);
  k.payload(r.payload);
}
template <class K>
void encode_fields(const TdoaRecord& r, K& k) {
  k.num("t", r.t);
  k.str("tag", r.tag);
  k.str("anchor_a", r.anchor_a);
  k.str("anchor_b", r.anchor_b);
  k.num("ddiff_m", r.ddiff_m);
  k.opt_num("sigma_m", r.sigma_m);
  k.opt_integer("seq", r.seq);
}
template <class K>
void encode_fields(const CirRecord& r, K& k) {
  k.num("t", r.t);
  k.str("tx", r.tx);
  k.str("rx", r.rx);
  k.num("fp_index", r.fp_index);
  k.arr("re", r.re, false);
  k.arr("im", r.im, false);
  k.arr("mag", r.mag, false);
  k.opt_integer("rxpacc", r.rxpacc);
}
template <class K>
void encode_fields(const ImuRecord& r, K& k) {
  k.num("t", r.t);
  k.str("id", r.id);
  k.arr("acc_mps2", r.acc_mps2, true);
  k.arr("gyro_rps", r.gyro_rps, true);
  k.arr("mag_ut", as_span(r.mag_ut), false);
}
template <class K>
void encode_fields(const TruthRecord& r, K& k) {
  k.num("t", r.t);
  k.str("id", r.id);
  k.num("x", r.x);
  k.num("y", r.y);
  k.num("z", r.z);
  k.opt_num("yaw_rad", r.yaw_rad);
}
template <class K>
void encode_fields(const PositionRecord& r, K& k) {
  k.num("t", r.t);
  k.str("id", r.id);
  k.num("x", r.x);
  k.num("y", r.y);
  k.num("z", r.z);
  k.cov(r.cov);
  k.str("status", r.status);
  k.integer("n_used", r.n_used);
  k.opt_num("pdop", r.pdop);
}

template <class K>
void encode(const Record& rec, K& k) {
  std::visit([&](const auto& r) { encode_fields(r, k); }, rec);
}

// ---- decode: Source has num, opt_num, integer, opt_integer, id (a non-empty name), text,
// ---- opt_arr -> optional<vector<double>>, cov() -> CovUpper, cov_field(i), payload(map&),
// ---- and [[noreturn]] fail(field, rule, kind).

template <class S, class T>
T nonneg(S& s, std::string_view field, T v) {
  if (v < 0) s.fail(field, "must be >= 0 (got " + fmt_num(static_cast<double>(v)) + ")",
                    "out-of-range");
  return v;
}
template <class S, class T>
std::optional<T> nonneg(S& s, std::string_view field, std::optional<T> v) {
  if (v) nonneg(s, field, *v);
  return v;
}

template <class S>
std::optional<std::array<double, 3>> opt_vec3(S& s, std::string_view field) {
  auto v = s.opt_arr(field);
  if (!v) return std::nullopt;
  if (v->size() != 3)
    s.fail(field, "must have 3 elements (got " + std::to_string(v->size()) + ")", "wrong-type");
  return std::array<double, 3>{(*v)[0], (*v)[1], (*v)[2]};
}
template <class S>
std::array<double, 3> vec3(S& s, std::string_view field) {
  auto v = opt_vec3(s, field);
  if (!v) s.fail(field, std::string(kMissing), "missing-field");
  return *v;
}
template <class S>
std::vector<double> nonempty_arr(S& s, std::string_view field) {
  auto v = s.opt_arr(field);
  if (!v) return {};
  if (v->empty()) s.fail(field, "must not be empty", "out-of-range");
  return std::move(*v);
}

template <class S>
RangeRecord decode_range(S& s) {
  RangeRecord r;
  r.t = s.num("t");
  r.tag = s.id("tag");
  r.anchor = s.id("anchor");
  r.range_m = nonneg(s, "range_m", s.num("range_m"));
  r.sigma_m = nonneg(s, "sigma_m", s.opt_num("sigma_m"));
  r.rssi_dbm = s.opt_num("rssi_dbm");
  r.fp_dbm = s.opt_num("fp_dbm");
  r.seq = nonneg(s, "seq", s.opt_integer("seq"));
  return r;
}
template <class S>
TwrRecord decode_twr(S& s) {
  TwrRecord r;
  r.t = s.num("t");
  r.initiator = s.id("initiator");
  r.responder = s.id("responder");
  const std::string scheme = s.text("scheme");
  if (scheme != "ss" && scheme != "ds")
    s.fail("scheme", "must be \"ss\" or \"ds\" (got " + quote_msg(scheme) + ")", "bad-value");
  r.scheme = scheme == "ds" ? TwrRecord::Scheme::kDoubleSided : TwrRecord::Scheme::kSingleSided;
  r.tx1 = s.integer("tx1");
  r.rx1 = s.integer("rx1");
  r.tx2 = s.integer("tx2");
  r.rx2 = s.integer("rx2");
  r.tx3 = s.opt_integer("tx3");
  r.rx3 = s.opt_integer("rx3");
  for (auto [name, v] : {std::pair{"tx3", &r.tx3}, std::pair{"rx3", &r.rx3}}) {
    if (scheme == "ds" && !*v) s.fail(name, "required when scheme is \"ds\"", "missing-field");
    if (scheme == "ss" && *v) s.fail(name, "only allowed when scheme is \"ds\"", "inconsistent");
  }
  return r;
}
template <class S>
RxRecord decode_rx(S& s) {
  RxRecord r;
  r.t = s.num("t");
  r.rx = s.id("rx");
  r.tx = s.id("tx");
  r.seq = nonneg(s, "seq", s.integer("seq"));
  r.tx_ticks = s.integer("tx_ticks");
  r.rx_ticks = s.integer("rx_ticks");
  s.payload(r.payload);
  return r;
}
template <class S>
TdoaRecord decode_tdoa(S& s) {
  TdoaRecord r;
  r.t = s.num("t");
  r.tag = s.id("tag");
  r.anchor_a = s.id("anchor_a");
  r.anchor_b = s.id("anchor_b");
  if (r.anchor_a == r.anchor_b)
    s.fail("anchor_b", "must differ from anchor_a (both " + quote_msg(r.anchor_a) + ")",
           "inconsistent");
  r.ddiff_m = s.num("ddiff_m");
  r.sigma_m = nonneg(s, "sigma_m", s.opt_num("sigma_m"));
  r.seq = nonneg(s, "seq", s.opt_integer("seq"));
  return r;
}
template <class S>
CirRecord decode_cir(S& s) {
  CirRecord r;
  r.t = s.num("t");
  r.tx = s.id("tx");
  r.rx = s.id("rx");
  r.fp_index = nonneg(s, "fp_index", s.num("fp_index"));
  r.re = nonempty_arr(s, "re");
  r.im = nonempty_arr(s, "im");
  r.mag = nonempty_arr(s, "mag");
  if (!r.re.empty() && r.im.empty()) s.fail("im", "required with re", "missing-field");
  if (r.re.empty() && !r.im.empty()) s.fail("re", "required with im", "missing-field");
  if (r.re.size() != r.im.size())
    s.fail("im", "must have as many elements as re (" + std::to_string(r.re.size()) + "), got " +
                     std::to_string(r.im.size()), "inconsistent");
  if (r.re.empty() && r.mag.empty())
    s.fail("re", "a cir record needs re and im, or mag", "missing-field");
  for (std::size_t i = 0; i < r.mag.size(); ++i)
    nonneg(s, "mag[" + std::to_string(i) + "]", r.mag[i]);
  r.rxpacc = nonneg(s, "rxpacc", s.opt_integer("rxpacc"));
  return r;
}
template <class S>
ImuRecord decode_imu(S& s) {
  ImuRecord r;
  r.t = s.num("t");
  r.id = s.id("id");
  r.acc_mps2 = vec3(s, "acc_mps2");
  r.gyro_rps = vec3(s, "gyro_rps");
  r.mag_ut = opt_vec3(s, "mag_ut");
  return r;
}
template <class S>
TruthRecord decode_truth(S& s) {
  TruthRecord r;
  r.t = s.num("t");
  r.id = s.id("id");
  r.x = s.num("x");
  r.y = s.num("y");
  r.z = s.num("z");
  r.yaw_rad = s.opt_num("yaw_rad");
  return r;
}
template <class S>
PositionRecord decode_position(S& s) {
  PositionRecord r;
  r.t = s.num("t");
  r.id = s.id("id");
  r.x = s.num("x");
  r.y = s.num("y");
  r.z = s.num("z");
  r.cov = s.cov();
  for (int i : {0, 3, 5}) nonneg(s, s.cov_field(i), r.cov(i));  // variances xx, yy, zz
  r.status = s.text("status");
  if (SolveStatus st; !parse_status(r.status, st))
    s.fail("status", "unknown status " + quote_msg(r.status) +
                         " (expected ok, max-iterations, degenerate-geometry, "
                         "too-few-measurements, diverged or invalid-input)", "bad-value");
  const std::int64_t n = nonneg(s, "n_used", s.integer("n_used"));
  if (n > INT32_MAX) s.fail("n_used", "must be <= 2147483647 (got " + std::to_string(n) + ")",
                            "out-of-range");
  r.n_used = static_cast<int>(n);
  r.pdop = nonneg(s, "pdop", s.opt_num("pdop"));
  return r;
}

template <class S>
Record decode(std::size_t type, S& s) {
  switch (type) {
    case 0: return decode_range(s);
    case 1: return decode_twr(s);
    case 2: return decode_rx(s);
    case 3: return decode_tdoa(s);
    case 4: return decode_cir(s);
    case 5: return decode_imu(s);
    case 6: return decode_truth(s);
    default: return decode_position(s);
  }
}

}  // namespace uwb::io::detail
