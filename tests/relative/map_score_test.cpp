// A relative map scored against the truth (relative/map_score.hpp): noise-free graphs (complete
// or rigid with links missing) score zero error in 2-D and 3-D, whatever rigid motion and
// reflection the truth is given in; link-less nodes sit out; a non-rigid graph says so and is not
// scored; nodes without a truth are not scored; the group RMSE covers only the group.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_util.hpp"
#include "uwb/relative/map_score.hpp"

namespace uwb::relative {
namespace {

using testing::print_seed;
using testing::random_points;
using testing::ranges_of;

TEST(MapScore, NoiseFreeMapsScoreZeroInAnyFrame) {
  for (std::uint64_t seed = 91; seed < 96; ++seed) {
    print_seed(seed);
    uwb::Rng rng(seed);
    const int n = 8;
    const Points<2> p2 = random_points<2>(n, 10.0, rng);
    const Points<3> p3 = random_points<3>(n, 10.0, rng);
    // The truth in a mirrored, rotated and shifted frame: the score is up to an isometry.
    Mat2 R;
    R << std::cos(0.7), -std::sin(0.7), std::sin(0.7), std::cos(0.7);
    Points<2> t2 = (R * p2).colwise() + Vec2(3, -1);
    t2.row(1) *= -1;
    const MatX w = MatX::Ones(n, n) - MatX::Identity(n, n);
    std::vector<bool> valid(n, true), group(n, false);
    group[5] = group[6] = group[7] = true;
    const MapScore s2 = map_and_score<2>(ranges_of<2>(p2), w, t2, valid, group);
    ASSERT_TRUE(s2.scored) << to_string(s2.status);
    EXPECT_EQ(s2.nodes, n);
    EXPECT_LT(s2.rmse_m, 1e-7);
    EXPECT_LT(s2.rmse_group_m, 1e-7);
    const MapScore s3 = map_and_score<3>(ranges_of<3>(p3), w, p3, valid, group);
    ASSERT_TRUE(s3.scored) << to_string(s3.status);
    EXPECT_LT(s3.rmse_m, 1e-7);
    // Links missing but the graph rigid (two dropped of 28): still exact.
    MatX wm = w;
    wm(0, 1) = wm(1, 0) = wm(2, 5) = wm(5, 2) = 0;
    const MapScore sm = map_and_score<2>(ranges_of<2>(p2), wm, t2, valid, group);
    ASSERT_TRUE(sm.scored) << to_string(sm.status);
    EXPECT_LT(sm.rmse_m, 1e-6);
  }
}

TEST(MapScore, LinklessNodesSitOutAndNonRigidGraphsAreNotScored) {
  const std::uint64_t seed = 96;
  print_seed(seed);
  uwb::Rng rng(seed);
  const int n = 7;
  const Points<2> p = random_points<2>(n, 10.0, rng);
  MatX w = MatX::Ones(n, n) - MatX::Identity(n, n);
  w.row(6).setZero();
  w.col(6).setZero();  // node 6 has no link
  std::vector<bool> valid(n, true);
  valid[0] = false;    // no truth for node 0: mapped, not scored
  const MapScore s = map_and_score<2>(ranges_of<2>(p), w, p, valid, {});
  ASSERT_TRUE(s.scored);
  EXPECT_EQ(s.nodes, 6);
  EXPECT_EQ(s.mapped, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_LT(s.rmse_m, 1e-7);
  EXPECT_EQ(s.rmse_group_m, 0.0);
  // A node on two links only: a mirror about them fits as well.
  MatX w2 = MatX::Ones(n, n) - MatX::Identity(n, n);
  for (int j = 2; j < n; ++j) w2(0, j) = w2(j, 0) = 0;
  const MapScore nr = map_and_score<2>(ranges_of<2>(p), w2, p, std::vector<bool>(n, true), {});
  EXPECT_EQ(nr.status, SolveStatus::kNotRigid);
  EXPECT_FALSE(nr.scored);
  // Fewer than D + 1 linked nodes.
  MatX w3 = MatX::Zero(n, n);
  w3(0, 1) = w3(1, 0) = 1;
  const MapScore tf = map_and_score<2>(ranges_of<2>(p), w3, p, std::vector<bool>(n, true), {});
  EXPECT_EQ(tf.status, SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(tf.nodes, 2);
}

TEST(MapScore, NoisyMapScoresTheShapeError) {
  const std::uint64_t seed = 97;
  print_seed(seed);
  uwb::Rng rng(seed);
  const int n = 10;
  const Points<2> p = random_points<2>(n, 10.0, rng);
  // A deterministic 5 cm perturbation of the ranges (no normal draws needed).
  MatX r = ranges_of<2>(p);
    for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) r(i, j) = r(j, i) = r(i, j) + rng.uniform(-0.05, 0.05);
  const MatX w = MatX::Ones(n, n) - MatX::Identity(n, n);
  const MapScore s = map_and_score<2>(r, w, p, std::vector<bool>(n, true), {});
  ASSERT_TRUE(s.scored);
  EXPECT_GT(s.rmse_m, 1e-4);
  EXPECT_LT(s.rmse_m, 0.1);
}

}  // namespace
}  // namespace uwb::relative
