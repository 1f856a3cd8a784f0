// WAY from range records (relative/way_ranges.hpp) and its scoring (way_score.hpp): the update
// rate of eq. (2.15) in closed form; a collector given the schedule's rounds of noise-free
// ranges yields each epoch's exact distance matrix, the rounds and the measured rate; the
// processor's maps equal Way's on the same matrices; a noise-free run scores zero error and a
// wrong turn sign is caught as the mirror map; late, unknown and non-finite ranges; empty
// epochs in a gap.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "uwb/relative/way_ranges.hpp"
#include "uwb/relative/way_score.hpp"

namespace uwb::relative {
namespace {

using testing::print_seed;
using testing::random_points;
using testing::ranges_of;

constexpr double kSlot_s = 0.005;

std::vector<std::string> ids_of(int n) {
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) {
    std::string id = "N";
    id += std::to_string(i);
    ids.push_back(id);
  }
  return ids;
}

// The simulator's schedule (docs/way.md): in round r, node i = 0..n-2 ranges in turn with each
// of the n - 1 others, one exchange per slot; the range is stamped at the slot's centre.
// `p_at(round)` gives the nodes' positions during that round.
template <class Positions>
std::vector<RangeRecord> schedule(int n, int rounds, const Positions& p_at) {
  const std::vector<std::string> ids = ids_of(n);
  std::vector<RangeRecord> out;
  long long slot = 0;
  for (int r = 0; r < rounds; ++r) {
    const Points<2> p = p_at(r);
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        RangeRecord rec;
        rec.t = (static_cast<double>(slot) + 0.5) * kSlot_s;
        rec.tag = ids[static_cast<std::size_t>(i)];
        rec.anchor = ids[static_cast<std::size_t>(j)];
        rec.range_m = (p.col(i) - p.col(j)).norm();
        out.push_back(rec);
        ++slot;
      }
  }
  return out;
}

TEST(WayRanges, UpdateRateIsEq215InClosedForm) {
  // f = 1 / (Delta (n - 1)^2): n = 6, Delta = 5 ms -> 25 slots, 8 Hz (the thesis's example).
  EXPECT_EQ(way_slots_per_round(6), 25);
  EXPECT_DOUBLE_EQ(way_update_rate_hz(6, 0.005), 8.0);
  for (int n = 2; n < 40; ++n)
    for (double slot_s : {0.001, 0.0025, 0.01}) {
      EXPECT_EQ(way_slots_per_round(n), (n - 1) * (n - 1));
      EXPECT_NEAR(way_update_rate_hz(n, slot_s), 1 / (slot_s * (n - 1) * (n - 1)), 1e-12);
    }
  // Epochs of whole rounds: 1 s at 8 Hz is 8 rounds; 0 gives one round; never 0 rounds.
  EXPECT_EQ(way_rounds_per_epoch(1.0, 6, 0.005), 8);
  EXPECT_EQ(way_rounds_per_epoch(0.0, 6, 0.005), 1);
  EXPECT_EQ(way_rounds_per_epoch(0.01, 6, 0.005), 1);
  WayRangeOptions bad;
  bad.slot_s = 0;
  EXPECT_NE(bad.validate(), "");
  bad = {};
  bad.rounds_per_epoch = 0;
  EXPECT_NE(bad.validate(), "");
  EXPECT_EQ(WayRangeOptions{}.validate(), "");
}

TEST(WayRanges, CollectorYieldsTheRoundsMatricesAndTheMeasuredRate) {
  const std::uint64_t seed = 71;
  print_seed(seed);
  uwb::Rng rng(seed);
  const int n = 5;
  const Points<2> p = random_points<2>(n, 15.0, rng);
  const auto records = schedule(n, 6, [&](int) { return p; });
  WayRangeCollector c(ids_of(n), {.slot_s = kSlot_s, .rounds_per_epoch = 2});
  EXPECT_EQ(c.slots_per_round(), 16);
  EXPECT_DOUBLE_EQ(c.epoch_s(), 2 * 16 * kSlot_s);
  std::vector<WayRangeEpoch> epochs;
  for (const RangeRecord& r : records) {
    bool accepted = false;
    for (auto& e : c.push(r, &accepted)) epochs.push_back(e);
    EXPECT_TRUE(accepted);
  }
  EXPECT_EQ(epochs.size(), 2u);  // epochs 0 and 1 complete; epoch 2 is open
  for (auto& e : c.finish()) epochs.push_back(e);
  ASSERT_EQ(epochs.size(), 3u);
  const MatX truth = ranges_of<2>(p);
  for (int k = 0; k < 3; ++k) {
    const WayRangeEpoch& e = epochs[static_cast<std::size_t>(k)];
    EXPECT_EQ(e.epoch, k);
    EXPECT_EQ(e.ranges, 2 * 16);
    EXPECT_NEAR((e.input.range_m - truth).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    EXPECT_EQ(e.input.weight, MatX::Ones(n, n) - MatX::Identity(n, n));
    EXPECT_EQ(e.input.turn, Turn::kUnknown);
    EXPECT_DOUBLE_EQ(e.t_first_s, (32.0 * k + 0.5) * kSlot_s);
    EXPECT_DOUBLE_EQ(e.t_last_s, (32.0 * k + 31.5) * kSlot_s);
  }
  // Every round ranged all 10 pairs; their last ranges are one round apart: eq. (2.15).
  const WayRounds rounds = c.rounds();
  EXPECT_EQ(rounds.rounds, 6);
  EXPECT_EQ(rounds.complete, 6);
  EXPECT_NEAR(rounds.measured_hz, way_update_rate_hz(n, kSlot_s), 1e-9);
  EXPECT_EQ(c.late(), 0);
}

TEST(WayRanges, IncompleteRoundsUnknownLateAndNonFiniteRanges) {
  const int n = 4;
  Points<2> p(2, n);
  p << 0, 4, 4, 0, 0, 0, 3, 3;
  auto records = schedule(n, 4, [&](int) { return p; });
  // Round 1 loses its one range of pair (2, 3): that round is not complete.
  for (std::size_t k = 0; k < records.size(); ++k)
    if (records[k].tag == "N2" && records[k].anchor == "N3" && records[k].t > 9 * kSlot_s &&
        records[k].t < 18 * kSlot_s) {
      records.erase(records.begin() + static_cast<std::ptrdiff_t>(k));
      break;
    }
  WayRangeCollector c(ids_of(n), {.slot_s = kSlot_s, .rounds_per_epoch = 1});
  std::vector<WayRangeEpoch> epochs;
  for (const RangeRecord& r : records)
    for (auto& e : c.push(r)) epochs.push_back(e);
  bool accepted = true;
  RangeRecord stranger = records.back();
  stranger.anchor = "X9";
  EXPECT_TRUE(c.push(stranger, &accepted).empty());
  EXPECT_FALSE(accepted);
  RangeRecord nan = records.back();
  nan.range_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(c.push(nan, &accepted).empty());
  EXPECT_FALSE(accepted);
  RangeRecord late = records.front();  // epoch 0, already handed on
  EXPECT_TRUE(c.push(late, &accepted).empty());
  EXPECT_FALSE(accepted);
  EXPECT_EQ(c.late(), 1);
  for (auto& e : c.finish()) epochs.push_back(e);
  ASSERT_EQ(epochs.size(), 4u);
  EXPECT_EQ(epochs[1].input.weight(2, 3), 0.0);  // the pair's one range that round is gone
  EXPECT_EQ(epochs[1].input.range_m(2, 3), 0.0);
  EXPECT_EQ(epochs[1].ranges, 8);
  const WayRounds rounds = c.rounds();
  EXPECT_EQ(rounds.rounds, 4);
  EXPECT_EQ(rounds.complete, 3);
  // Complete rounds 0, 2, 3: two intervals over three rounds' time.
  EXPECT_NEAR(rounds.measured_hz, 2.0 / 3.0 * way_update_rate_hz(n, kSlot_s), 1e-9);

  // A gap: ranges in epochs 0 and 3 only. Epochs 1 and 2 are handed on empty.
  WayRangeCollector g(ids_of(n), {.slot_s = kSlot_s, .rounds_per_epoch = 1});
  EXPECT_TRUE(g.push(0, 1, 0.5 * kSlot_s, 4.0).empty());
  const auto done = g.push(0, 1, 27.5 * kSlot_s, 4.0);
  ASSERT_EQ(done.size(), 3u);
  EXPECT_EQ(done[0].ranges, 1);
  EXPECT_EQ(done[1].epoch, 1);
  EXPECT_EQ(done[1].ranges, 0);
  EXPECT_EQ(done[1].input.weight, MatX::Zero(n, n));
  EXPECT_EQ(done[2].epoch, 2);
  EXPECT_EQ(g.rounds().complete, 0);
  EXPECT_EQ(g.rounds().measured_hz, 0.0);
}

// Node 0 walks two steps per round with a left turn; the others stand.
struct Walk {
  Points<2> statics;
  std::vector<Vec2> path;  // node 0 per round
  Points<2> at(int r) const {
    Points<2> p(2, statics.cols() + 1);
    p.col(0) = path[static_cast<std::size_t>(r)];
    p.rightCols(statics.cols()) = statics;
    return p;
  }
};

Walk make_walk(uwb::Rng& rng, int n_static, int rounds) {
  Walk w;
  w.statics = random_points<2>(n_static, 15.0, rng);
    double h = 0.3;
  const double x0 = rng.uniform(5.0, 10.0);  // two statements: argument order is unspecified
  w.path.push_back(Vec2(x0, rng.uniform(5.0, 10.0)));
  for (int r = 1; r < rounds; ++r) {
    w.path.push_back(w.path.back() + Vec2(std::cos(h), std::sin(h)));
    h += 0.7;  // a clear left turn every step
  }
  return w;
}

TEST(WayRanges, ProcessorMapsEqualWayOnTheSameMatrices) {
  const std::uint64_t seed = 72;
  print_seed(seed);
  uwb::Rng rng(seed);
  const int n = 6, rounds = 6;
  const Walk w = make_walk(rng, n - 1, rounds);
  const auto records = schedule(n, rounds, [&](int r) { return w.at(r); });
  const auto turn = [](int e) { return e >= 2 ? Turn::kCounterClockwise : Turn::kUnknown; };
  WayRangeProcessor proc(ids_of(n), {.slot_s = kSlot_s, .rounds_per_epoch = 1}, {}, turn);
  std::vector<WayRangeResult> out;
  for (const RangeRecord& r : records)
    for (auto& x : proc.push(r)) out.push_back(x);
  for (auto& x : proc.finish()) out.push_back(x);
  ASSERT_EQ(out.size(), static_cast<std::size_t>(rounds));
  Way way(n);
  for (int e = 0; e < rounds; ++e) {
    WayInput in;
    in.range_m = ranges_of<2>(w.at(e));
    in.turn = turn(e);
    const WayEpoch want = way.push(in);
    const WayEpoch& got = out[static_cast<std::size_t>(e)].out;
    EXPECT_EQ(out[static_cast<std::size_t>(e)].epoch.input.turn, in.turn);
    EXPECT_EQ(got.status, want.status) << e;
    EXPECT_EQ(got.located, want.located);
    if (want.p_node0.size() > 0) {
      EXPECT_LT((got.p_node0 - want.p_node0).cwiseAbs().maxCoeff(), 1e-9) << e;
    }
  }
  EXPECT_EQ(out.back().out.status, SolveStatus::kOk);
}

// Runs a noise-free walk through Way and scores it.
WayScore run_and_score(const Walk& w, int rounds, Turn turn_at_2, std::vector<WayEpoch>* outs) {
  const int n = static_cast<int>(w.statics.cols()) + 1;
  Way way(n);
  std::vector<std::optional<Vec2>> p0;
  for (int e = 0; e < rounds; ++e) {
    WayInput in;
    in.range_m = ranges_of<2>(w.at(e));
    if (e == 2) in.turn = turn_at_2;
    outs->push_back(way.push(in));
    p0.emplace_back(w.path[static_cast<std::size_t>(e)]);
  }
  std::vector<Vec2> statics(static_cast<std::size_t>(n), Vec2::Zero());
  for (int i = 1; i < n; ++i) statics[static_cast<std::size_t>(i)] = w.statics.col(i - 1);
  return score_way(*outs, p0, statics);
}

TEST(WayScore, NoiseFreeTruthMapsScoreZeroError) {
  for (std::uint64_t seed = 73; seed < 78; ++seed) {
    print_seed(seed);
    uwb::Rng rng(seed);
    const Walk w = make_walk(rng, 5, 6);
    std::vector<WayEpoch> outs;
    const WayScore s = run_and_score(w, 6, Turn::kCounterClockwise, &outs);
    EXPECT_EQ(s.epochs.total, 6);
    EXPECT_EQ(s.epochs.ok, 4);              // epochs 2..5
    EXPECT_EQ(s.epochs.ambiguous_flip, 2);  // no step, then no turn yet
    EXPECT_EQ(s.origin_epoch, 0);
    EXPECT_EQ(s.heading_epoch, 1);
    EXPECT_EQ(s.flip_epoch, 2);
    EXPECT_TRUE(s.have_fit);
    EXPECT_TRUE(s.flip_correct);
    EXPECT_LT(s.fit_rms_m, 1e-9);
    ASSERT_EQ(s.node.size(), 6u);
    for (const WayNodeError& e : s.node) {
      EXPECT_EQ(e.epochs, 4);
      EXPECT_LT(e.rms_m, 1e-9);
      EXPECT_LT(e.max_m, 1e-9);
      EXPECT_LT(e.frame_as_defined_rms_m, 1e-9);
    }
    EXPECT_LT(s.static_rms_m, 1e-9);
    ASSERT_EQ(s.path.size(), 6u);
    EXPECT_LT(s.path_error.max_m, 1e-9);
    // Per epoch (the way.csv column): zero wherever the epoch is usable; before the flip is
    // resolved the map is in the working frame, so the error there is not zero.
    for (std::size_t e = 0; e < s.error_m.size(); ++e) {
      if (!usable(outs[e].status)) continue;
      for (double x : s.error_m[e]) {
        EXPECT_LT(x, 1e-9) << e;
      }
    }
  }
}

TEST(WayScore, WrongTurnSignIsTheMirrorMap) {
  const std::uint64_t seed = 78;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Walk w = make_walk(rng, 5, 5);
  std::vector<WayEpoch> outs;
  const WayScore s = run_and_score(w, 5, Turn::kClockwise, &outs);  // truly left
  EXPECT_EQ(s.epochs.ok, 3);
  EXPECT_FALSE(s.flip_correct);
  EXPECT_GT(s.static_rms_m, 0.1);  // no rotation fits a mirror image
}

TEST(WayScore, TurnIndicatorAndTruthTrack) {
  const Vec2 a(0, 0), b(1, 0);
  EXPECT_EQ(turn_indicator(a, b, Vec2(2, 1), 0.1), Turn::kCounterClockwise);  // 45 deg left
  EXPECT_EQ(turn_indicator(a, b, Vec2(2, -1), 0.1), Turn::kClockwise);
  EXPECT_EQ(turn_indicator(a, b, Vec2(2, 0.01), 0.1), Turn::kUnknown);  // 0.6 deg
  EXPECT_EQ(turn_indicator(a, b, Vec2(2, 1), std::numbers::pi / 4 + 1e-9), Turn::kUnknown);
  WayTruthTrack t;
  t.add(2, Vec2(1, 2));
  t.add(2, Vec2(3, 4));
  EXPECT_FALSE(t.at(0).has_value());
  EXPECT_FALSE(t.at(5).has_value());
  ASSERT_TRUE(t.at(2).has_value());
  EXPECT_EQ(*t.at(2), Vec2(2, 3));
  const auto m = t.means(4);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_FALSE(m[1].has_value());
  EXPECT_TRUE(m[2].has_value());
}

}  // namespace
}  // namespace uwb::relative
