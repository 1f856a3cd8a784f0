// Clock model (thesis eqs. (2.31)-(2.33)): the noise-free local time and its inverse are exact,
// timestamp jitter has the configured mean and sigma, the 40-bit counter wraps at 2^40 ticks
// (17.2 s) and 32-bit truncation at 2^32 (67.1 ms), the skew random walk grows as sqrt(t).
#include "uwb/sim/clock.hpp"

#include <gtest/gtest.h>

#include "messages.hpp"
#include "uwb/core/random.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace uwb::sim {
namespace {

constexpr std::uint64_t kSeed = 20261214;

TEST(Clock, LocalTimeIsOffsetPlusRate) {
  Clock c(ClockParams{.offset_s = 3.5, .skew_ppm = 7.0, .jitter_s = 0});
  for (double t : {0.0, 0.001, 1.0, 17.3, 3600.0}) {
    EXPECT_NEAR(c.local_s(t), 3.5 + (1 + 7e-6) * t, 1e-12 * (1 + t));
    EXPECT_NEAR(c.true_s(c.local_s(t)), t, 1e-12 * (1 + t));
  }
}

TEST(Clock, StampWithoutJitterIsTheFlooredCounter) {
  Clock c(ClockParams{.offset_s = 0.25, .skew_ppm = -4.0, .jitter_s = 0});
  Rng rng(kSeed);
  const double t = 2.0;
  const double local = 0.25 + (1 - 4e-6) * t;
  EXPECT_EQ(c.stamp(t, rng), wrap40(static_cast<std::int64_t>(std::floor(local * kDwTickFrequency_hz))));
}

TEST(Clock, JitterHasConfiguredSigma) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const double sigma = 0.45e-9;
  Clock c(ClockParams{.offset_s = 1.0, .skew_ppm = 0, .jitter_s = sigma});
  Rng rng(kSeed);
  const int n = 40000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double t = 0.5 + 1e-4 * i;  // local time stays below one 40-bit wrap (17.2 s)
    const double expected = (1.0 + t) * kDwTickFrequency_hz;  // exact local ticks, unfloored
    const double e = (static_cast<double>(c.stamp(t, rng)) + 0.5 - expected) * kDwTick_s;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  // Mean: 4 standard errors (plus the tick quantisation, uniform +-0.5 tick, already centred).
  EXPECT_NEAR(mean, 0.0, 4 * sigma / std::sqrt(n));
  // Sigma: quantisation adds tick^2/12 in quadrature; sd's standard error is sigma/sqrt(2n).
  const double expect_sd = std::sqrt(sigma * sigma + kDwTick_s * kDwTick_s / 12);
  EXPECT_NEAR(sd, expect_sd, 4 * expect_sd / std::sqrt(2.0 * n));
}

TEST(Clock, CounterWrapsEvery2To40Ticks) {
  const double wrap_s = static_cast<double>(kDwCounterModulus) * kDwTick_s;
  EXPECT_NEAR(wrap_s, 17.2074, 1e-4);
  Clock c(ClockParams{.offset_s = 0, .skew_ppm = 0, .jitter_s = 0});
  Rng rng(kSeed);
  const std::int64_t before = c.stamp(wrap_s - 1e-6, rng);
  const std::int64_t after = c.stamp(wrap_s + 1e-6, rng);
  EXPECT_GT(before, after);  // wrapped
  EXPECT_NEAR(static_cast<double>(tick_diff(after, before)) * kDwTick_s, 2e-6, 2 * kDwTick_s);
}

TEST(Clock, OnAirTruncationWrapsEvery67ms) {
  const double wrap_s = static_cast<double>(kDwOnAirModulus) * kDwTick_s;
  EXPECT_NEAR(wrap_s, 0.0672164, 1e-6);
  const std::int64_t a = wrap32(static_cast<std::int64_t>(kDwOnAirModulus) - 10);
  const std::int64_t b = wrap32(static_cast<std::int64_t>(kDwOnAirModulus) + 15);
  EXPECT_EQ(b, 15);
  EXPECT_EQ(tick_diff(b, a, 32), 25);
  // On 40 bits the same two values are far apart: the on-air width matters.
  EXPECT_EQ(tick_diff(b, a, 40), 25 - static_cast<std::int64_t>(kDwOnAirModulus) + static_cast<std::int64_t>(kDwCounterModulus));
}

// signed_tick_diff against its definition, (a - b) mod 2^bits moved into [-2^(bits-1),
// 2^(bits-1)), at both widths: the half-wrap edges, stamps outside the counter's range (only
// the low bits count) and seeded random pairs.
TEST(Clock, SignedTickDiffIsTheWrappedIntervalAtBothWidths) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  for (const int bits : {40, 32}) {
    SCOPED_TRACE("bits " + std::to_string(bits));
    const std::int64_t mod = std::int64_t{1} << bits, half = mod / 2;
    const auto reference = [&](std::int64_t a, std::int64_t b) {
      std::int64_t d = (a - b) % mod;
      if (d < 0) d += mod;
      return d >= half ? d - mod : d;
    };
    EXPECT_EQ(signed_tick_diff(5, 3, bits), 2);
    EXPECT_EQ(signed_tick_diff(3, 5, bits), -2);
    EXPECT_EQ(signed_tick_diff(2, mod - 3, bits), 5);         // across the wrap
    EXPECT_EQ(signed_tick_diff(mod - 3, 2, bits), -5);
    EXPECT_EQ(signed_tick_diff(half - 1, 0, bits), half - 1);  // the largest forward interval
    EXPECT_EQ(signed_tick_diff(half, 0, bits), -half);         // half a wrap counts as behind
    EXPECT_EQ(signed_tick_diff(0, half, bits), -half);
    EXPECT_EQ(signed_tick_diff(mod + 7, 7, bits), 0);          // only the low bits count
    uwb::Rng rng(kSeed);
    for (int i = 0; i < 10000; ++i) {
      const std::int64_t a = rng.uniform_int(-4 * mod, 4 * mod);
      const std::int64_t b = rng.uniform_int(-4 * mod, 4 * mod);
      ASSERT_EQ(signed_tick_diff(a, b, bits), reference(a, b)) << a << " - " << b;
    }
  }
}

TEST(Clock, SkewRandomWalkGrowsAsSqrtTime) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const double walk = 0.5;  // ppm / sqrt(s)
  const double horizon = 100;
  const int clocks = 2000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < clocks; ++k) {
    Clock c(ClockParams{.offset_s = 0, .skew_ppm = 2.0, .jitter_s = 0, .skew_walk_ppm = walk,
                        .walk_step_s = 1.0},
            mix_seed(kSeed, static_cast<std::uint64_t>(k)));
    const double d = c.skew_ppm(horizon) - 2.0;
    sum += d;
    sum2 += d * d;
  }
  const double sd = std::sqrt(sum2 / clocks - (sum / clocks) * (sum / clocks));
  const double expect = walk * std::sqrt(horizon);
  EXPECT_NEAR(sum / clocks, 0.0, 4 * expect / std::sqrt(clocks));
  EXPECT_NEAR(sd, expect, 4 * expect / std::sqrt(2.0 * clocks));
}

TEST(Clock, WalkingClockIsContinuousAndInvertible) {
  Clock c(ClockParams{.offset_s = 1, .skew_ppm = 5, .jitter_s = 0, .skew_walk_ppm = 1,
                      .walk_step_s = 0.5},
          kSeed);
  double prev = c.local_s(0);
  for (int i = 1; i <= 2000; ++i) {
    const double t = 0.01 * i;
    const double l = c.local_s(t);
    EXPECT_GT(l, prev);
    EXPECT_NEAR(l - prev, 0.01, 0.01 * 1e-4);  // rate within 100 ppm of 1
    EXPECT_NEAR(c.true_s(l), t, 1e-12);
    prev = l;
  }
}

TEST(Clock, RejectsImpossibleParameters) {
  const auto msg = [](ClockParams p) { return message_of([&] { validate(p); }); };
  EXPECT_EQ(msg(ClockParams{.skew_ppm = 150}), "skew_ppm: must be within +-100");
  EXPECT_EQ(msg(ClockParams{.offset_s = -1}), "offset_s: must be >= 0");
  EXPECT_EQ(msg(ClockParams{.jitter_s = -1e-9}), "jitter_s: must be within [0, 1e-6]");
  EXPECT_EQ(msg(ClockParams{.skew_ppm = NAN}), "skew_ppm: must be within +-100");
  EXPECT_EQ(msg(ClockParams{}), "(no exception)");
  EXPECT_THROW(Clock(ClockParams{.skew_ppm = 101}), std::invalid_argument);
}

}  // namespace
}  // namespace uwb::sim
