// ClockTracker (thesis eqs. (2.35)-(2.38) over a window): the relative rate and the mapping of
// stamps recovered from synthetic stamp pairs, through counter wraps of 40 and 32 bits, and
// duplicates, stale stamps, jumps and long gaps detected and counted.
#include "uwb/sync/clock_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "uwb/core/constants.hpp"
#include "uwb/core/random.hpp"

namespace uwb::sync {
namespace {

// Remote clock = true time; local = offset + rate * remote, both in ticks, wrapped to `bits`.
struct Clocks {
  double rate = 1 + 7e-6;
  double offset_ticks = 3.3e11;
  int bits = 40;
  std::int64_t wrap(double ticks) const {
    const double m = std::ldexp(1.0, bits);
    double w = std::fmod(std::floor(ticks), m);
    if (w < 0) w += m;
    return static_cast<std::int64_t>(w);
  }
  std::int64_t remote(double t_s) const { return wrap(t_s / kDwTick_s); }
  std::int64_t local(double t_s) const { return wrap(offset_ticks + rate * t_s / kDwTick_s); }
  /// The stamps of an event at t_s, each with its own jitter of `jitter_ticks` sd (remote
  /// unwrapped, from 0).
  std::pair<std::int64_t, std::int64_t> jittered(double t_s, uwb::Rng& rng,
                                                 double jitter_ticks) const {
    const auto r =
        static_cast<std::int64_t>(std::llround(t_s / kDwTick_s + jitter_ticks * rng.normal()));
    return {r, local(t_s) + std::llround(jitter_ticks * rng.normal())};
  }
};

TEST(ClockTracker, RecoversRateAndMapsStampsThroughWraps) {
  for (int bits : {40, 32}) {
    Clocks c;
    c.bits = bits;
    ClockTracker tr(ClockTrackerOptions{.bits = bits, .window_s = 0.5});
    // 18 ms cycles for 40 s: crosses two 40-bit wraps, hundreds of 32-bit ones.
    for (int k = 0; k < 2200; ++k) {
      const double t = 0.018 * k + 16.0;
      ASSERT_TRUE(tr.add(c.remote(t), c.local(t)));
      if (k < 2) continue;
      EXPECT_NEAR(tr.rate(), c.rate, 1e-9) << "bits " << bits << " k " << k;
      // A local event 5 ms after this message: 5 ms of remote time (to a tick of rounding).
      const double since = tr.remote_since(c.remote(t), c.local(t + 0.005));
      EXPECT_NEAR(since * kDwTick_s, 0.005, 3 * kDwTick_s);
    }
    EXPECT_EQ(tr.counters().jumps, 0u);
    EXPECT_EQ(tr.counters().gaps, 0u);
  }
}

constexpr double kJitter_ticks = 0.45e-9 / kDwTick_s;  // the DW1000's 0.45 ns stamp jitter

TEST(ClockTracker, WindowAveragesJitter) {
  const std::uint64_t seed = 11;
  SCOPED_TRACE("seed " + std::to_string(seed));
  uwb::Rng rng(seed);
  Clocks c;
  ClockTracker two(ClockTrackerOptions{.window_s = 0});
  ClockTracker wide(ClockTrackerOptions{.window_s = 1.0});
  double e2_two = 0, e2_wide = 0;
  int n = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.018 * k;
    const auto [r, l] = c.jittered(t, rng, kJitter_ticks);
    two.add(r, l);
    wide.add(r, l);
    if (k > 100) {
      e2_two += std::pow(two.rate() - c.rate, 2);
      e2_wide += std::pow(wide.rate() - c.rate, 2);
      ++n;
    }
  }
  // Two messages 18 ms apart: sigma_beta = sqrt(2 (s^2 + s^2)) / Delta = 0.05 ppm (2.35);
  // a 1 s window of ~56 messages is several times better.
  const double sd_two = std::sqrt(e2_two / n), sd_wide = std::sqrt(e2_wide / n);
  EXPECT_NEAR(sd_two, 2 * 0.45e-9 / 0.018, 0.2 * 2 * 0.45e-9 / 0.018);
  EXPECT_LT(sd_wide, sd_two / 5);
}

// The window is held in the tracker up to 64 pairs and on the heap beyond: a 4 s window of
// pairs 18 ms apart (223 pairs) fits the same rate as the least squares over those pairs, and
// copies and moves taken inline and on the heap go on exactly as the original does.
TEST(ClockTracker, AWindowBeyondTheInlineRingGrowsAndCopiesAndMovesGoOnTheSame) {
  const std::uint64_t seed = 5;
  SCOPED_TRACE("seed " + std::to_string(seed));
  uwb::Rng rng(seed);
  Clocks c;
  const ClockTrackerOptions opts{.window_s = 4.0};
  ClockTracker tr(opts);
  std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
  ClockTracker inline_copy(opts), heap_copy(opts), inline_moved(opts), heap_moved(opts);
  for (int k = 0; k < 400; ++k) {
    const double t = 0.018 * k;
    const auto [r, l] = c.jittered(t, rng, kJitter_ticks);
    pairs.emplace_back(r, l);
    ASSERT_TRUE(tr.add(r, l));
    if (k == 30) {  // 31 pairs: inline
      inline_copy = tr;
      ClockTracker tmp(tr);
      inline_moved = std::move(tmp);
    }
    if (k == 150) {  // 151 pairs: on the heap
      heap_copy = tr;
      ClockTracker tmp(tr);
      heap_moved = std::move(tmp);
    }
    for (ClockTracker* other : {&inline_copy, &inline_moved}) {
      if (k <= 30) continue;
      ASSERT_TRUE(other->add(r, l));
      ASSERT_EQ(other->rate(), tr.rate()) << "k " << k;
      ASSERT_EQ(other->span_s(), tr.span_s()) << "k " << k;
    }
    for (ClockTracker* other : {&heap_copy, &heap_moved}) {
      if (k <= 150) continue;
      ASSERT_TRUE(other->add(r, l));
      ASSERT_EQ(other->rate(), tr.rate()) << "k " << k;
      ASSERT_EQ(other->span_s(), tr.span_s()) << "k " << k;
    }
  }
  // The least squares over the window's pairs (remote time within 4 s of the newest).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  const double x_last = static_cast<double>(pairs.back().first - pairs.front().first);
  for (const auto& [r, l] : pairs) {
    const double x = static_cast<double>(r - pairs.front().first);
    if (x_last - x > opts.window_s / kDwTick_s) continue;
    const double y = static_cast<double>(l - pairs.front().second);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
    ++n;
  }
  EXPECT_GT(n, 200);
  const double rate = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(tr.rate(), rate, 1e-12);
  EXPECT_NEAR(tr.span_s(), 0.018 * (n - 1), 1e-6);
}

TEST(ClockTracker, DuplicatesStaleJumpsAndGapsAreCountedAndRecovered) {
  Clocks c;
  ClockTracker tr;
  for (int k = 0; k < 10; ++k) tr.add(c.remote(0.018 * k), c.local(0.018 * k));
  EXPECT_FALSE(tr.add(c.remote(0.018 * 9), c.local(0.018 * 9)));  // duplicate
  EXPECT_FALSE(tr.add(c.remote(0.018 * 5), c.local(0.018 * 5)));  // stale
  EXPECT_EQ(tr.counters().duplicates, 1u);
  EXPECT_EQ(tr.counters().stale, 1u);
  // The local clock jumps by 1 ms (a reboot): the fit restarts and recovers in two messages.
  c.offset_ticks += 1e-3 / kDwTick_s;
  for (int k = 10; k < 20; ++k) tr.add(c.remote(0.018 * k), c.local(0.018 * k));
  EXPECT_EQ(tr.counters().jumps, 1u);
  EXPECT_NEAR(tr.rate(), c.rate, 1e-9);
  // Five seconds of silence: restart, counted as a gap.
  for (int k = 0; k < 5; ++k) tr.add(c.remote(6.0 + 0.018 * k), c.local(6.0 + 0.018 * k));
  EXPECT_EQ(tr.counters().gaps, 1u);
  EXPECT_TRUE(tr.ready());
  EXPECT_NEAR(tr.rate(), c.rate, 1e-9);
}

}  // namespace
}  // namespace uwb::sync
