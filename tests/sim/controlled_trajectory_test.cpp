// The closed-loop body (controlled_trajectory.hpp): the velocity response and its limits, exact
// kinematics (position is the integral of velocity), a pure function of time up to the
// horizon, and set-points that would rewrite an observed past refused.
#include "uwb/sim/controlled_trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace uwb::sim {
namespace {

Pose start_at(const Vec3& p, double yaw = 0) {
  Pose s;
  s.p = p;
  s.yaw_rad = yaw;
  return s;
}

TEST(ControlledTrajectory, VelocityRespondsWithItsTimeConstantAndLimits) {
  PointMassParams pm;
  pm.a_max_mps2 = 100;  // no acceleration limit: a pure first-order response
  ControlledTrajectory tr(start_at(Vec3(1, 2, 1.5)), pm);
  tr.command(0, Vec3(1, 0, 0), 0);
  // First order with tau = 0.3 s, integrated with 1 ms Euler steps: (1 - h/tau)^(t/h).
  const double expect = 1 - std::pow(1 - pm.step_s / pm.tau_s, 300);
  EXPECT_NEAR(tr.at(0.3).v.x(), expect, 1e-9);
  EXPECT_NEAR(tr.at(0.3).v.x(), 1 - std::exp(-1.0), 2e-3);
  EXPECT_NEAR(tr.at(3.0).v.x(), 1.0, 1e-4);
  EXPECT_DOUBLE_EQ(tr.at(3.0).p.z(), 1.5);  // altitude held

  ControlledTrajectory fast(start_at(Vec3::Zero()), PointMassParams{});
  fast.command(0, Vec3(10, 0, 0), 0);  // beyond v_max: clamped at 2 m/s, accel at 4 m/s^2
  for (double t = 0; t < 3; t += 0.01) {
    EXPECT_LE(fast.at(t).v.head<2>().norm(), 2.0 + 1e-12);
    EXPECT_LE(fast.at(t).a.norm(), 4.0 + 1e-9);
  }
  EXPECT_NEAR(fast.at(3).v.x(), 2.0, 1e-12);
}

TEST(ControlledTrajectory, PositionIsTheIntegralOfVelocity) {
  ControlledTrajectory tr(start_at(Vec3(0, 0, 2)), PointMassParams{});
  tr.command(0, Vec3(1.5, -0.5, 0), 0.4);
  tr.command(1.2345, Vec3(-1, 1, 0.2), -2.0);  // yaw rate clamped at 1.5 rad/s
  // Simpson over 0.1 ms intervals aligned with the 1 ms steps: velocity is linear within each,
  // so the rule is exact and any gap is a kinematic inconsistency.
  Vec3 p = tr.at(0).p;
  const double dt = 1e-4;
  for (int k = 0; k < 30000; ++k) {
    const double t = k * dt;
    p += dt / 6 * (tr.at(t).v + 4 * tr.at(t + dt / 2).v + tr.at(t + dt).v);
  }
  EXPECT_LT((p - tr.at(3).p).norm(), 1e-9);
  EXPECT_NEAR(tr.at(3).yaw_rate_rps, -1.5, 1e-12);
  EXPECT_NEAR(tr.at(1.2).yaw_rad, 0.4 * 1.2, 1e-9);
}

TEST(ControlledTrajectory, SameAnswerWhateverTheQueryOrder) {
  auto make = [] {
    auto tr = std::make_unique<ControlledTrajectory>(start_at(Vec3(0, 0, 1), 0.3),
                                                     PointMassParams{});
    tr->command(0, Vec3(1, 1, 0), 0.2);
    return tr;
  };
  auto a = make(), b = make();
  const Pose late = a->at(2.5);
  const Pose early = a->at(0.7371);
  const Pose early_b = b->at(0.7371);
  EXPECT_EQ(early.p, early_b.p);
  EXPECT_EQ(early.v, early_b.v);
  EXPECT_EQ(early.yaw_rad, early_b.yaw_rad);
  EXPECT_EQ(late.p, b->at(2.5).p);
}

TEST(ControlledTrajectory, RefusesASetPointForAnObservedPast) {
  ControlledTrajectory tr(start_at(Vec3::Zero()), PointMassParams{});
  tr.at(1.0);
  EXPECT_GE(tr.horizon(), 1.0);
  EXPECT_THROW(tr.command(0.5, Vec3(1, 0, 0), 0), std::logic_error);
  EXPECT_NO_THROW(tr.command(tr.horizon(), Vec3(1, 0, 0), 0));
  EXPECT_THROW(tr.command(tr.horizon() + 1, Vec3(NAN, 0, 0), 0), std::invalid_argument);
  PointMassParams bad;
  bad.tau_s = 0;
  EXPECT_THROW(ControlledTrajectory(start_at(Vec3::Zero()), bad), std::invalid_argument);
  try {
    validate(bad);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "tau_s: must be > 0");
  }
}

}  // namespace
}  // namespace uwb::sim
