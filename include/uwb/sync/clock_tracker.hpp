/// @file clock_tracker.hpp
/// The affine relation between two radio clocks from pairs of stamps of the same events: a
/// remote clock (the DTDoA master) stamps a transmission, a local clock (an anchor or a tag)
/// stamps its reception. Thesis eqs. (2.35)-(2.38): the relative rate v = d(local)/d(remote)
/// from two messages Delta apart (2.35), the relative offset (2.36)-(2.37), averaged over the
/// messages (2.38); here the same estimates are taken by least squares over a sliding window
/// of messages (window_s = 0 keeps the thesis's last two), which is (2.35)/(2.38) when the
/// window holds two and averages the jitter down when it holds more.
///
/// Stamps are raw DW1000 ticks on a counter of `bits` (40, or 32 on air) that wraps; the
/// tracker unwraps them. It detects and recovers from what real networks do: a duplicated or
/// stale message (remote time not advancing) is dropped; a gap longer than half a wrap, or a
/// pair off the fit by more than `jump_tol_ticks` (a clock that jumped, a device that
/// rebooted), restarts the fit. Each event is counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "uwb/core/ticks.hpp"

namespace uwb::sync {

struct ClockTrackerOptions {
  int bits = 40;                    ///< counter width of both stamps (40, or 32)
  double window_s = 0.5;            ///< fit over pairs this recent (remote time); 0: last two
  double jump_tol_ticks = 2000;     ///< residual that means a jump (~31 ns, 9 m of light)
  double max_gap_s = 2.0;           ///< a longer silence restarts the fit (< half a wrap)
};

struct ClockTrackerCounters {
  std::uint64_t pairs = 0;          ///< accepted
  std::uint64_t duplicates = 0;     ///< remote stamp equal to the last one
  std::uint64_t stale = 0;          ///< remote stamp older than the last one
  std::uint64_t jumps = 0;          ///< restarts on a residual over jump_tol_ticks
  std::uint64_t gaps = 0;           ///< restarts after max_gap_s of silence
};

class ClockTracker {
 public:
  explicit ClockTracker(ClockTrackerOptions opts = {});

  /// Adds one event: stamped `remote` on the remote clock and `local` on the local one.
  /// Returns false if it was dropped (duplicate, stale).
  bool add(std::int64_t remote, std::int64_t local);

  /// True once the fit holds at least two pairs.
  bool ready() const noexcept { return n_ >= 2; }
  /// Remote time spanned by the pairs of the fit [s] (the baseline of the rate estimate).
  double span_s() const noexcept { return n_ < 2 ? 0.0 : (back().x - front().x) * kDwTick_s; }
  /// Relative rate v = d(local)/d(remote) of the fit (1 when not ready).
  double rate() const noexcept { return rate_; }
  /// Local ticks of remote stamp `remote` (wrapped to `bits`), from the fit.
  double local_of(std::int64_t remote) const noexcept;
  /// Remote ticks elapsed from remote stamp `remote_ref` to the event the local clock stamped
  /// `local` (an interval, may be negative), from the fit.
  double remote_since(std::int64_t remote_ref, std::int64_t local) const noexcept {
    const double y = last_y_ + static_cast<double>(diff(local, last_local_));
    const double x_ref = last_x_ + static_cast<double>(diff(remote_ref, last_remote_));
    return (y - intercept_) * inv_rate_ - x_ref;
  }
  /// Elapsed remote ticks for an elapsed local interval of `local_ticks`.
  double remote_interval(double local_ticks) const noexcept { return local_ticks * inv_rate_; }

  /// The fit's own uncertainty, as multiples of the variance sigma^2 of one pair's residual
  /// (the jitter of its two stamps and the channel of its reception), for a least-squares line
  /// through the window's n pairs, mean remote time x_bar, S_xx = sum (x_i - x_bar)^2:
  /// the prediction at the event the local clock stamped `local` has variance
  /// sigma^2 (1/n + (x - x_bar)^2 / S_xx) (what remote_since() carries from the fit: the
  /// offset (2.37)-(2.38) and rate (2.35) errors of the thesis, for the windowed fit) ...
  /// Precondition: ready().
  double prediction_factor(std::int64_t local) const noexcept {
    const double n = static_cast<double>(n_), mx = sx_ / n;
    const double y = last_y_ + static_cast<double>(diff(local, last_local_));
    const double dx = (y - intercept_) * inv_rate_ - (mx + ref_x_);
    return (sxx_ - n * mx * mx + n * dx * dx) / (n * (sxx_ - n * mx * mx));
  }
  /// ... and the rate has variance sigma^2 / S_xx [1/ticks^2]: an interval of I ticks converted
  /// by the rate is off by I^2 sigma^2 / S_xx (the tag's rate of (2.42)). Precondition: ready().
  double rate_factor_per_tick2() const noexcept {
    const double n = static_cast<double>(n_), mx = sx_ / n;
    return 1.0 / (sxx_ - n * mx * mx);
  }
  /// sigma^2 as the pairs show it [ticks^2]: the mean square of each new pair's residual
  /// against the fit before it, r^2 / (1 + prediction factor there) (the innovation's variance
  /// is sigma^2 (1 + 1/n + (x - x_bar)^2 / S_xx)), averaged over the last ~kResidualMemory
  /// pairs (exponentially; a plain mean until then). Pairs that restarted the fit (a jump) are
  /// not in it; a restart keeps it (the stamps and the channel did not change). 0 until
  /// residual_count() > 0.
  double residual_var_ticks2() const noexcept { return res_var_; }
  /// Pairs in residual_var_ticks2() (saturates at kResidualMemory).
  int residual_count() const noexcept { return res_n_; }
  static constexpr int kResidualMemory = 64;

  const ClockTrackerCounters& counters() const noexcept { return c_; }
  void reset();

 private:
  void refit();
  std::int64_t diff(std::int64_t later, std::int64_t earlier) const noexcept {
    return signed_tick_diff(later, earlier, o_.bits);
  }

  ClockTrackerOptions o_;
  std::int64_t modulus_;
  double window_ticks_, max_gap_ticks_;  // the options in ticks
  // Window of pairs in unwrapped ticks relative to the first pair's stamps (origin).
  struct Pair {
    double x, y;  // remote, local (unwrapped, from the origin)
  };
  // The window as a ring buffer of a power-of-two capacity (grown by doubling, never shrunk):
  // front at head_, size n_. Up to kInlinePairs it is held in the tracker itself, so a tag's
  // clock is one block with the rest of the tag's state (a server's tags are many: a window on
  // the heap is one more allocation per tag, wherever the heap had room).
  static constexpr std::size_t kInlinePairs = 64;
  struct Ring {
    Ring() = default;
    Ring(const Ring& o) { *this = o; }
    Ring(Ring&& o) noexcept { *this = std::move(o); }
    Ring& operator=(const Ring& o);
    Ring& operator=(Ring&& o) noexcept;  // takes a heap ring over; the source is left empty
    Pair* data = inline_pairs;
    std::size_t cap = kInlinePairs;
    std::unique_ptr<Pair[]> heap;  // beyond kInlinePairs
    Pair inline_pairs[kInlinePairs]{};  // (zeroed: a copy reads them all)
  };
  std::size_t head_ = 0;
  const Pair& front() const noexcept { return ring_.data[head_]; }
  const Pair& back() const noexcept { return ring_.data[(head_ + static_cast<std::size_t>(n_) - 1) & (ring_.cap - 1)]; }
  void push_back(const Pair& p);
  void grow();
  void pop_front() noexcept;
  // Running sums over the window, relative to (ref_x_, ref_y_), so a refit costs O(1); they
  // are rebuilt from the window every kRebuildEvery removals to shed rounding.
  // (What add() touches fills the tracker's first four cache lines with the ring's header;
  // the origin, read by local_of() only, is after the ring.)
  double ref_x_ = 0, ref_y_ = 0, sx_ = 0, sy_ = 0, sxx_ = 0, sxy_ = 0;
  int removed_ = 0;
  int res_n_ = 0;       // residual_count()
  static constexpr int kRebuildEvery = 256;
  void rebuild_sums();
  std::int64_t last_remote_ = 0, last_local_ = 0;      // wrapped stamps of the newest pair
  double last_x_ = 0, last_y_ = 0;                     // unwrapped of the newest pair
  int n_ = 0;
  double rate_ = 1, intercept_ = 0;  // y = intercept + rate x
  double inv_rate_ = 1;              // 1 / rate_
  double res_var_ = 0;  // residual_var_ticks2()
  ClockTrackerCounters c_;
  Ring ring_;  // 1 kB, of which a pair reads the two ends
  std::int64_t origin_remote_ = 0, origin_local_ = 0;  // wrapped stamps of the origin
};

}  // namespace uwb::sync
