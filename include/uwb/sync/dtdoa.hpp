/// @file dtdoa.hpp
/// DTDoA with unbounded scalability (thesis 2.5): the pipeline a listening tag runs on the
/// `rx` records it hears, needing nothing from the infrastructure but the broadcasts.
///
/// Each cycle the master sends two frames and anchor k two frames after it (uwb::sim's
/// DtdoaProtocol; real firmware alike). Every anchor frame relays the anchor's stamps of the
/// master's frames (payload m_seq, m_tx1, m_rx1, m_tx2, m_rx2). From these the tag:
///  1. tracks each anchor's clock against the master's (ClockTracker on (master TX, anchor RX)
///     pairs, the anchor-master synchronisation of eqs. (2.35)-(2.38)), and converts the
///     anchor's TX stamps to master time, adding the known master-anchor flight (2.40);
///  2. tracks its own clock against the master's from the master's frames it hears (the tag
///     rate v_m of eq. (2.42));
///  3. forms the DTDoA of eq. (2.46): c [ (tau_T(anchor frame) - tau_T(master frame)) / v_m
///     - (t_anchor - t_master in master time) ] = d(tag, anchor) - d(tag, master), i.e. the
///     protocol-induced interval g* of (2.44) removed - one `tdoa` record per anchor and cycle
///     (both frames averaged);
///     When the tag missed the master's frames, an anchor heard in the cycle is the reference
///     instead (its TX in master time is known through its clock fit);
///  4. solves the cycle's differences with the shared TDoA solver (solve::solve_tdoa) and
///     writes a `position` record, unless the fix is implausible (gates below).
/// Packet loss, late joiners, reboots and clock jumps, stale or duplicated frames and counter
/// wraps are detected, counted (DtdoaCounters) and recovered from.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/core/status.hpp"
#include "uwb/filter/fix_tracker.hpp"
#include "uwb/solve/problem.hpp"
#include "uwb/sync/clock_tracker.hpp"

namespace uwb::sync {

/// The optional tracking filter over a tag's fixes (uwb::filter::FixTracker: a linear Kalman
/// filter with the constant-velocity model, each fix a position measurement with the fix's own
/// covariance, the filter's chi-square gate and re-open rule); off by default.
struct DtdoaTracking : filter::FixTrackerOptions {
  bool enabled = false;
};

struct DtdoaOptions {
  std::string master;                 ///< the master's id (default: the site anchor with role master)
  ClockTrackerOptions anchor_sync;    ///< anchor vs master, from the relayed stamps
  ClockTrackerOptions tag_sync;       ///< tag vs master, from the master's frames
  /// A clock fit is used once its pairs span this long: a rate from two frames 1.1 ms apart
  /// is off by a tick / 1.1 ms = 1.4e-8, i.e. 6 cm over a 15 ms cycle, before any jitter.
  double min_sync_span_s = 0.05;
  /// Sigma of one node's arrival from one frame [m]: the node's TX stamp, the tag's RX stamp
  /// (sigma_eta 0.45 ns each, thesis 2.5.2: c sigma_eta = 0.135 m) and the channel's
  /// first-path error of the reception (4.5 cm per reception: the DWM1001 line-of-sight fit of
  /// model/channel_defaults.hpp, which the simulator's default channel draws):
  /// sqrt(2 (0.135)^2 + 0.045^2) = 0.196 m. A clock fit's pair is the same three errors (a TX
  /// stamp, an RX stamp, a reception), so this is also the sigma of one pair's residual in the
  /// anchor-master and tag-master fits. The variance of a node's arrival in a cycle is then
  /// (thesis 2.5.1, eqs. (2.40)-(2.46) for our estimator, dtdoa_uncertainty.hpp):
  ///     sigma_m^2 / P                         its P = 1 or 2 frames averaged (stamps, channel)
  ///   + sigma_m^2 (1/n + (x - x_bar)^2/S_xx)  the anchor-master fit's prediction at its TX
  ///                                           (ClockTracker::prediction_factor; not the master)
  ///   + sigma_m^2 I^2 / S_xx                  the tag-master rate over its RX interval I
  /// and a difference's is the sum of its two nodes' (the reference's shared, as the solver's
  /// noise model has it). The fix's covariance is the solver's (J^T C^-1 J)^-1 with these.
  double sigma_m = 0.196;
  /// Take sigma_m from the clock fits as the channel really behaves: a fit's pair has the
  /// composition of one frame's arrival, and each new pair's residual against the fit before
  /// it measures that variance (ClockTracker::residual_var_ticks2, the last ~64 pairs). The tag's
  /// own fit (master frames at the tag: the master's TX stamp, the tag's RX stamp, the
  /// master-tag channel) then gives every arrival's frame variance and each anchor's fit its
  /// own prediction's; sigma_m is the value until a fit has 16 residuals, and the unit of the
  /// PDoP. Off: sigma_m always.
  bool measured_sigma = true;
  /// Sigma [m] of the bias every anchor's clock fit carries alike: the first-path delay of the
  /// anchor's receptions of the master's frames beyond the known master-anchor flight (2.34),
  /// which makes each anchor's TX in master time early by it, so every anchor's arrival late by
  /// it against the master's. Common to all anchors, it is no noise to average and no offset
  /// the position can absorb; modelled as an error of that sigma on the master's arrival (the
  /// same covariance for the differences, whichever node is the reference). Default: the
  /// line-of-sight range bias of uncalibrated DWM1001 modules (9.3 cm at short range,
  /// model/channel_defaults.hpp); 0 for anchors whose antenna delays are calibrated.
  double sigma_sync_bias_m = 0.09;
  /// Sigma of the part of the channel's first-path bias that grows with distance, per metre
  /// of a reception (b1 of beta(rho) = b0 + b1 rho, thesis eq. (3.2)): it differs from anchor
  /// to anchor, so it enters each node's arrival, (b1 rho)^2 for the tag's reception at the
  /// distance from the last fix and for the anchor's reception of the master's frames at their
  /// known distance. Default: the DWM1001 line-of-sight fit's 4.2 mm/m
  /// (model/channel_defaults.hpp); 0 turns it off.
  double sigma_bias_per_m = 0.0042;
  /// False-alarm rate of the fix's consistency test: a fix whose whitened residual
  /// chi-square (the solver's cost, n_used - dim degrees of freedom) is above the chi-square
  /// quantile of 1 - consistency_alpha has status kInconsistent: written flagged, not `ok`, and
  /// neither the tag's last fix (start, speed gate) nor a measurement of the tracking filter.
  /// A consistent fix is flagged with this probability. 0 turns the test off.
  double consistency_alpha = 1e-3;
  /// dim, known height, iterations. The step tolerance defaults to 0.1 mm, not the solver's
  /// 1 nm: a DW1000 tick is 4.7 mm of light, and Newton's last step squares the error. In
  /// uwb_dtdoa_rate (200 tags, 5 s) the fixes are then within 0.3 um of those solved to a 1 nm
  /// step, with 1.3 solver iterations fewer per fix. A 1 mm step moved a few fixes by metres
  /// (a slightly different fix starts the next solve in another basin) and, with that fixed,
  /// let a degenerate three-difference cycle stop early enough to pass the gates (benchmarks.md).
  solve::Options solver{.step_tolerance_m = 1e-4};
  int min_differences = 3;            ///< fewer in a cycle: no fix (needs dim differences at least)
  double max_speed_mps = 10;          ///< a fix implying more since the last one is rejected
  double max_rms_residual = 4;        ///< whitened RMS residual above this: rejected
  /// A fix whose PDoP (sqrt(trace cov) / sigma_m) is above this is rejected: near a degenerate
  /// geometry (three differences in 3-D, the anchors nearly coplanar with the tag) the solve can
  /// stop metres off with a covariance that says so, and the speed gate, widened by that
  /// covariance, would let it through.
  double max_pdop = 100;
  /// 3-D fixes more than this below the lowest or above the highest anchor are rejected (the
  /// mirror branch of a TDoA solution under a flat array lands metres below the floor).
  double max_z_outside_m = 2.5;
  DtdoaTracking track;                ///< the optional constant-velocity tracking filter
  bool emit_tdoa = true;              ///< also write the `tdoa` records

  /// Empty when valid for `site`, otherwise "field: rule" (the master must exist in the site).
  std::string validate(const Site& site) const;
};

/// The gate that rejected a fix (DtdoaOptions' gates; counted in DtdoaCounters::rejected_*).
enum class DtdoaReject : unsigned char { kStatus, kResidual, kPdop, kHeight, kSpeed };

struct DtdoaCounters {
  std::uint64_t frames = 0;           ///< rx records taken
  std::uint64_t cycles = 0;           ///< cycles closed
  std::uint64_t differences = 0;      ///< tdoa measurements formed
  std::uint64_t fixes = 0;            ///< position records written
  std::uint64_t too_few = 0;          ///< cycles with fewer than min_differences
  std::uint64_t no_sync = 0;          ///< anchor frames dropped: its clock not yet tracked
  std::uint64_t no_master = 0;        ///< cycles without the master's frame at the tag (an
                                      ///< anchor is the reference then)
  std::uint64_t unknown_sender = 0;   ///< frames from an id not in the site
  std::uint64_t duplicates = 0;       ///< a (sender, seq) seen twice in a cycle
  std::uint64_t stale = 0;            ///< frames of a cycle already closed
  std::uint64_t clock_resets = 0;     ///< clock trackers restarted (jump, reboot, long gap)
  std::uint64_t rejected_fixes = 0;   ///< solver status not ok, residual, height or speed gate
  /// rejected_fixes by the gate that rejected them (DtdoaReject; they sum to rejected_fixes):
  std::uint64_t rejected_status = 0;    ///< the solver's status not kOk
  std::uint64_t rejected_residual = 0;  ///< whitened RMS residual above max_rms_residual
  std::uint64_t rejected_pdop = 0;      ///< PDoP above max_pdop
  std::uint64_t rejected_height = 0;    ///< (3-D) beyond max_z_outside_m of the anchors' heights
  std::uint64_t rejected_speed = 0;     ///< farther from the last fix than max_speed_mps allows
  std::uint64_t inconsistent = 0;     ///< fixes written with status kInconsistent (of `fixes`)
  std::uint64_t cold_starts = 0;      ///< fixes recovered by a closed-form start after the
                                      ///< warm-started solve failed the gates
  std::uint64_t track_gated = 0;      ///< fixes the tracking filter's gate held out
  std::uint64_t track_reopened = 0;   ///< ... and re-opens after a run of them (a true jump)
  std::uint64_t track_restarts = 0;   ///< filter restarts after a gap of more than max_gap_s
  void add(const DtdoaCounters& o);
};

/// One received broadcast as the pipeline needs it: decoded once from an `rx` record (the
/// sender as a site index, the stamps, the relayed master stamps), so a tag's hot path does no
/// string or map lookups.
struct DtdoaFrame {
  int tx = -1;                  ///< the sender's index in the site (-1: not a site anchor)
  double t = 0;
  std::int64_t seq = 0, tx_ticks = 0, rx_ticks = 0;
  bool relay = false;           ///< m_seq, m_tx1, m_rx1 present
  bool relay2 = false;          ///< m_tx2, m_rx2 present too
  std::int64_t m_seq = 0, m_tx1 = 0, m_rx1 = 0, m_tx2 = 0, m_rx2 = 0;
};

/// Decodes an rx record against `site`.
DtdoaFrame decode_frame(const RxRecord& r, const Site& site);
/// The same with the sender's site index already known (-1: not a site anchor).
DtdoaFrame decode_frame(const RxRecord& r, int tx_index);

/// A fix of the fast path (no strings): what a `position` record carries, by value.
struct DtdoaFix {
  double t = 0;                   ///< the cycle's first frame heard [s, stream time]
  Vec3 p_world = Vec3::Zero();    ///< in 2-D: z = the known height
  Mat3 cov = Mat3::Zero();        ///< [m^2]; unsolved rows / columns zero
  /// kOk, or kInconsistent: the residuals failed the consistency test (consistency_alpha)
  SolveStatus status = SolveStatus::kOk;
  int n_used = 0;                 ///< differences solved
  int iterations = 0;             ///< solver iterations
  double pdop = 0;                ///< sqrt(trace cov) / sigma_m (thesis eq. (3.8))
  /// With DtdoaOptions::track: the filter's estimate after this fix (else false and zeros).
  bool tracked = false;
  Vec3 p_track = Vec3::Zero();    ///< in 2-D: z = the known height
  Mat3 cov_track = Mat3::Zero();  ///< position covariance of the estimate [m^2]
  Vec3 v_track = Vec3::Zero();    ///< velocity [m/s]
  filter::UpdateStatus track_status = filter::UpdateStatus::kAccepted;  ///< of this fix's update
};

/// One eq. (2.46) difference of a closed cycle: d(tag, anchor b) - d(tag, anchor a), by site
/// index (a is the cycle's reference).
struct DtdoaDifference {
  double t = 0;                   ///< the first frame of anchor b heard in the cycle [s]
  int anchor_a = -1, anchor_b = -1;
  double ddiff_m = 0;
  double sigma_m = 0;
};

/// What a push did: nothing yet, closed a cycle without an accepted fix, or with one.
enum class DtdoaEvent : unsigned char { kNone, kCycle, kFix };

/// The anchor-master clock fits (eqs. (2.35)-(2.38)) from the stamps the anchors relay: one
/// ClockTracker per site anchor. Every tag of a site hears the same relays, so the tags of one
/// DtdoaEngine share one of these and each relay is fitted once, not once per tag; a tag on its
/// own (its firmware) keeps its own. Opaque: made by make_anchor_clocks and handed to the tags
/// that share it.
class DtdoaAnchorClocks;

/// Clock fits for `anchors` site anchors, to share between the tags of one site and options
/// (the DtdoaTag constructors' `anchor_clocks`).
std::shared_ptr<DtdoaAnchorClocks> make_anchor_clocks(std::size_t anchors, const ClockTrackerOptions& opts);

namespace detail {
class TagArena;            // a DtdoaEngine's storage for its tags' state (src/sync/dtdoa_internal.hpp)
struct DtdoaEngineAccess;  // the benchmark's access to an engine (the same header)
}  // namespace detail

/// The pipeline of one tag. Feed it the rx records it received (r.rx == its id), in time order.
class DtdoaTag {
 public:
  /// `anchor_clocks`: fits shared with other tags of the same site and options (DtdoaEngine),
  /// or none for the tag's own.
  DtdoaTag(std::string id, const Site& site, const DtdoaOptions& opts,
           std::shared_ptr<DtdoaAnchorClocks> anchor_clocks = nullptr);
  /// The same with the site shared (by the tags of one server: a tag then holds only its own
  /// state, a few kB).
  DtdoaTag(std::string id, std::shared_ptr<const Site> site, const DtdoaOptions& opts,
           std::shared_ptr<DtdoaAnchorClocks> anchor_clocks = nullptr);
  /// The same with the options shared too (DtdoaEngine's tags: a server's tags then read one
  /// copy, which stays in cache; null: the defaults).
  DtdoaTag(std::string id, std::shared_ptr<const Site> site, std::shared_ptr<const DtdoaOptions> opts,
           std::shared_ptr<DtdoaAnchorClocks> anchor_clocks = nullptr);
  ~DtdoaTag();
  DtdoaTag(DtdoaTag&&) noexcept;
  DtdoaTag& operator=(DtdoaTag&&) noexcept;
  /// Appends any tdoa / position records that complete with this frame.
  void push(const RxRecord& r, std::vector<Record>& out);
  /// The same for a frame already decoded against this tag's site (decode_frame).
  void push(const DtdoaFrame& f, std::vector<Record>& out);
  /// Closes the open cycle.
  void flush(std::vector<Record>& out);

  /// The fast path, with no records built: on kFix the fix of the cycle this frame closed is
  /// in `fix`; on kCycle or kFix that cycle's differences are in differences() until the next
  /// cycle closes. Options::emit_tdoa does not apply (the differences are always kept).
  DtdoaEvent push(const DtdoaFrame& f, DtdoaFix& fix);
  /// Closes the open cycle (fast path).
  DtdoaEvent flush(DtdoaFix& fix);
  /// The differences of the cycle closed last.
  std::span<const DtdoaDifference> differences() const noexcept;
  const DtdoaCounters& counters() const noexcept;
  const std::string& id() const noexcept;

 private:
  friend class DtdoaEngine;  // routes its records to Impl in one call; builds its tags in its arena
  struct Impl;
  /// Deletes a tag's state, or (a DtdoaEngine's tag) only destroys it: its arena holds the memory.
  struct ImplDelete {
    bool owned;
    void operator()(Impl* p) const noexcept;
  };
  DtdoaTag(std::string id, std::shared_ptr<const Site> site, std::shared_ptr<const DtdoaOptions> opts,
           std::shared_ptr<DtdoaAnchorClocks> anchor_clocks, detail::TagArena& arena);
  std::unique_ptr<Impl, ImplDelete> impl_;
};

/// Every tag of a stream: routes rx records received by tags (not by site anchors) to one
/// DtdoaTag each, created on first sight (its state in the engine's arena, detail::TagArena,
/// after the tags created before it); other records are ignored.
class DtdoaEngine {
 public:
  DtdoaEngine(const Site& site, DtdoaOptions opts);
  ~DtdoaEngine();
  DtdoaEngine(DtdoaEngine&&) noexcept;
  DtdoaEngine& operator=(DtdoaEngine&&) noexcept;
  void push(const Record& r, std::vector<Record>& out);
  void flush(std::vector<Record>& out);
  DtdoaCounters totals() const;
  std::size_t tag_count() const noexcept;
  /// Per-tag counters, by tag id.
  std::map<std::string, DtdoaCounters> per_tag() const;

 private:
  friend struct detail::DtdoaEngineAccess;
  struct Impl;  // the tags, their arena and the routing by receiver id (dtdoa.cpp)
  std::unique_ptr<Impl> impl_;
};

/// Throws std::invalid_argument with opts.validate(site) when that is not empty (what the
/// DtdoaTag and DtdoaEngine constructors do).
void validate(const DtdoaOptions& opts, const Site& site);

}  // namespace uwb::sync
