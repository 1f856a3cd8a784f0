#include "uwb/sync/clock_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "uwb/core/constants.hpp"
#include "uwb/core/ticks.hpp"

namespace uwb::sync {

namespace {
/// Six stamp sigmas of 1 ns: a fit spanning T seconds has a rate error below 6e-9 / T.
constexpr double kRateSigmaNumerator_ticks = 6e-9 / kDwTick_s;
/// Spans shorter than 0.1 ms count as 0.1 ms in that bound.
constexpr double kMinSpan_ticks = 1e-4 / kDwTick_s;
}  // namespace

ClockTracker::ClockTracker(ClockTrackerOptions opts)
    : o_(opts),
      modulus_(static_cast<std::int64_t>(std::uint64_t{1} << opts.bits)),
      window_ticks_(opts.window_s / kDwTick_s),
      max_gap_ticks_(opts.max_gap_s / kDwTick_s) {}

// push_back, pop_front and refit run on every pair a tracker takes (twice a DTDoA cycle for
// each tag's own clock): inline, with the ring's growth out of line.
void ClockTracker::grow() {  // full: double, re-linearised, on the heap
  const std::size_t cap = 2 * ring_.cap;
  auto grown = std::make_unique<Pair[]>(cap);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i)
    grown[i] = ring_.data[(head_ + i) & (ring_.cap - 1)];
  ring_.heap = std::move(grown);
  ring_.data = ring_.heap.get();
  ring_.cap = cap;
  head_ = 0;
}

ClockTracker::Ring& ClockTracker::Ring::operator=(const Ring& o) {
  if (this == &o) return *this;
  cap = o.cap;
  if (o.heap) {
    heap = std::make_unique<Pair[]>(cap);
    std::copy_n(o.data, cap, heap.get());
    data = heap.get();
  } else {
    heap.reset();
    std::copy_n(o.inline_pairs, kInlinePairs, inline_pairs);
    data = inline_pairs;
  }
  return *this;
}

ClockTracker::Ring& ClockTracker::Ring::operator=(Ring&& o) noexcept {
  if (this == &o) return *this;
  if (!o.heap) return *this = static_cast<const Ring&>(o);
  heap = std::move(o.heap);
  data = heap.get();
  cap = o.cap;
  o.data = o.inline_pairs;
  o.cap = kInlinePairs;
  return *this;
}

[[gnu::always_inline]] inline void ClockTracker::push_back(const Pair& p) {
  if (static_cast<std::size_t>(n_) == ring_.cap) [[unlikely]] grow();
  ring_.data[(head_ + static_cast<std::size_t>(n_)) & (ring_.cap - 1)] = p;
  ++n_;
}

[[gnu::always_inline]] inline void ClockTracker::pop_front() noexcept {
  head_ = (head_ + 1) & (ring_.cap - 1);
  --n_;
}

void ClockTracker::reset() {
  head_ = 0;
  ref_x_ = ref_y_ = sx_ = sy_ = sxx_ = sxy_ = 0;
  removed_ = 0;
  n_ = 0;
  rate_ = 1;
  inv_rate_ = 1;
  intercept_ = 0;
}

[[gnu::always_inline]] inline void ClockTracker::refit() {
  // Least squares y = intercept + rate x from the running sums (centred: var and cov).
  const double n = static_cast<double>(n_);
  const double mx = sx_ / n, my = sy_ / n;
  const double vxx = sxx_ - n * mx * mx, vxy = sxy_ - n * mx * my;
  rate_ = vxx > 0 ? vxy / vxx : 1.0;
  inv_rate_ = 1.0 / rate_;
  intercept_ = (my + ref_y_) - rate_ * (mx + ref_x_);
}

bool ClockTracker::add(std::int64_t remote, std::int64_t local) {
  if (n_ > 0) {
    const std::int64_t dr = diff(remote, last_remote_);
    if (dr == 0) {
      ++c_.duplicates;
      return false;
    }
    if (dr < 0) {
      ++c_.stale;
      return false;
    }
    if (static_cast<double>(dr) > max_gap_ticks_) {
      ++c_.gaps;
      reset();
    }
  }
  if (n_ == 0) {
    origin_remote_ = remote;
    origin_local_ = local;
    last_remote_ = remote;
    last_local_ = local;
    last_x_ = last_y_ = 0;
    push_back({0, 0});
    ++c_.pairs;
    return true;
  }
  const double x = last_x_ + static_cast<double>(diff(remote, last_remote_));
  const double y = last_y_ + static_cast<double>(diff(local, last_local_));
  // A pair off the current fit by more than the tolerance: the local clock jumped (or the
  // device rebooted). Start over from this pair.
  // The tolerance grows with the extrapolation: a fit over a short span has a rate error of
  // about sigma_stamp / span (1 ns / 1.1 ms ~ 1 ppm for the first two frames), so a pair
  // after a gap is judged against that, not against the tolerance of a settled fit.
  // |residual| > jump_tol + k |x - x_last| / span, multiplied out (span > 0): no division.
  const double span_ticks = std::max(back().x - front().x, kMinSpan_ticks);
  const double innovation = y - (intercept_ + rate_ * x);
  if (n_ >= 2 && (std::abs(innovation) - o_.jump_tol_ticks) * span_ticks >
                     kRateSigmaNumerator_ticks * std::abs(x - back().x)) {
    ++c_.jumps;
    reset();
    return add(remote, local);
  }
  if (n_ >= 3) {
    // The innovation against the line through the n >= 3 pairs before it, normalised by its
    // variance factor 1 + 1/n + dx^2/S_xx = (n S_xx + S_xx + n dx^2) / (n S_xx).
    const double n = static_cast<double>(n_), mx = sx_ / n;
    const double vxx = sxx_ - n * mx * mx, dx = x - (mx + ref_x_);
    const double r2 = innovation * innovation * (n * vxx) / (n * vxx + vxx + n * dx * dx);
    double w = 1.0 / kResidualMemory;
    if (res_n_ < kResidualMemory) w = 1.0 / ++res_n_;
    if (std::isfinite(r2)) res_var_ += (r2 - res_var_) * w;
  }
  last_remote_ = remote;
  last_local_ = local;
  last_x_ = x;
  last_y_ = y;
  push_back({x, y});
  {
    const double dx = x - ref_x_, dy = y - ref_y_;
    sx_ += dx;
    sy_ += dy;
    sxx_ += dx * dx;
    sxy_ += dx * dy;
  }
  // Keep the window: the last two pairs (window_s == 0) or those within window_s of the newest.
  while (n_ > 2 && (o_.window_s <= 0 || back().x - front().x > window_ticks_)) {
    const double dx = front().x - ref_x_, dy = front().y - ref_y_;
    sx_ -= dx;
    sy_ -= dy;
    sxx_ -= dx * dx;
    sxy_ -= dx * dy;
    pop_front();
    if (++removed_ >= kRebuildEvery) rebuild_sums();
  }
  ++c_.pairs;
  refit();
  return true;
}

void ClockTracker::rebuild_sums() {
  removed_ = 0;
  ref_x_ = n_ == 0 ? 0 : front().x;
  ref_y_ = n_ == 0 ? 0 : front().y;
  sx_ = sy_ = sxx_ = sxy_ = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i) {
    const Pair& p = ring_.data[(head_ + i) & (ring_.cap - 1)];
    const double dx = p.x - ref_x_, dy = p.y - ref_y_;
    sx_ += dx;
    sy_ += dy;
    sxx_ += dx * dx;
    sxy_ += dx * dy;
  }
}

double ClockTracker::local_of(std::int64_t remote) const noexcept {
  const double x = last_x_ + static_cast<double>(diff(remote, last_remote_));
  const double y = intercept_ + rate_ * x;
  // Back to a wrapped local stamp.
  double w = std::fmod(static_cast<double>(origin_local_) + y, static_cast<double>(modulus_));
  if (w < 0) w += static_cast<double>(modulus_);
  return w;
}

}  // namespace uwb::sync
