/// @file capacity.hpp
/// Channel capacity of three access schemes on one site and one PHY (thesis 2.5: why DTDoA
/// scales), every frame timed by the same airtime model (airtime.hpp):
///
///   DTDoA  the DtdoaProtocol schedule of thesis 2.5.1: the master and the anchors transmit,
///          tags only listen. Per-tag rate = cycles per second in which the tag received both
///          frames of the master and of every anchor: 1 / T_cycle; occupancy
///          2 A T_air / T_cycle (A = master + anchors), whatever the number of tags N.
///   UTDoA  every tag blinks as a Poisson process at r Hz (pure ALOHA), the A receivers stamp the
///          blinks (synchronised by wire: no sync frames). Per-tag useful rate = blinks per
///          second heard by at least 4 receivers (a 3-D TDoA fix): r e^{-2 G'} with
///          G' = (N - 1) r T_blink (a blink survives when none of the other N - 1 tags starts one
///          within +-T_blink; in a room the flight-time differences, < 50 ns, are negligible
///          against T_blink, so a collision at one receiver is a collision at all); occupancy =
///          offered load G = N r T_blink.
///   TWR    round-robin DS-TWR, every tag with each of the A responders, one exchange per slot
///          sized from the airtimes (SHR + 2 replies + final + 2 flights across the room + a
///          guard). Per-tag rate = complete sets of ranges per second: 1 / (N A T_slot);
///          occupancy = (poll + response + final airtime) / T_slot.
///
/// The counters measure the same per-tag rates from a simulator run (simulator.hpp's Sink), so a
/// study can set the simulated points beside the laws (scalability.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "uwb/sim/airtime.hpp"
#include "uwb/sim/scenario.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwb::sim {

enum class AccessScheme { kDtdoa, kUtdoa, kTwr };
inline constexpr AccessScheme kAccessSchemes[] = {AccessScheme::kDtdoa, AccessScheme::kUtdoa,
                                                  AccessScheme::kTwr};
/// "dtdoa" | "utdoa" | "twr".
const char* to_string(AccessScheme s);

/// A 3-D TDoA fix needs 4 receivers (3 independent differences).
inline constexpr int kMinReceiversFix3d = 4;

/// What the three schedules are derived from.
struct CapacityOptions {
  PhyConfig phy;
  double blink_rate_hz = 10;             ///< UTDoA: Poisson blink rate per tag [Hz], > 0
  std::string master = "M";              ///< DTDoA master id
  std::vector<std::string> anchors;      ///< DTDoA slot order; A = 1 + anchors.size() (<= 16)
  double max_flight_m = 15.3;            ///< longest flight (the room's diagonal) [m], TWR slot
  double dtdoa_slot_s = 3e-3;            ///< Delta_{k,m} step (thesis 2.5.3), widened if needed
  double dtdoa_pair_gap_s = 1.1e-3;      ///< Delta_i (thesis 2.5.3), widened if needed
  double twr_reply_s = 300e-6;           ///< reply delay RMARKER to RMARKER (DW1000 firmware)
  double guard_s = 20e-6;                ///< idle time left after a frame / at a slot's end
};

/// Throws std::invalid_argument naming the field ("blink_rate_hz: must be > 0").
void validate(const CapacityOptions& o);

/// The three schedules on one PHY and their frame airtimes.
struct CapacitySetup {
  PhyConfig phy;
  int receivers = 0;                     ///< A: master + anchors (UTDoA receivers, TWR responders)
  double blink_rate_hz = 0;
  DtdoaProtocol dtdoa;
  double dtdoa_air_s = 0, dtdoa_cycle_s = 0;
  UtdoaProtocol utdoa;
  double blink_air_s = 0;
  TwrProtocol twr;
  double poll_air_s = 0, resp_air_s = 0, final_air_s = 0;
};

/// DTDoA: the thesis's 3 ms / 1.1 ms, widened to pair gap >= T_air + guard and slot >=
/// pair gap + T_air + guard if a slower PHY's frames do not fit; cycle (A) slots. UTDoA: Poisson
/// blinks, no sync frames. TWR: DS-TWR, reply >= max(poll, response airtime) + guard, slot =
/// SHR + 2 reply + final airtime + 2 max flights + guard, rounded up to whole microseconds.
CapacitySetup make_capacity_setup(const CapacityOptions& o);

/// UTDoA offered load G = N r T_blink.
double offered_load(const CapacitySetup& s, double n_tags);
/// Per-tag update rate [Hz] of the scheme's law (see the file comment).
double analytic_rate_hz(const CapacitySetup& s, AccessScheme k, double n_tags);
/// Airtime per second of the scheme's law.
double analytic_occupancy(const CapacitySetup& s, AccessScheme k, double n_tags);

/// Where each scheme saturates (numbers of tags, from the laws).
struct Saturation {
  double utdoa_half_n = 0;     ///< per-tag useful rate below r / 2: G = ln 2 / 2
  double utdoa_peak_n = 0;     ///< aggregate useful throughput N r e^{-2G} peaks: G = 1 / 2
  double utdoa_full_n = 0;     ///< offered load G = 1
  double twr_dtdoa_n = 0;      ///< TWR slower than DTDoA
  double twr_blink_n = 0;      ///< TWR slower than the UTDoA blink rate r
  double twr_1hz_n = 0;        ///< TWR below 1 Hz
};
Saturation saturation(const CapacitySetup& s);

// ---- counters: the same rates measured from a simulator run ----------------------------
// Each assumes the scenario's first `receivers` devices are the infrastructure (master first
// for DTDoA) and the tags follow, tag i at device index receivers + i.

/// DTDoA: per tag, the cycles in which both frames of the master and of every anchor arrived.
/// A cycle's frames carry seq 2c or 2c + 1 (the master's numbering) and arrive in time order.
class DtdoaCycleCounter final : public Sink {
 public:
  DtdoaCycleCounter(int receivers, int tags);
  void on_rx(const RxEvent& e) override;
  void on_record(const Record&) override {}
  /// Complete cycles of each tag (call once, after the run).
  const std::vector<std::int64_t>& complete();

 private:
  void flush(std::size_t t);
  int receivers_;
  std::uint32_t all_;
  std::vector<std::int64_t> cycle_;
  std::vector<std::uint32_t> mask_;
  std::vector<std::int64_t> complete_;
};

/// UTDoA: per tag, the blinks heard by >= kMinReceiversFix3d receivers (`fix`) and by all of
/// them (`all`). The receptions of one blink are delivered together, one after the other.
class UtdoaBlinkCounter final : public Sink {
 public:
  UtdoaBlinkCounter(int receivers, int tags);
  void on_rx(const RxEvent& e) override;
  void on_record(const Record&) override {}
  /// Counts the last blink (call once, after the run).
  void finish() { flush(); }
  const std::vector<std::int64_t>& fix() const { return fix_; }
  const std::vector<std::int64_t>& all() const { return all_; }

 private:
  void flush();
  int receivers_;
  std::vector<std::int64_t> fix_, all_;
  int tx_ = -1, count_ = 0;
  std::int64_t seq_ = -1;
};

/// TWR: per tag, complete range sets (the fewest `range` records it got from any one
/// responder). Ids are looked up in `s`'s devices.
class TwrSetCounter final : public Sink {
 public:
  TwrSetCounter(const Scenario& s, int receivers);
  void on_rx(const RxEvent&) override {}
  void on_record(const Record& r) override;
  std::vector<std::int64_t> complete() const;

 private:
  int receivers_, tags_;
  std::unordered_map<std::string, int> index_;   ///< device id -> device index
  std::vector<std::int64_t> count_;              ///< tag-major, receivers per tag
};

}  // namespace uwb::sim
