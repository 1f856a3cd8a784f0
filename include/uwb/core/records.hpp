/// @file records.hpp
/// The record structs every module and tool share (DESIGN.md, "Record formats").
///
/// Each struct mirrors one JSON-lines `type` (and one CSV file per type): the member names are
/// the field names, units are SI and in the names, `t` is seconds in the stream's time base and
/// raw radio timestamps are integer DW1000 ticks. Optional fields are `std::optional`; a reader
/// never invents a value for an absent one. Codecs live in `uwb::io`; this header does no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "uwb/core/rx_payload.hpp"
#include "uwb/core/types.hpp"

namespace uwb {

/// A range reported by a device (already turned into metres).
struct RangeRecord {
  double t = 0;
  std::string tag;
  std::string anchor;
  double range_m = 0;
  std::optional<double> sigma_m;
  std::optional<double> rssi_dbm;
  std::optional<double> fp_dbm;
  std::optional<std::int64_t> seq;  ///< the device's ranging-round number, where it reports one
};

/// Raw two-way ranging timestamps (ticks). SS-TWR uses tx1, rx1, tx2, rx2; DS-TWR adds tx3, rx3.
/// Order as in MILUV: initiator TX (tx1), responder RX (rx1), responder TX (tx2),
/// initiator RX (rx2), initiator TX (tx3), responder RX (rx3).
struct TwrRecord {
  enum class Scheme { kSingleSided, kDoubleSided };
  double t = 0;
  std::string initiator;
  std::string responder;
  Scheme scheme = Scheme::kSingleSided;
  std::int64_t tx1 = 0, rx1 = 0, tx2 = 0, rx2 = 0;
  std::optional<std::int64_t> tx3, rx3;
};

/// One received broadcast: `rx` heard `tx`'s message number `seq`, sent at `tx_ticks` on the
/// sender's clock and received at `rx_ticks` on the receiver's clock. `payload` keeps any extra
/// numeric fields the protocol carries (for example the master timestamps a DTDoA anchor relays).
struct RxRecord {
  double t = 0;
  std::string rx;
  std::string tx;
  std::int64_t seq = 0;
  std::int64_t tx_ticks = 0;
  std::int64_t rx_ticks = 0;
  RxPayload payload;
};

/// A range difference: ddiff_m = d(tag, anchor_b) - d(tag, anchor_a).
struct TdoaRecord {
  double t = 0;
  std::string tag;
  std::string anchor_a;
  std::string anchor_b;
  double ddiff_m = 0;
  std::optional<double> sigma_m;
  std::optional<std::int64_t> seq;  ///< the device's round number, where it reports one
};

/// A channel impulse response: complex taps (`re`, `im`) or magnitudes only (`mag`).
struct CirRecord {
  double t = 0;
  std::string tx;
  std::string rx;
  double fp_index = 0;
  std::vector<double> re, im, mag;
  std::optional<std::int64_t> rxpacc;
};

/// Inertial sample.
struct ImuRecord {
  double t = 0;
  std::string id;
  std::array<double, 3> acc_mps2{};
  std::array<double, 3> gyro_rps{};
  std::optional<std::array<double, 3>> mag_ut;
};

/// Ground truth of a device.
struct TruthRecord {
  double t = 0;
  std::string id;
  double x = 0, y = 0, z = 0;
  std::optional<double> yaw_rad;
};

/// A position fix with its covariance (record order xx, xy, xz, yy, yz, zz) and solver status
/// (the names of uwb::to_string(SolveStatus)).
struct PositionRecord {
  double t = 0;
  std::string id;
  double x = 0, y = 0, z = 0;
  CovUpper cov = CovUpper::Zero();
  std::string status = "ok";
  int n_used = 0;
  std::optional<double> pdop;
};

using Record = std::variant<RangeRecord, TwrRecord, RxRecord, TdoaRecord, CirRecord, ImuRecord,
                            TruthRecord, PositionRecord>;

/// The `type` string of a record ("range", "twr", ...).
std::string_view record_type(const Record& r) noexcept;

/// The `t` of any record.
double record_time(const Record& r) noexcept;

/// All type names, in the order of the variant.
inline constexpr std::array<std::string_view, 8> kRecordTypes = {
    "range", "twr", "rx", "tdoa", "cir", "imu", "truth", "position"};

/// One anchor of a site file.
struct Anchor {
  std::string id;
  Vec3 p_world = Vec3::Zero();
  std::optional<std::string> role;
  std::optional<double> bias_m;            ///< constant range bias to subtract [m]
  std::optional<double> sigma_m;           ///< range noise of this anchor [m]
  std::optional<double> antenna_delay_s;   ///< antenna delay [s]
};

/// A site: the anchors, in file order, ids unique.
struct Site {
  std::vector<Anchor> anchors;
  /// Index of the anchor with `id`, or -1.
  int find(std::string_view id) const noexcept;
};

}  // namespace uwb
