// Exact equality of records and sites, shared by the io tests and the fuzz targets: doubles
// are compared bit for bit (so -0.0 != 0.0), because the codecs promise exact round trips.
// Written field by field, independently of the codecs' own field tables, so a field a codec
// forgets shows up as a difference.
#pragma once

#include <bit>
#include <cstdint>
#include <optional>
#include <variant>

#include "uwb/core/records.hpp"

namespace uwb::testing {

inline bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
inline bool same(std::int64_t a, std::int64_t b) { return a == b; }
inline bool same(int a, int b) { return a == b; }
inline bool same(const std::string& a, const std::string& b) { return a == b; }
template <class C>
bool same_seq(const C& a, const C& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}
inline bool same(const std::vector<double>& a, const std::vector<double>& b) { return same_seq(a, b); }
inline bool same(const std::array<double, 3>& a, const std::array<double, 3>& b) { return same_seq(a, b); }
template <class T>
bool same(const std::optional<T>& a, const std::optional<T>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

inline bool same(const RangeRecord& a, const RangeRecord& b) {
  return same(a.t, b.t) && a.tag == b.tag && a.anchor == b.anchor && same(a.range_m, b.range_m) &&
         same(a.sigma_m, b.sigma_m) && same(a.rssi_dbm, b.rssi_dbm) && same(a.fp_dbm, b.fp_dbm) &&
         a.seq == b.seq;
}
inline bool same(const TwrRecord& a, const TwrRecord& b) {
  return same(a.t, b.t) && a.initiator == b.initiator && a.responder == b.responder &&
         a.scheme == b.scheme && a.tx1 == b.tx1 && a.rx1 == b.rx1 && a.tx2 == b.tx2 &&
         a.rx2 == b.rx2 && a.tx3 == b.tx3 && a.rx3 == b.rx3;
}
inline bool same(const RxRecord& a, const RxRecord& b) {
  if (a.payload.size() != b.payload.size()) return false;
  for (auto ia = a.payload.begin(), ib = b.payload.begin(); ia != a.payload.end(); ++ia, ++ib)
    if (ia->first != ib->first || !same(ia->second, ib->second)) return false;
  return same(a.t, b.t) && a.rx == b.rx && a.tx == b.tx && a.seq == b.seq &&
         a.tx_ticks == b.tx_ticks && a.rx_ticks == b.rx_ticks;
}
inline bool same(const TdoaRecord& a, const TdoaRecord& b) {
  return same(a.t, b.t) && a.tag == b.tag && a.anchor_a == b.anchor_a &&
         a.anchor_b == b.anchor_b && same(a.ddiff_m, b.ddiff_m) && same(a.sigma_m, b.sigma_m) &&
         a.seq == b.seq;
}
inline bool same(const CirRecord& a, const CirRecord& b) {
  return same(a.t, b.t) && a.tx == b.tx && a.rx == b.rx && same(a.fp_index, b.fp_index) &&
         same(a.re, b.re) && same(a.im, b.im) && same(a.mag, b.mag) && a.rxpacc == b.rxpacc;
}
inline bool same(const ImuRecord& a, const ImuRecord& b) {
  return same(a.t, b.t) && a.id == b.id && same(a.acc_mps2, b.acc_mps2) &&
         same(a.gyro_rps, b.gyro_rps) && same(a.mag_ut, b.mag_ut);
}
inline bool same(const TruthRecord& a, const TruthRecord& b) {
  return same(a.t, b.t) && a.id == b.id && same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z) &&
         same(a.yaw_rad, b.yaw_rad);
}
inline bool same(const PositionRecord& a, const PositionRecord& b) {
  for (int i = 0; i < 6; ++i)
    if (!same(a.cov(i), b.cov(i))) return false;
  return same(a.t, b.t) && a.id == b.id && same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z) &&
         a.status == b.status && a.n_used == b.n_used && same(a.pdop, b.pdop);
}

inline bool same(const Record& a, const Record& b) {
  if (a.index() != b.index()) return false;
  return std::visit(
      [&](const auto& x) { return same(x, std::get<std::decay_t<decltype(x)>>(b)); }, a);
}

inline bool same(const Site& a, const Site& b) {
  if (a.anchors.size() != b.anchors.size()) return false;
  for (std::size_t i = 0; i < a.anchors.size(); ++i) {
    const Anchor &x = a.anchors[i], &y = b.anchors[i];
    if (x.id != y.id || !same(x.p_world.x(), y.p_world.x()) || !same(x.p_world.y(), y.p_world.y()) ||
        !same(x.p_world.z(), y.p_world.z()) || x.role != y.role || !same(x.bias_m, y.bias_m) ||
        !same(x.sigma_m, y.sigma_m) || !same(x.antenna_delay_s, y.antenna_delay_s))
      return false;
  }
  return true;
}

}  // namespace uwb::testing
