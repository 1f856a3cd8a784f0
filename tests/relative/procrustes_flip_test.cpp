// Procrustes alignment (relative/procrustes.hpp) and flip removal (flip.hpp): a known rigid
// motion recovered exactly in 2-D and 3-D, a reflection recovered only when allowed, weights
// dropping an outlier, the rank tests (coincident, collinear in 2-D and 3-D), too few points and
// invalid input; the turn angle's sign, Corollary 2's decision for both turn signs and both map
// handednesses, and the no-turn / short-step / unknown-turn cases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

#include "test_util.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/relative/flip.hpp"
#include "uwb/relative/procrustes.hpp"

namespace uwb::relative {
namespace {

using testing::print_seed;
using testing::random_points;

Mat2 rot2(double a) {
  Mat2 r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

TEST(Procrustes, RecoversAKnownRigidMotion2D) {
  const std::uint64_t seed = 21;
  print_seed(seed);
  uwb::Rng rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const Points<2> src = random_points<2>(2 + trial, 10.0, rng);
    const Mat2 r = rot2(rng.uniform(-std::numbers::pi, std::numbers::pi));
    const Vec2 t = 3 * rng.uniform_vector<2>(-std::numbers::pi, std::numbers::pi);
    const Points<2> dst = (r * src).colwise() + t;
    const Alignment<2> a = align_procrustes<2>(src, dst);
    ASSERT_EQ(a.status, SolveStatus::kOk);
    EXPECT_LT((a.dst_T_src.R - r).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((a.dst_T_src.t - t).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(a.rms_m, 1e-12);
    EXPECT_FALSE(a.dst_T_src.reflection());
  }
}

TEST(Procrustes, RecoversAKnownRigidMotion3D) {
  const std::uint64_t seed = 22;
  print_seed(seed);
  uwb::Rng rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const Points<3> src = random_points<3>(3 + trial, 10.0, rng);
    const Eigen::Vector4d qv = rng.normal_vector<4>();
    const Eigen::Quaterniond q(qv(0), qv(1), qv(2), qv(3));
    const Mat3 r = q.normalized().toRotationMatrix();
    const Vec3 t = 5 * rng.normal_vector<3>();
    const Points<3> dst = (r * src).colwise() + t;
    const Alignment<3> a = align_procrustes<3>(src, dst);
    ASSERT_EQ(a.status, SolveStatus::kOk);
    EXPECT_LT((a.dst_T_src.R - r).cwiseAbs().maxCoeff(), 1e-11);
    EXPECT_LT((a.dst_T_src.t - t).cwiseAbs().maxCoeff(), 1e-11);
  }
}

TEST(Procrustes, ReflectionOnlyWhenAllowed) {
  const std::uint64_t seed = 23;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Points<2> src = random_points<2>(6, 10.0, rng);
  Mat2 s;
  s << -1, 0, 0, 1;  // S of (2.9)
  const Mat2 r = rot2(0.7) * s;
  const Points<2> dst = (r * src).colwise() + Vec2(1, -2);
  ProcrustesOptions po;
  po.allow_reflection = true;
  const Alignment<2> a = align_procrustes<2>(src, dst, VecX(), po);
  ASSERT_EQ(a.status, SolveStatus::kOk);
  EXPECT_TRUE(a.dst_T_src.reflection());
  EXPECT_LT((a.dst_T_src.R - r).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(a.rms_m, 1e-12);
  const Alignment<2> proper = align_procrustes<2>(src, dst);
  EXPECT_FALSE(proper.dst_T_src.reflection());
  EXPECT_GT(proper.rms_m, 0.1);
}

TEST(Procrustes, ZeroWeightDropsAnOutlier) {
  const std::uint64_t seed = 24;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Points<2> src = random_points<2>(6, 10.0, rng);
  const Mat2 r = rot2(-1.2);
  Points<2> dst = (r * src).colwise() + Vec2(3, 4);
  dst.col(2) += Vec2(5, 5);
  VecX w = VecX::Ones(6);
  w(2) = 0;
  const Alignment<2> a = align_procrustes<2>(src, dst, w);
  ASSERT_EQ(a.status, SolveStatus::kOk);
  EXPECT_LT((a.dst_T_src.R - r).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(a.rms_m, 1e-12);
}

TEST(Procrustes, RankTests) {
  Points<2> line(2, 4);
  line << 0, 1, 2, 5, 0, 1, 2, 5;
  const Points<2> moved = (rot2(0.3) * line).colwise() + Vec2(1, 1);
  EXPECT_EQ(align_procrustes<2>(line, moved).status, SolveStatus::kOk);  // rotation is unique
  ProcrustesOptions po;
  po.allow_reflection = true;
  EXPECT_EQ(align_procrustes<2>(line, moved, VecX(), po).status,
            SolveStatus::kDegenerateGeometry);  // the mirror about the line fits as well
  Points<3> line3(3, 4);
  line3 << 0, 1, 2, 5, 0, 1, 2, 5, 0, 1, 2, 5;
  EXPECT_EQ(align_procrustes<3>(line3, line3).status, SolveStatus::kDegenerateGeometry);
  const Points<2> same = Points<2>::Ones(2, 4);
  EXPECT_EQ(align_procrustes<2>(same, same).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(align_procrustes<2>(Points<2>::Zero(2, 1), Points<2>::Zero(2, 1)).status,
            SolveStatus::kTooFewMeasurements);
  Points<2> bad = line;
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(align_procrustes<2>(bad, line).status, SolveStatus::kInvalidInput);
  EXPECT_THROW(align_procrustes<2>(line, Points<2>::Zero(2, 3)), PreconditionError);
}

TEST(Flip, TurnAngleSign) {
  EXPECT_NEAR(turn_angle_rad(Vec2(0, 0), Vec2(1, 0), Vec2(1, 1)), std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(turn_angle_rad(Vec2(0, 0), Vec2(1, 0), Vec2(1, -1)), -std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(turn_angle_rad(Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)), 0, 1e-15);
  // Invariant to the map's rotation, reversed by its reflection.
  const Vec2 a(0.3, -1), b(2, 0.5), c(2.5, 3);
  const Mat2 r = rot2(2.1);
  EXPECT_NEAR(turn_angle_rad(r * a, r * b, r * c), turn_angle_rad(a, b, c), 1e-12);
  const Mat2 s = Eigen::Vector2d(1, -1).asDiagonal();
  EXPECT_NEAR(turn_angle_rad(s * a, s * b, s * c), -turn_angle_rad(a, b, c), 1e-12);
}

TEST(Flip, DecisionForBothTurnSignsAndBothHandednesses) {
  const Vec2 p0(0, 0), p1(1, 0);
  for (double y : {1.0, -1.0}) {  // the map turns left (y > 0) or right
    const Vec2 p2(1.5, y);
    for (Turn known : {Turn::kCounterClockwise, Turn::kClockwise}) {
      const FlipDecision d = decide_flip(p0, p1, p2, known);
      ASSERT_EQ(d.status, SolveStatus::kOk);
      const bool map_left = y > 0;
      EXPECT_EQ(d.flip, map_left != (known == Turn::kCounterClockwise));
      // After the reflection, the map's turn has the known sign.
      Points<2> pts(2, 3);
      pts << p0, p1, p2;
      if (d.flip) pts = reflect_y(pts);
      const double beta = turn_angle_rad(pts.col(0), pts.col(1), pts.col(2));
      EXPECT_EQ(beta > 0, known == Turn::kCounterClockwise);
    }
  }
}

TEST(Flip, NoTurnShortStepOrUnknownTurnIsNotDecided) {
  EXPECT_EQ(decide_flip(Vec2(0, 0), Vec2(1, 0), Vec2(2, 0.01), Turn::kClockwise).status,
            SolveStatus::kAmbiguousFlip);  // ~0.6 degrees: below min_turn_rad
  EXPECT_EQ(decide_flip(Vec2(0, 0), Vec2(0.05, 0), Vec2(0.05, 1), Turn::kClockwise).status,
            SolveStatus::kAmbiguousFlip);  // 5 cm step: below min_step_m
  EXPECT_EQ(decide_flip(Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Turn::kUnknown).status,
            SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(decide_flip(Vec2(0, 0), Vec2(1, 0), Vec2(std::nan(""), 1), Turn::kClockwise).status,
            SolveStatus::kInvalidInput);
}

}  // namespace
}  // namespace uwb::relative
