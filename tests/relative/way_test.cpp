// The WAY pipeline (relative/way.hpp), thesis 2.2.2: on noise-free epochs every node's position
// in node 0's frame and node 0's path equal the truth to 1e-9 once the turn is seen, for left and
// right turns over many seeded layouts (and both handednesses of the working map); before that
// the epochs say why (no step, no turn, unknown turn); collinear nodes, a failed node, a failed
// node 0, missing links, too few nodes and invalid values reported by status; a noisy run stays
// within a loose bound; any number of nodes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "test_util.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/relative/way.hpp"

namespace uwb::relative {
namespace {

using testing::print_seed;
using testing::random_points;
using testing::ranges_of;

// n_static static nodes in a 15 x 15 m square (the thesis's 225 m^2) and node 0 walking a path
// of steps of `step_m` with heading changes `turns_rad` (positive: left).
struct Scenario {
  Points<2> statics;           // 2 x n_static
  std::vector<Vec2> path;      // node 0 at each epoch
  double heading0 = 0;         // direction of the first step

  Points<2> nodes_at(int k) const {
    Points<2> p(2, statics.cols() + 1);
    p.col(0) = path[static_cast<std::size_t>(k)];
    p.rightCols(statics.cols()) = statics;
    return p;
  }
  // Truth in node 0's frame: origin at its first position, x along its first step, y left.
  Vec2 in_frame(const Vec2& p) const {
    const double c = std::cos(heading0), s = std::sin(heading0);
    const Vec2 d = p - path[0];
    return Vec2(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  }
};

Scenario make_scenario(int n_static, const std::vector<double>& turns_rad, double step_m,
                       uwb::Rng& rng) {
  Scenario sc;
  sc.statics = random_points<2>(n_static, 15.0, rng);
  sc.heading0 = rng.uniform(-std::numbers::pi, std::numbers::pi);
  double h = sc.heading0;
  sc.path.push_back(rng.uniform_vector<2>(5.0, 10.0));
  sc.path.push_back(sc.path.back() + step_m * Vec2(std::cos(h), std::sin(h)));
  for (double t : turns_rad) {
    h += t;
    sc.path.push_back(sc.path.back() + step_m * Vec2(std::cos(h), std::sin(h)));
  }
  return sc;
}

WayInput input_of(const Scenario& sc, int k, Turn turn) {
  WayInput in;
  in.range_m = ranges_of<2>(sc.nodes_at(k));
  in.turn = turn;
  return in;
}

Turn turn_of(double t) { return t > 0 ? Turn::kCounterClockwise : Turn::kClockwise; }

void expect_matches_truth(const WayEpoch& out, const Scenario& sc, int k, double tol) {
  const Points<2> truth = sc.nodes_at(k);
  for (Eigen::Index i = 0; i < truth.cols(); ++i) {
    if (!out.located[static_cast<std::size_t>(i)]) continue;
    EXPECT_LT((out.p_node0.col(i) - sc.in_frame(truth.col(i))).norm(), tol)
        << "epoch " << k << " node " << i;
  }
  ASSERT_EQ(out.path.size(), out.path_epoch.size());
  for (std::size_t q = 0; q < out.path.size(); ++q) {
    const Vec2 want = sc.in_frame(sc.path[static_cast<std::size_t>(out.path_epoch[q])]);
    EXPECT_LT((out.path[q] - want).norm(), tol) << "epoch " << k << " path point " << q;
  }
}

TEST(Way, NoiseFreeLeftAndRightTurnsRecoverTheMapAndThePath) {
  int flips = 0, no_flips = 0;
  for (std::uint64_t seed = 31; seed < 51; ++seed) {
    print_seed(seed);
    for (double turn : {0.9, -0.9}) {
      uwb::Rng rng(seed);
      const Scenario sc = make_scenario(5, {turn, -0.4, 1.3}, 1.0, rng);
      Way way(6);
      const WayEpoch e0 = way.push(input_of(sc, 0, Turn::kUnknown));
      EXPECT_EQ(e0.status, SolveStatus::kAmbiguousFlip);  // no step yet
      EXPECT_FALSE(e0.heading_fixed);
      EXPECT_FALSE(e0.flip_resolved);
      EXPECT_EQ(e0.path.size(), 1u);
      EXPECT_LT(e0.p_node0.col(0).norm(), 1e-12);  // node 0 at the origin
      const WayEpoch e1 = way.push(input_of(sc, 1, Turn::kUnknown));
      EXPECT_EQ(e1.status, SolveStatus::kAmbiguousFlip);  // no turn yet
      EXPECT_TRUE(e1.heading_fixed);
      EXPECT_FALSE(e1.flip_resolved);
      // Up to the flip, the first step lies on the x-axis already.
      EXPECT_NEAR(e1.p_node0(0, 0), 1.0, 1e-9);
      EXPECT_NEAR(e1.p_node0(1, 0), 0.0, 1e-9);
      const WayEpoch e2 = way.push(input_of(sc, 2, turn_of(turn)));
      ASSERT_EQ(e2.status, SolveStatus::kOk);
      EXPECT_TRUE(e2.flip_resolved);
      (e2.flip_applied ? flips : no_flips)++;
      expect_matches_truth(e2, sc, 2, 1e-9);
      for (int k = 3; k < 5; ++k) {
        const WayEpoch ek = way.push(input_of(sc, k, Turn::kUnknown));
        ASSERT_EQ(ek.status, SolveStatus::kOk);
        expect_matches_truth(ek, sc, k, 1e-9);
        EXPECT_EQ(ek.path.size(), static_cast<std::size_t>(k + 1));
      }
    }
  }
  // Both branches of Corollary 2 were exercised (the MDS map's handedness is arbitrary).
  EXPECT_GT(flips, 0);
  EXPECT_GT(no_flips, 0);
}

TEST(Way, WrongTurnSignGivesTheMirrorMap) {
  const std::uint64_t seed = 52;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario sc = make_scenario(5, {0.8}, 1.0, rng);
  Way way(6);
  way.push(input_of(sc, 0, Turn::kUnknown));
  way.push(input_of(sc, 1, Turn::kUnknown));
  const WayEpoch e = way.push(input_of(sc, 2, Turn::kClockwise));  // truly left
  ASSERT_EQ(e.status, SolveStatus::kOk);
  for (int i = 1; i < 6; ++i) {
    const Vec2 t = sc.in_frame(sc.nodes_at(2).col(i));
    EXPECT_LT((e.p_node0.col(i) - Vec2(t.x(), -t.y())).norm(), 1e-9);
  }
}

TEST(Way, StraightWalkOrUnknownTurnNeverResolves) {
  const std::uint64_t seed = 53;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario straight = make_scenario(5, {0.0, 0.0, 0.0}, 1.0, rng);
  const Scenario turning = make_scenario(5, {1.0, 1.0, 1.0}, 1.0, rng);
  Way a(6), b(6);
  for (int k = 0; k < 5; ++k) {
    const WayEpoch ea = a.push(input_of(straight, k, Turn::kCounterClockwise));
    const WayEpoch eb = b.push(input_of(turning, k, Turn::kUnknown));
    EXPECT_EQ(ea.status, SolveStatus::kAmbiguousFlip) << k;
    EXPECT_EQ(eb.status, SolveStatus::kAmbiguousFlip) << k;
    EXPECT_FALSE(ea.flip_resolved);
    EXPECT_FALSE(eb.flip_resolved);
    EXPECT_EQ(ea.located, std::vector<bool>(6, true));  // the map itself is there
  }
}

TEST(Way, CollinearNodesAreDegenerate) {
  Scenario sc;
  sc.statics.resize(2, 4);
  sc.statics << 0, 3, 6, 9, 0, 0, 0, 0;  // static nodes on a line, node 0 off it
  sc.path = {Vec2(4, 3), Vec2(5, 3), Vec2(5, 4)};
  Way way(5);
  way.push(input_of(sc, 0, Turn::kUnknown));
  const WayEpoch e1 = way.push(input_of(sc, 1, Turn::kUnknown));
  EXPECT_EQ(e1.status, SolveStatus::kDegenerateGeometry);  // mirror about the line fits too
  EXPECT_EQ(e1.located, std::vector<bool>(5, false));
  Scenario all_on_line = sc;
  all_on_line.path = {Vec2(12, 0), Vec2(13, 0)};
  Way w2(5);
  const WayEpoch f = w2.push(input_of(all_on_line, 0, Turn::kUnknown));
  EXPECT_EQ(f.status, SolveStatus::kDegenerateGeometry);
  EXPECT_TRUE(f.path.empty());
}

TEST(Way, FailedNodesAndMissingLinks) {
  const std::uint64_t seed = 54;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario sc = make_scenario(7, {0.7, -0.5, 0.6, 0.9}, 1.0, rng);
  WayOptions o;
  o.smacof.max_iterations = 20000;  // SMACOF converges linearly: exactness takes iterations
  Way way(8, o);
  std::vector<WayEpoch> out;
  for (int k = 0; k < 6; ++k) {
    WayInput in = input_of(sc, k, k == 2 ? Turn::kCounterClockwise : Turn::kUnknown);
    in.weight = MatX::Ones(8, 8);
    in.weight.diagonal().setZero();
    if (k == 3) {  // node 4 fails
      in.node_ok.assign(8, true);
      in.node_ok[4] = false;
    }
    if (k == 4) {  // links 1-2, 3-5, 0-6 missing; the ranges there are garbage
      for (auto [i, j] : {std::pair{1, 2}, std::pair{3, 5}, std::pair{0, 6}}) {
        in.weight(i, j) = in.weight(j, i) = 0;
        in.range_m(i, j) = in.range_m(j, i) = std::numeric_limits<double>::quiet_NaN();
      }
    }
    out.push_back(way.push(in));
  }
  ASSERT_EQ(out[2].status, SolveStatus::kOk);
  ASSERT_EQ(out[3].status, SolveStatus::kOk);
  EXPECT_FALSE(out[3].located[4]);
  EXPECT_EQ(out[3].p_node0.col(4), Vec2::Zero());
  expect_matches_truth(out[3], sc, 3, 1e-9);
  ASSERT_TRUE(usable(out[4].status));  // SMACOF on the present links
  EXPECT_EQ(out[4].located, std::vector<bool>(8, true));
  expect_matches_truth(out[4], sc, 4, 1e-7);
  EXPECT_GT(out[4].iterations, 0);
  ASSERT_EQ(out[5].status, SolveStatus::kOk);
  expect_matches_truth(out[5], sc, 5, 1e-7);
}

TEST(Way, UnderLinkedNodeIsDroppedNotGuessed) {
  const std::uint64_t seed = 55;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario sc = make_scenario(6, {0.7}, 1.0, rng);
  Way way(7);
  for (int k = 0; k < 3; ++k) {
    WayInput in = input_of(sc, k, k == 2 ? Turn::kCounterClockwise : Turn::kUnknown);
    in.weight = MatX::Ones(7, 7);
    in.weight.diagonal().setZero();
    for (int j = 0; j < 7; ++j)  // node 6 keeps links to 1 and 2 only: two mirror places
      if (j != 1 && j != 2 && j != 6) in.weight(6, j) = in.weight(j, 6) = 0;
    const WayEpoch e = way.push(in);
    EXPECT_FALSE(e.located[6]);
    if (k == 2) {
      ASSERT_EQ(e.status, SolveStatus::kOk);
      expect_matches_truth(e, sc, 2, 1e-6);
    }
  }
}

TEST(Way, Node0FailureSkipsTheEpochAndTheTurnAcrossIt) {
  const std::uint64_t seed = 56;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario sc = make_scenario(5, {0.8, 0.8, 0.8, 0.8}, 1.0, rng);
  Way way(6);
  way.push(input_of(sc, 0, Turn::kUnknown));
  WayInput in = input_of(sc, 1, Turn::kUnknown);
  in.node_ok.assign(6, true);
  in.node_ok[0] = false;
  const WayEpoch e1 = way.push(in);
  EXPECT_EQ(e1.status, SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(e1.path.size(), 1u);
  // The turn at epoch 1 cannot be used (node 0 was not located there).
  const WayEpoch e2 = way.push(input_of(sc, 2, Turn::kCounterClockwise));
  EXPECT_EQ(e2.status, SolveStatus::kAmbiguousFlip);
  EXPECT_FALSE(e2.flip_resolved);
  way.push(input_of(sc, 3, Turn::kUnknown));
  const WayEpoch e4 = way.push(input_of(sc, 4, Turn::kCounterClockwise));
  ASSERT_EQ(e4.status, SolveStatus::kOk);
  Scenario frame = sc;  // the x-axis is node 0's first located step: epoch 0 to epoch 2
  const Vec2 first = sc.path[2] - sc.path[0];
  frame.heading0 = std::atan2(first.y(), first.x());
  expect_matches_truth(e4, frame, 4, 1e-9);
  EXPECT_EQ(e4.path_epoch, (std::vector<int>{0, 2, 3, 4}));
}

TEST(Way, TooFewNodesAndInvalidValues) {
  const std::uint64_t seed = 57;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario sc = make_scenario(4, {0.8}, 1.0, rng);
  Way way(5);
  WayInput in = input_of(sc, 0, Turn::kUnknown);
  in.node_ok = {true, false, true, false, true};  // 3 nodes left
  EXPECT_EQ(way.push(in).status, SolveStatus::kTooFewMeasurements);
  WayInput bad = input_of(sc, 0, Turn::kUnknown);
  bad.range_m(1, 2) = std::numeric_limits<double>::quiet_NaN();
  const WayEpoch e = way.push(bad);
  EXPECT_EQ(e.status, SolveStatus::kInvalidInput);
  EXPECT_TRUE(e.p_node0.allFinite());
  EXPECT_THROW(Way(3), PreconditionError);
  WayInput wrong = input_of(sc, 0, Turn::kUnknown);
  wrong.range_m = MatX::Zero(4, 4);
  EXPECT_THROW(way.push(wrong), PreconditionError);
  WayOptions o;
  o.min_spread_ratio = 1.5;
  EXPECT_EQ(o.validate(), "min_spread_ratio: must be in [0, 1)");
}

TEST(Way, ManyNodes) {
  const std::uint64_t seed = 58;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario sc = make_scenario(39, {-1.1, 0.3}, 1.5, rng);
  Way way(40);
  for (int k = 0; k < 4; ++k) {
    const WayEpoch e = way.push(input_of(sc, k, k == 2 ? Turn::kClockwise : Turn::kUnknown));
    if (k >= 2) {
      ASSERT_EQ(e.status, SolveStatus::kOk);
      expect_matches_truth(e, sc, k, 1e-9);
    }
  }
}

TEST(Way, NoisyRangesStayNearTheTruth) {
  // sigma 0.1 m, the thesis's experimental figure; steps of 1.5 m and a 60 degree turn.
  const std::uint64_t seed = 59;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Scenario sc = make_scenario(5, {1.05, -0.6}, 1.5, rng);
  Way way(6);
  WayEpoch e;
  for (int k = 0; k < 4; ++k) {
    WayInput in = input_of(sc, k, k == 2 ? Turn::kCounterClockwise : Turn::kUnknown);
    in.range_m = testing::with_noise(in.range_m, 0.1, rng);
    e = way.push(in);
  }
  ASSERT_EQ(e.status, SolveStatus::kOk);
  expect_matches_truth(e, sc, 3, 1.0);
}

TEST(Way, MonteCarloShapeErrorAndFlipRate) {
  // 1000 seeded layouts (4 static nodes in 15 x 15 m, steps of 1.5 m, a 57 degree turn), ranges
  // with sigma 0.1 m. The map's shape error (after the best rotation: node 0's frame itself
  // carries the heading error of one noisy step) is ~1.25 sigma per node (2-D RMS), i.e. ~0.9
  // sigma per axis, as Table 2.2's 72-88 mm at 100 mm; a wrong flip is rare.
  const std::uint64_t seed = 60;
  print_seed(seed);
  uwb::Rng rng(seed);
  const double sigma = 0.1;
  int ok = 0, wrong_flip = 0;
  double sum2 = 0, frame2 = 0;
  for (int t = 0; t < 1000; ++t) {
    const double turn = t % 2 ? 1.0 : -1.0;
    const Scenario sc = make_scenario(4, {turn}, 1.5, rng);
    Way way(5);
    WayEpoch e;
    for (int k = 0; k < 3; ++k) {
      WayInput in = input_of(sc, k, k == 2 ? turn_of(turn) : Turn::kUnknown);
      in.range_m = testing::with_noise(in.range_m, sigma, rng);
      e = way.push(in);
    }
    if (e.status != SolveStatus::kOk) continue;
    ++ok;
    Points<2> truth(2, 5);
    for (int i = 0; i < 5; ++i) truth.col(i) = sc.in_frame(sc.nodes_at(2).col(i));
    ProcrustesOptions po;
    po.allow_reflection = true;
    const Alignment<2> al = align_procrustes<2>(e.p_node0, truth, VecX(), po);
    if (al.dst_T_src.reflection()) {
      ++wrong_flip;
      continue;
    }
    sum2 += al.rms_m * al.rms_m;
    frame2 += (e.p_node0 - truth).squaredNorm() / 5;  // in node 0's frame, heading error included
  }
  const double rms = std::sqrt(sum2 / (ok - wrong_flip));
  const double frame_rms = std::sqrt(frame2 / (ok - wrong_flip));
  std::printf("[ result   ] %d/1000 ok, shape rms %.0f mm, in node 0's frame %.0f mm, "
              "wrong flips %d\n",
              ok, rms * 1e3, frame_rms * 1e3, wrong_flip);
  EXPECT_GT(ok, 950);
  EXPECT_GT(rms, 0.8 * sigma);
  EXPECT_LT(rms, 2.0 * sigma);
  EXPECT_LE(wrong_flip, 10);
}

}  // namespace
}  // namespace uwb::relative
