// Channel capacity laws and counters of the three access schemes (thesis 2.5; the laws are in
// include/uwb/sim/capacity.hpp's file comment).
#include "uwb/sim/capacity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include "uwb/core/check.hpp"
#include "uwb/core/constants.hpp"

namespace uwb::sim {

const char* to_string(AccessScheme s) {
  switch (s) {
    case AccessScheme::kDtdoa: return "dtdoa";
    case AccessScheme::kUtdoa: return "utdoa";
    case AccessScheme::kTwr: return "twr";
  }
  return "?";
}

void validate(const CapacityOptions& o) {
  const auto fail = [](const std::string& field, const std::string& rule) {
    throw std::invalid_argument(field + ": " + rule);
  };
  validate(o.phy);
  if (!(o.blink_rate_hz > 0 && std::isfinite(o.blink_rate_hz))) fail("blink_rate_hz", "must be > 0");
  if (o.master.empty()) fail("master", "must not be empty");
  if (o.anchors.empty()) fail("anchors", "needs at least one anchor");
  // The DTDoA counter keeps both frames of every sender in one 32-bit mask.
  if (o.anchors.size() + 1 > 16) fail("anchors", "at most 15 (master + anchors <= 16)");
  if (!(o.max_flight_m >= 0 && std::isfinite(o.max_flight_m))) fail("max_flight_m", "must be >= 0");
  if (!(o.dtdoa_slot_s > 0)) fail("dtdoa_slot_s", "must be > 0");
  if (!(o.dtdoa_pair_gap_s > 0)) fail("dtdoa_pair_gap_s", "must be > 0");
  if (!(o.twr_reply_s > 0)) fail("twr_reply_s", "must be > 0");
  if (!(o.guard_s >= 0)) fail("guard_s", "must be >= 0");
}

CapacitySetup make_capacity_setup(const CapacityOptions& o) {
  validate(o);
  CapacitySetup s;
  s.phy = o.phy;
  s.receivers = static_cast<int>(o.anchors.size()) + 1;
  s.blink_rate_hz = o.blink_rate_hz;

  // DTDoA: the thesis's 3 ms / 1.1 ms, widened if a slower PHY's frames do not fit.
  s.dtdoa_air_s = frame_airtime_s(s.phy, s.dtdoa.frame_bytes);
  s.dtdoa.master = o.master;
  s.dtdoa.order = o.anchors;
  s.dtdoa.pair_gap_s = std::max(o.dtdoa_pair_gap_s, s.dtdoa_air_s + o.guard_s);
  s.dtdoa.slot_s = std::max(o.dtdoa_slot_s, s.dtdoa.pair_gap_s + s.dtdoa_air_s + o.guard_s);
  s.dtdoa_cycle_s = dtdoa_cycle_s(s.dtdoa, o.anchors.size());   // (n + 1) slots

  // UTDoA: Poisson blinks, no sync frames.
  s.utdoa.blink_rate_hz = o.blink_rate_hz;
  s.utdoa.poisson = true;
  s.blink_air_s = frame_airtime_s(s.phy, s.utdoa.blink_bytes);

  // TWR: DS-TWR round robin; the slot holds poll, response, final and the two replies (the
  // simulator's own exchange length: SHR + 2 reply + final + 2 flights across the room).
  s.twr.scheme = TwrProtocol::Scheme::kDoubleSided;
  s.poll_air_s = frame_airtime_s(s.phy, s.twr.poll_bytes);
  s.resp_air_s = frame_airtime_s(s.phy, s.twr.response_bytes);
  s.final_air_s = frame_airtime_s(s.phy, s.twr.final_bytes);
  const double max_tof_s = o.max_flight_m / kSpeedOfLight_mps;
  // A reply must wait for the frame it answers to end: at least its data part, plus a turnaround.
  s.twr.reply_s = std::max(o.twr_reply_s, std::max(s.poll_air_s, s.resp_air_s) + o.guard_s);
  const double exchange_s = shr_s(s.phy) + 2 * s.twr.reply_s + s.final_air_s + 2 * max_tof_s;
  s.twr.slot_s = std::ceil((exchange_s + o.guard_s) * 1e6) * 1e-6;   // whole microseconds
  s.twr.emit_twr = false;
  s.twr.emit_range = true;
  return s;
}

double offered_load(const CapacitySetup& s, double n_tags) {
  return n_tags * s.blink_rate_hz * s.blink_air_s;
}

double analytic_rate_hz(const CapacitySetup& s, AccessScheme k, double n_tags) {
  switch (k) {
    case AccessScheme::kDtdoa: return 1.0 / s.dtdoa_cycle_s;
    // A blink is hit only by the other N - 1 tags' blinks (a tag never overlaps itself).
    case AccessScheme::kUtdoa: return s.blink_rate_hz * std::exp(-2 * offered_load(s, n_tags - 1));
    case AccessScheme::kTwr: return 1.0 / (n_tags * s.receivers * s.twr.slot_s);
  }
  return 0;
}

double analytic_occupancy(const CapacitySetup& s, AccessScheme k, double n_tags) {
  switch (k) {
    case AccessScheme::kDtdoa: return 2.0 * s.receivers * s.dtdoa_air_s / s.dtdoa_cycle_s;
    case AccessScheme::kUtdoa: return offered_load(s, n_tags);
    case AccessScheme::kTwr: return (s.poll_air_s + s.resp_air_s + s.final_air_s) / s.twr.slot_s;
  }
  return 0;
}

Saturation saturation(const CapacitySetup& su) {
  Saturation s;
  const double rt = su.blink_rate_hz * su.blink_air_s;
  s.utdoa_half_n = std::log(2.0) / 2 / rt;
  s.utdoa_peak_n = 0.5 / rt;
  s.utdoa_full_n = 1 / rt;
  const double ts = su.receivers * su.twr.slot_s;
  s.twr_dtdoa_n = su.dtdoa_cycle_s / ts;
  s.twr_blink_n = 1 / (su.blink_rate_hz * ts);
  s.twr_1hz_n = 1 / ts;
  return s;
}

// ---- DTDoA -------------------------------------------------------------------------------

DtdoaCycleCounter::DtdoaCycleCounter(int receivers, int tags)
    : receivers_(receivers),
      all_(static_cast<std::uint32_t>((std::uint64_t{1} << (2 * receivers)) - 1)),
      cycle_(static_cast<std::size_t>(tags), -1),
      mask_(static_cast<std::size_t>(tags), 0),
      complete_(static_cast<std::size_t>(tags), 0) {
  UWB_CHECK(receivers >= 1 && receivers <= 16 && tags >= 0, "counter: receivers in [1, 16], tags >= 0");
}

void DtdoaCycleCounter::on_rx(const RxEvent& e) {
  if (e.rx < receivers_ || e.tx >= receivers_) return;
  const auto t = static_cast<std::size_t>(e.rx - receivers_);
  const std::int64_t c = e.seq / 2;
  if (c != cycle_[t]) {
    flush(t);
    cycle_[t] = c;
  }
  mask_[t] |= static_cast<std::uint32_t>(1u << (2 * e.tx + static_cast<int>(e.seq % 2)));
}

const std::vector<std::int64_t>& DtdoaCycleCounter::complete() {
  for (std::size_t t = 0; t < mask_.size(); ++t) flush(t);
  return complete_;
}

void DtdoaCycleCounter::flush(std::size_t t) {
  if (mask_[t] == all_) ++complete_[t];
  mask_[t] = 0;
}

// ---- UTDoA -------------------------------------------------------------------------------

UtdoaBlinkCounter::UtdoaBlinkCounter(int receivers, int tags)
    : receivers_(receivers), fix_(static_cast<std::size_t>(tags), 0), all_(static_cast<std::size_t>(tags), 0) {
  UWB_CHECK(receivers >= 1 && tags >= 0, "counter: receivers >= 1, tags >= 0");
}

void UtdoaBlinkCounter::on_rx(const RxEvent& e) {
  if (e.tx < receivers_) return;
  if (e.tx != tx_ || e.seq != seq_) {
    flush();
    tx_ = e.tx;
    seq_ = e.seq;
  }
  ++count_;
}

void UtdoaBlinkCounter::flush() {
  if (tx_ >= 0) {
    const auto t = static_cast<std::size_t>(tx_ - receivers_);
    if (count_ >= kMinReceiversFix3d) ++fix_[t];
    if (count_ == receivers_) ++all_[t];
  }
  count_ = 0;
  tx_ = -1;
}

// ---- TWR ---------------------------------------------------------------------------------

TwrSetCounter::TwrSetCounter(const Scenario& s, int receivers)
    : receivers_(receivers), tags_(static_cast<int>(s.devices.size()) - receivers) {
  UWB_CHECK(receivers >= 1 && tags_ >= 0, "counter: receivers >= 1 and <= the devices");
  index_.reserve(s.devices.size());
  for (std::size_t i = 0; i < s.devices.size(); ++i) index_.emplace(s.devices[i].id, static_cast<int>(i));
  count_.assign(static_cast<std::size_t>(tags_) * static_cast<std::size_t>(receivers_), 0);
}

void TwrSetCounter::on_record(const Record& r) {
  const auto* rr = std::get_if<RangeRecord>(&r);
  if (!rr) return;
  const auto t = index_.find(rr->tag), a = index_.find(rr->anchor);
  if (t == index_.end() || a == index_.end()) return;
  const int tag = t->second - receivers_, anchor = a->second;
  if (tag < 0 || anchor >= receivers_) return;
  ++count_[static_cast<std::size_t>(tag) * static_cast<std::size_t>(receivers_) +
           static_cast<std::size_t>(anchor)];
}

std::vector<std::int64_t> TwrSetCounter::complete() const {
  std::vector<std::int64_t> c(static_cast<std::size_t>(tags_));
  const auto a = static_cast<std::ptrdiff_t>(receivers_);
  for (std::size_t t = 0; t < c.size(); ++t) {
    const auto b = count_.begin() + static_cast<std::ptrdiff_t>(t) * a;
    c[t] = *std::min_element(b, b + a);
  }
  return c;
}

}  // namespace uwb::sim
