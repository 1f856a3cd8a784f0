/// @file scalability.hpp
/// The table of `uwbkit study scalability` (thesis 2.5, why DTDoA scales): per-tag update rate
/// and channel occupancy against the number of tags N = 1 ... 10^6 for DTDoA, UTDoA (pure
/// ALOHA) and TWR on one site and one PHY (capacity.hpp has the laws and counters). Each scheme
/// runs in the discrete-event simulator with full decoding (every reception drawn, every overlap
/// resolved at every receiver) for N up to `max_sim_tags`, and follows its analytic law beyond.
///
/// The default site is the thesis lab (scenarios/lab-2.5.yaml: master + 5 anchors in a 12 x 9 x
/// 3 m room) with the "ideal" channel, so frames are lost only by collisions (capture 6 dB).
/// Assumed where the thesis leaves it open: tags uniform in the room at 0.5-2.0 m (seeded); the
/// master counts as a sixth receiver for UTDoA and TWR; reply delay 300 us (a DW1000 firmware
/// turnaround).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/core/types.hpp"
#include "uwb/sim/capacity.hpp"

namespace uwb::sim {

/// The thesis lab of scenarios/lab-2.5.yaml: the master "M" first, then A1..A5.
Site thesis_lab_site();

struct ScalabilityOptions {
  PhyConfig phy;                       ///< default: 6.8 Mb/s, PRF 64 MHz, 128-symbol preamble
  double blink_rate_hz = 10;           ///< UTDoA blink rate per tag [Hz]
  Site site = thesis_lab_site();       ///< the infrastructure, the DTDoA master first
  Box room{Vec3(0, 0, 0), Vec3(12, 9, 3)};
  double tag_margin_m = 0.5;           ///< tags at least this far inside the room's walls
  double tag_z_min_m = 0.5, tag_z_max_m = 2.0;
  int max_sim_tags = 10000;            ///< simulate N = 1, 3, 10, ... up to this (>= 1)
  double max_tags = 1e6;               ///< the analytic rows go up to this N
  std::uint64_t seed = 1;              ///< tag positions and every run
};

/// Throws std::invalid_argument naming the field.
void validate(const ScalabilityOptions& o);

/// The schedules ScalabilityOptions implies (capacity.hpp), with the room's diagonal as the
/// longest flight.
CapacitySetup make_capacity_setup(const ScalabilityOptions& o);

/// One row: one N and scheme. The measured fields are NaN where not simulated (and the UTDoA-only
/// ones for the other schemes).
struct ScalabilityRow {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double n_tags = 0;
  AccessScheme scheme = AccessScheme::kDtdoa;
  bool simulated = false;
  double duration_s = 0;                 ///< simulated time (0 when not simulated)
  double rate_hz = kNaN;                 ///< mean per-tag rate (UTDoA: >= 4 receivers, capture)
  double min_tag_rate_hz = kNaN;         ///< the worst tag's
  double rate_all_hz = kNaN;             ///< UTDoA: heard by all receivers
  double rate_nocapture_hz = kNaN;       ///< UTDoA: >= 4 receivers, capture disabled
  double occupancy = kNaN;               ///< measured airtime per second
  double analytic_rate_hz = 0;           ///< the law's
  double analytic_occupancy = 0;         ///< the law's
  std::uint64_t frames = 0, collisions = 0;
};

struct ScalabilityTable {
  CapacitySetup setup;
  Saturation saturation;
  std::vector<double> simulated_n;       ///< the N that were simulated
  std::vector<ScalabilityRow> rows;      ///< every N of the 1-3 grid to max_tags, by N then scheme
};

/// Called after each simulated row with its index among the simulated rows and their total.
using ScalabilityProgress =
    std::function<void(const ScalabilityRow& row, std::size_t done, std::size_t total)>;

/// The study. Deterministic for a seed.
ScalabilityTable scalability_study(const ScalabilityOptions& o,
                                   const ScalabilityProgress& progress = {});

/// One simulated row (the study's inner step): `n` tags at tag_positions(o, n)'s first n, for a
/// simulated time that shrinks with N (DTDoA 500 down to 20 whole cycles, UTDoA ~2x10^5 blinks
/// capped at 1000 s, TWR at least two whole rounds and 10 s).
ScalabilityRow simulate_scalability_point(const ScalabilityOptions& o, const CapacitySetup& setup,
                                          AccessScheme scheme, const std::vector<Vec3>& tags, int n);

/// `n` tag positions, uniform in the room inside the margin at tag_z_min_m..tag_z_max_m.
std::vector<Vec3> tag_positions(const ScalabilityOptions& o, std::size_t n);

/// 1, 3, 10, 30, ... up to `max`, and `max` itself.
std::vector<double> one_three_steps(double max);

}  // namespace uwb::sim
