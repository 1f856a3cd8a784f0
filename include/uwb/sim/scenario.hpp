/// @file scenario.hpp
/// A simulation scenario as plain data (the YAML schema of docs/scenarios.md maps onto these
/// structs one to one; `uwb::io::read_scenario` builds and validates one). Everything a run
/// needs is here, so a run is a pure function of (Scenario, seed).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/core/types.hpp"
#include "uwb/sim/airtime.hpp"
#include "uwb/sim/channel.hpp"
#include "uwb/sim/clock.hpp"
#include "uwb/sim/trajectory.hpp"

namespace uwb::sim {

/// The space: bounds (every anchor must be inside), floor height, obstacles.
struct SiteSpec {
  Box bounds{Vec3(-1e3, -1e3, -1e3), Vec3(1e3, 1e3, 1e3)};
  double floor_z = 0;
  std::vector<Obstacle> obstacles;
};

/// A moving thing that carries devices: a person, a UAV, a cart.
struct Body {
  std::string id;
  std::string kind = "person";       ///< person | uav | cart (informative; IMU noise presets)
  TrajectoryPtr trajectory;
  bool emit_imu = false;
  double imu_rate_hz = 100;
  double acc_sigma_mps2 = 0.05;      ///< white noise of each accelerometer axis
  double gyro_sigma_rps = 0.005;     ///< white noise of each gyro axis
};

enum class Role { kAnchor, kMaster, kTag };

/// A UWB radio: an anchor (fixed or on a body), the DTDoA master, or a tag.
struct Device {
  std::string id;
  Role role = Role::kTag;
  /// Where it is: its own trajectory, or (when mounted) make_offset(body trajectory, offset).
  TrajectoryPtr trajectory;
  std::string body;                  ///< the body it is mounted on, empty if none
  Vec3 offset_body = Vec3::Zero();   ///< mounting offset in the body frame
  ClockParams clock;
  double antenna_delay_s = 0;        ///< uncalibrated antenna delay, added to every TX and RX
  double bias_m = 0;                 ///< extra constant range bias on every link of this device
  double sigma_m = 0;                ///< extra noise on every reception of its links (quadrature)
  bool listens = true;               ///< receives frames (and emits rx records) in broadcast modes
  bool emit_truth = true;
};

/// Two-way ranging (thesis 3.1.1, 2.2): `pairs` ranged one per slot, round robin.
struct TwrProtocol {
  enum class Scheme { kSingleSided, kDoubleSided } scheme = Scheme::kDoubleSided;
  /// (initiator, responder) ids in schedule order. Empty with `all_pairs` false: every tag with
  /// every anchor. `all_pairs`: the WAY schedule of thesis eq. (2.15) among `nodes`.
  std::vector<std::pair<std::string, std::string>> pairs;
  bool all_pairs = false;
  std::vector<std::string> nodes;    ///< all_pairs: the nodes (default: every device)
  double slot_s = 5e-3;              ///< one exchange per slot (WAY: Delta)
  double reply_s = 300e-6;           ///< responder / initiator reply delay (on their clocks)
  int on_air_bits = 40;              ///< 40, or 32 when the exchange carries truncated stamps
  int poll_bytes = 12, response_bytes = 16, final_bytes = 24;
  bool emit_twr = true;              ///< write the raw `twr` records
  bool emit_range = true;            ///< write the `range` the device computes
};

/// Uplink TDoA: tags blink, anchors timestamp (rx records at anchors). Optionally a reference
/// anchor broadcasts sync frames the other anchors timestamp too.
struct UtdoaProtocol {
  double blink_rate_hz = 1;          ///< per tag
  bool poisson = true;               ///< exponential intervals (pure ALOHA); else periodic + jitter
  double period_jitter_s = 1e-3;     ///< periodic mode: uniform jitter added to each blink
  int blink_bytes = 12;
  std::string sync_anchor;           ///< empty: no sync frames
  double sync_period_s = 0.1;
  int sync_bytes = 16;
};

/// DTDoA of thesis 2.5: each cycle the master sends two frames Delta_i apart, then anchor k
/// (k = 1..n in `order`) sends its two frames at Delta_{k,m} = k * slot_s after the master's
/// first, Delta_i apart. Anchors' frames relay their own receptions of the master's two frames.
struct DtdoaProtocol {
  std::string master;                ///< default: the device with role master
  std::vector<std::string> order;    ///< anchors in slot order (default: file order)
  double slot_s = 3e-3;              ///< Delta_{k,m} step (thesis: 3 ms)
  double pair_gap_s = 1.1e-3;        ///< Delta_i (and Delta_m) between a node's two frames
  double cycle_s = 0;                ///< 0: (n + 1) * slot_s
  int frame_bytes = 32;
};

using Protocol = std::variant<TwrProtocol, UtdoaProtocol, DtdoaProtocol>;

/// What a run writes besides the protocol's records.
struct Outputs {
  double truth_rate_hz = 10;         ///< truth of every moving device and body (0: none)
  bool cir = false;                  ///< a `cir` record per reception at `cir_receivers`
  std::vector<std::string> cir_receivers;
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 10;
  std::uint64_t seed = 1;
  SiteSpec site;
  std::vector<Body> bodies;
  std::vector<Device> devices;
  PhyConfig phy;
  ChannelParams channel;
  Protocol protocol = DtdoaProtocol{};
  Outputs outputs;

  /// Index of the device with `id`, or -1.
  int find_device(const std::string& id) const noexcept;
  int find_body(const std::string& id) const noexcept;
};

/// Cross-field checks a reader cannot do key by key (ids unique, anchors inside the bounds,
/// referenced devices exist, protocol fits its slots). Throws std::invalid_argument whose
/// message starts with the offending path, e.g. "devices[3].position: outside site.bounds".
void validate(const Scenario& s);

/// DTDoA cycle length [s]: `p.cycle_s`, or (n_anchors + 1) * slot_s when it is 0 (thesis 2.5.1:
/// the master's slot, then one slot per anchor).
double dtdoa_cycle_s(const DtdoaProtocol& p, std::size_t n_anchors);

/// The cycle length of a DTDoA scenario, with the simulator's anchor count: the protocol's
/// `order`, or every device with role anchor when the order is empty. Throws
/// std::invalid_argument ("protocol: not dtdoa") for another protocol.
double dtdoa_cycle_s(const Scenario& s);

/// What site_of does with an anchor mounted on a body.
enum class MountedAnchors {
  kMarked,   ///< kept at its t = 0 position, with role "mounted"
  kReject,   ///< std::invalid_argument naming the anchor and its body
};

/// The site the scenario's infrastructure forms, as `uwbkit simulate` writes it to site.json and
/// the DTDoA pipeline positions against: every device that is not a tag, in scenario order, at
/// its position at t = 0. The master gets role "master": for a DTDoA protocol the protocol's
/// `master`, else the device with role master (the simulator's rule); for another protocol every
/// device with role master. A mounted anchor's role is "mounted" (over "master"), or see
/// MountedAnchors. Bias, sigma and antenna delay are left unset: they are the simulated
/// channel's, not what a positioning user knows.
Site site_of(const Scenario& s, MountedAnchors mounted = MountedAnchors::kMarked);

}  // namespace uwb::sim
