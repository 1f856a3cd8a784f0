// Epoch grouping rule of epochs.hpp.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <set>

#include "seed.hpp"
#include "uwb/core/random.hpp"

#include "uwb/solve/epochs.hpp"

namespace uwb::solve {
namespace {

RangeRecord rr(double t, const char* tag, const char* anchor, double r = 1.0) {
  RangeRecord x;
  x.t = t;
  x.tag = tag;
  x.anchor = anchor;
  x.range_m = r;
  return x;
}

TEST(Epochs, WindowPerTagAndMeanTime) {
  std::vector<RangeRecord> in = {rr(0.00, "T1", "A0"), rr(0.02, "T2", "A0"), rr(0.04, "T1", "A1"),
                                 rr(0.11, "T1", "A2"), rr(0.06, "T2", "A1")};
  auto ep = group_epochs<RangeRecord>(in, {.window_s = 0.1});
  ASSERT_EQ(ep.size(), 3u);
  EXPECT_EQ(ep[0].tag, "T1");
  EXPECT_EQ(ep[0].indices, (std::vector<std::size_t>{0, 2}));
  EXPECT_DOUBLE_EQ(ep[0].t, 0.02);
  EXPECT_DOUBLE_EQ(ep[0].t_last, 0.04);
  EXPECT_EQ(ep[1].tag, "T2");
  EXPECT_EQ(ep[1].indices, (std::vector<std::size_t>{1, 4}));
  EXPECT_EQ(ep[2].indices, (std::vector<std::size_t>{3}));
}

TEST(Epochs, LatestPerAnchorKeepsLastRepeat) {
  std::vector<RangeRecord> in = {rr(0.0, "T", "A0", 1), rr(0.01, "T", "A1", 2),
                                 rr(0.02, "T", "A0", 3)};
  auto all = group_epochs<RangeRecord>(in, {.window_s = 0.1, .repeats = Repeats::kAll});
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].indices.size(), 3u);
  auto closed = group_epochs<RangeRecord>(in, {.window_s = 0.1});  // the default: one per anchor
  ASSERT_EQ(closed.size(), 2u);
  EXPECT_EQ(closed[0].indices, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(closed[1].indices, (std::vector<std::size_t>{2}));
  auto latest = group_epochs<RangeRecord>(in, {.window_s = 0.1, .repeats = Repeats::kLatest});
  ASSERT_EQ(latest.size(), 1u);
  EXPECT_EQ(latest[0].indices, (std::vector<std::size_t>{1, 2}));
}

TEST(Epochs, UnsortedInputAndTdoaKeys) {
  std::vector<TdoaRecord> in(3);
  in[0] = {.t = 0.5, .tag = "T", .anchor_a = "A0", .anchor_b = "A1", .ddiff_m = 0};
  in[1] = {.t = 0.1, .tag = "T", .anchor_a = "A0", .anchor_b = "A1", .ddiff_m = 0};
  in[2] = {.t = 0.12, .tag = "T", .anchor_a = "A0", .anchor_b = "A2", .ddiff_m = 0};
  auto ep = group_epochs<TdoaRecord>(in, {.window_s = 0.05, .repeats = Repeats::kLatest});
  ASSERT_EQ(ep.size(), 2u);
  EXPECT_EQ(ep[0].indices, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(ep[1].indices, (std::vector<std::size_t>{0}));
}

TEST(Epochs, RejectsNonPositiveWindow) {
  std::vector<RangeRecord> in = {rr(0, "T", "A0")};
  EXPECT_THROW(group_epochs<RangeRecord>(in, {.window_s = 0}), PreconditionError);
}

}  // namespace
}  // namespace uwb::solve

namespace uwb::solve {
namespace {

TEST(Epochs, SlidingHoldsLatestOfEachOtherAnchor) {
  std::vector<RangeRecord> in = {rr(0.00, "T", "A0", 1), rr(0.03, "T", "A1", 2), rr(0.06, "T", "A0", 3),
                                 rr(0.09, "T", "A2", 4), rr(0.20, "T", "A1", 5)};
  auto ep = group_epochs<RangeRecord>(in, {.window_s = 0.1, .sliding = true});
  ASSERT_EQ(ep.size(), 5u);
  EXPECT_EQ(ep[0].indices, (std::vector<std::size_t>{0}));
  EXPECT_EQ(ep[1].indices, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(ep[2].indices, (std::vector<std::size_t>{1, 2}));     // A0 at 0.00 replaced by 0.06
  EXPECT_EQ(ep[3].indices, (std::vector<std::size_t>{1, 2, 3}));  // A0 at 0.00 is older than the window
  EXPECT_EQ(ep[4].indices, (std::vector<std::size_t>{4}));        // all others older than 0.1 s
  EXPECT_DOUBLE_EQ(ep[3].t_last, 0.09);
  EXPECT_DOUBLE_EQ(ep[3].t, (0.03 + 0.06 + 0.09) / 3);
}

}  // namespace
}  // namespace uwb::solve

// Regular streams (issue 22, 1): a tag ranging its anchors in rounds at 3.3, 10 and 20 Hz, with
// and without +/-2 ms jitter, 4-8 anchors, a record missing now and then (the first of a round
// among them). The default rule must give one epoch per round, each from that round only,
// whatever the window's float boundary does with decimal times.
namespace uwb::solve {
namespace {

constexpr std::array<const char*, 8> kAnchorNames = {"A0", "A1", "A2", "A3", "A4", "A5", "A6", "A7"};

struct Stream {
  std::vector<RangeRecord> ranges;
  std::vector<TdoaRecord> diffs;
  std::set<int> rounds;  // rounds with at least one record
};

/// Round k at t0 + k / rate_hz, written as the decimal a logger prints (microseconds); anchor j
/// of the round `j * spread_s / (n - 1)` later, plus jitter. The round number rides in range_m
/// and ddiff_m so that a test can tell which round each record came from.
Stream regular_stream(double rate_hz, int n_anchors, double spread_s, double jitter_s, int rounds,
                      std::uint64_t seed, std::optional<std::int64_t> seq_base = std::nullopt,
                      bool drop = true) {
  Rng rng(seed);
  Stream s;
  for (int k = 0; k < rounds; ++k) {
    const double t_round = std::round((1.0 + k / rate_hz) * 1e6) / 1e6;
    for (int j = 0; j < n_anchors; ++j) {
      // Missing records: one in 20 at random, and the first of every 17th round.
      if (drop && (rng.uniform() < 0.05 || (j == 0 && k % 17 == 5))) continue;
      const double t = std::round((t_round + j * spread_s / (n_anchors - 1) +
                                   rng.uniform(-jitter_s, jitter_s)) * 1e6) / 1e6;
      const std::string anchor = kAnchorNames[static_cast<std::size_t>(j)];
      RangeRecord r{.t = t, .tag = "T", .anchor = anchor, .range_m = double(k)};
      TdoaRecord d{.t = t, .tag = "T", .anchor_a = "A0", .anchor_b = anchor, .ddiff_m = double(k)};
      if (seq_base) r.seq = d.seq = *seq_base + k;
      s.ranges.push_back(r);
      if (j > 0) s.diffs.push_back(d);
      s.rounds.insert(k);
    }
  }
  return s;
}

/// Every epoch holds records of one round only, and every round is one epoch.
template <class Rec>
void expect_one_epoch_per_round(std::span<const Rec> in, const std::vector<Epoch>& ep,
                                double Rec::*round_field, std::size_t n_rounds) {
  EXPECT_EQ(ep.size(), n_rounds);
  std::set<int> seen;
  for (const Epoch& e : ep) {
    const int round = static_cast<int>(in[e.indices.front()].*round_field);
    for (std::size_t i : e.indices)
      EXPECT_EQ(static_cast<int>(in[i].*round_field), round) << "epoch at t = " << e.t << " mixes rounds";
    EXPECT_TRUE(seen.insert(round).second) << "round " << round << " split over two epochs";
  }
}

TEST(Epochs, RegularStreamsGiveOneEpochPerRound) {
  constexpr std::uint64_t kSeed = 2201;
  uwb::test::print_seed(kSeed);
  struct Rate {
    double hz, spread_s;
  };
  // Spreads: all at once, and a round spread over up to 20 ms (40 ms at 3.3 Hz); and round-
  // robin with no silence between rounds (spread < 0: (n - 1) / n of the period).
  for (const Rate rate : {Rate{10, 0}, Rate{10, 0.02}, Rate{20, 0}, Rate{20, 0.02}, Rate{3.3, 0},
                          Rate{3.3, 0.04}, Rate{10, -1}, Rate{20, -1}})
    for (int n : {4, 6, 8})
      for (double jitter : {0.0, 0.002}) {
        SCOPED_TRACE(testing::Message() << rate.hz << " Hz, spread " << rate.spread_s << " s, "
                                        << n << " anchors, jitter " << jitter << " s");
        const bool round_robin = rate.spread_s < 0;
        const double spread_s = round_robin ? (n - 1.0) / (n * rate.hz) : rate.spread_s;
        const Stream s = regular_stream(rate.hz, n, spread_s, jitter, 300,
                                        mix_seed(kSeed, static_cast<std::uint64_t>(n)), std::nullopt,
                                        /*drop=*/!round_robin);
        const auto ranges = std::span<const RangeRecord>(s.ranges);
        expect_one_epoch_per_round(ranges, group_epochs(ranges), &RangeRecord::range_m, s.rounds.size());
        const auto diffs = std::span<const TdoaRecord>(s.diffs);
        std::set<int> diff_rounds;
        for (const auto& d : s.diffs) diff_rounds.insert(static_cast<int>(d.ddiff_m));
        expect_one_epoch_per_round(diffs, group_epochs(diffs), &TdoaRecord::ddiff_m, diff_rounds.size());
      }
}

// Round-robin with no silence and records missing: there is no round boundary to find, so an
// epoch may start anywhere in a round, but it holds each anchor once and spans less than the
// period, and no record is lost (simulate_cli's DS-TWR room is such a stream).
TEST(Epochs, RoundRobinWithMissingRecordsHoldsEachAnchorOnceWithinAPeriod) {
  constexpr std::uint64_t kSeed = 2203;
  uwb::test::print_seed(kSeed);
  for (int n : {4, 6, 8}) {
    const double period_s = 0.01 * n;  // 10 ms slots
    const Stream s = regular_stream(1 / period_s, n, (n - 1) * 0.01, 0.0005, 300, mix_seed(kSeed, n));
    const auto ep = group_epochs<RangeRecord>(s.ranges);
    std::size_t held = 0;
    for (const Epoch& e : ep) {
      std::set<std::string> anchors;
      for (std::size_t i : e.indices) EXPECT_TRUE(anchors.insert(s.ranges[i].anchor).second) << n << " anchors";
      EXPECT_LT(s.ranges[e.indices.back()].t - s.ranges[e.indices.front()].t, period_s) << [&] {
        std::string d;
        for (std::size_t i : e.indices) d += s.ranges[i].anchor + "@" + std::to_string(s.ranges[i].t) + " ";
        return d;
      }();
      held += e.indices.size();
    }
    EXPECT_EQ(held, s.ranges.size());
    EXPECT_LE(ep.size(), s.rounds.size() * 11 / 10) << n << " anchors";  // a few extra cuts at missing records
  }
}

// The issue's case: six anchors, all at t = 1.0, 1.1, 1.2, ... as decimal seconds, window 0.1.
// Which of 1.2 - 1.1 < 0.1 holds depends on rounding; the epochs must not.
TEST(Epochs, DecimalTimesAtTheWindowsLengthDoNotMerge) {
  std::vector<RangeRecord> in;
  for (int k = 0; k < 300; ++k)
    for (int j = 0; j < 6; ++j)
      in.push_back(rr((10 + k) / 10.0, "T", kAnchorNames[static_cast<std::size_t>(j)], double(k)));
  // One anchor silent in round 7 so that the repeated-anchor rule alone cannot cut every round:
  // the window and period rules must.
  in.erase(in.begin() + 7 * 6);
  const auto ep = group_epochs<RangeRecord>(in, {.window_s = 0.1});
  expect_one_epoch_per_round(std::span<const RangeRecord>(in), ep, &RangeRecord::range_m, 300);
  // A window of exactly one period with no period rule (the latest-per-anchor mode): still one
  // epoch per round, since a record at the window's end starts the next epoch.
  const auto latest = group_epochs<RangeRecord>(in, {.window_s = 0.1, .repeats = Repeats::kLatest});
  expect_one_epoch_per_round(std::span<const RangeRecord>(in), latest, &RangeRecord::range_m, 300);
}

// A change of seq closes an epoch even inside the window and the period.
TEST(Epochs, ASeqChangeClosesTheEpoch) {
  std::vector<RangeRecord> in = {rr(0.000, "T", "A0"), rr(0.001, "T", "A1"), rr(0.002, "T", "A2"),
                                 rr(0.003, "T", "A3")};
  in[0].seq = in[1].seq = 7;
  in[2].seq = in[3].seq = 8;
  const auto ep = group_epochs<RangeRecord>(in);
  ASSERT_EQ(ep.size(), 2u);
  EXPECT_EQ(ep[0].indices, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(ep[1].indices, (std::vector<std::size_t>{2, 3}));
  // The seq rule alone cuts a stream whose rounds overlap in time beyond half the period.
  const Stream s = regular_stream(10, 6, 0.07, 0.002, 100, 2202, 1000);
  const auto ranges = std::span<const RangeRecord>(s.ranges);
  expect_one_epoch_per_round(ranges, group_epochs(ranges), &RangeRecord::range_m, s.rounds.size());
}

}  // namespace
}  // namespace uwb::solve
