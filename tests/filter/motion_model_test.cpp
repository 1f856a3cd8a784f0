// Process models (include/uwb/model/): constant velocity (exact discretisation: F and Q against
// a numerical integral of e^(A s) G G^T e^(A s)^T q), random walk (thesis eq. (2.27)) and the
// leader-follower relative motion (thesis eq. (3.6)); every predict() Jacobian against central
// differences.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/model/constant_velocity.hpp"
#include "uwb/model/random_walk.hpp"
#include "uwb/model/relative_motion.hpp"

namespace uwb::model {
namespace {

constexpr double kStep = 1e-6;    // central-difference step
constexpr double kJacTol = 1e-8;  // analytic vs numerical Jacobian (max abs entry)

template <class Model>
typename Model::Matrix numeric_jacobian(const Model& m, const typename Model::State& x) {
  typename Model::Matrix J;
  for (int k = 0; k < Model::kDim; ++k) {
    typename Model::State d = Model::State::Zero();
    d(k) = kStep;
    J.col(k) = (m.predict(x + d) - m.predict(x - d)) / (2 * kStep);
  }
  return J;
}

template <class Model>
void expect_jacobian_matches(const Model& m, uwb::Rng& rng) {
  for (int t = 0; t < 50; ++t) {
    typename Model::State x;
    for (int i = 0; i < Model::kDim; ++i) x(i) = rng.uniform(-5, 5);
    typename Model::Matrix J;
    const auto fx = m.predict(x, &J);
    EXPECT_LT((fx - m.predict(x)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((J - numeric_jacobian(m, x)).cwiseAbs().maxCoeff(), kJacTol);
  }
}

TEST(ConstantVelocity, QIsTheExactIntegralOfWhiteAcceleration) {
  // Q = int_0^dt Phi(s) G G^T Phi(s)^T q ds with Phi(s) = [I sI; 0 I], G = [0; I]; midpoint rule.
  for (double dt : {0.01, 0.1, 1.0, 2.5}) {
    const ConstantVelocity3D cv{dt, 0.7};
    Eigen::Matrix<double, 6, 6> Qn = Eigen::Matrix<double, 6, 6>::Zero();
    const int steps = 20000;
    for (int i = 0; i < steps; ++i) {
      const double s = (i + 0.5) * dt / steps;
      Eigen::Matrix<double, 6, 3> PhiG;
      PhiG << s * Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity();
      Qn += PhiG * PhiG.transpose() * 0.7 * dt / steps;
    }
    EXPECT_LT((cv.noise() - Qn).cwiseAbs().maxCoeff(), 1e-8 * (1 + dt * dt * dt)) << dt;
    // F = e^(A dt) = [I dt I; 0 I] and predict moves p by v dt.
    Eigen::Matrix<double, 6, 1> x;
    x << 1, 2, 3, 0.5, -1, 2;
    const auto y = cv.predict(x);
    EXPECT_NEAR(y(0), 1 + 0.5 * dt, 1e-15);
    EXPECT_NEAR(y(2), 3 + 2 * dt, 1e-15);
    EXPECT_EQ(y.tail<3>(), x.tail<3>());
    EXPECT_LT((cv.transition() * x - y).norm(), 1e-15);
  }
  // dt = 0: identity, no noise.
  const ConstantVelocity2D still{0.0, 3.0};
  EXPECT_EQ(still.transition(), (Eigen::Matrix4d::Identity()));
  EXPECT_EQ(still.noise().norm(), 0.0);
  // Integer nanoseconds in, seconds inside the model.
  EXPECT_DOUBLE_EQ(ConstantVelocity2D::from_dt_ns(25'000'000, 1.0).dt_s, 0.025);
}

TEST(ConstantVelocity, QIsPositiveDefiniteForPositiveStep) {
  const ConstantVelocity2D cv{0.05, 0.2};
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(cv.noise());
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(ProcessModelJacobians, AgainstCentralDifferences) {
  const std::uint64_t seed = 2024;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  expect_jacobian_matches(ConstantVelocity2D{0.1, 1.0}, rng);
  expect_jacobian_matches(ConstantVelocity3D{0.37, 1.0}, rng);
  expect_jacobian_matches(RandomWalk<2>{0.2, 1.5}, rng);
  expect_jacobian_matches(RelativeMotion2D{0.05, 0.3, 2.0, Eigen::Vector2d(0.1, -0.05)}, rng);
  expect_jacobian_matches(RelativeMotion2D{0.05, -2.9}, rng);
}

TEST(RandomWalk, Eq2_27NoiseGrowsWithDtSquared) {
  const RandomWalk<2> rw{0.2, 1.5};  // sigma_eta 1.5 m/s over 0.2 s: step sigma 0.3 m
  EXPECT_NEAR(rw.noise()(0, 0), 0.09, 1e-15);
  EXPECT_EQ(rw.noise()(0, 1), 0.0);
  EXPECT_EQ(rw.predict(Eigen::Vector2d(3, 4)), Eigen::Vector2d(3, 4));
}

TEST(RelativeMotion, Eq3_6RotatesAWorldFixedLeaderAgainstTheYaw) {
  // A leader fixed in the world at (3, 1); the UAV at the origin turns by dyaw per step. In the
  // body frame the leader is Rot(-theta_k) p_world; eq. (3.6) must propagate exactly that.
  const Eigen::Vector2d p_world(3, 1);
  double theta = 0.2;
  auto body = [&](double th) {
    Eigen::Matrix2d Rt;
    Rt << std::cos(th), std::sin(th), -std::sin(th), std::cos(th);  // Rot(theta)^T
    return Eigen::Vector2d(Rt * p_world);
  };
  Eigen::Vector2d p = body(theta);
  for (int k = 0; k < 20; ++k) {
    const double dyaw = 0.05 * std::sin(0.7 * k) + 0.02;
    const RelativeMotion2D f{0.05, dyaw};
    p = f.predict(p);
    theta += dyaw;
    EXPECT_LT((p - body(theta)).norm(), 1e-12) << k;
  }
  // Q of (3.6) with the thesis's v_m = 2 m/s and dt = 0.05 s: (0.1 m)^2.
  const RelativeMotion2D f{0.05, 0.0};
  EXPECT_NEAR(f.noise()(0, 0), 0.01, 1e-15);
  EXPECT_NEAR(f.noise()(1, 1), 0.01, 1e-15);
  EXPECT_EQ(f.noise()(0, 1), 0.0);
  // The translation extension: a UAV stepping 0.1 m forward sees the leader 0.1 m closer.
  const RelativeMotion2D g{0.05, 0.0, 2.0, Eigen::Vector2d(0.1, 0)};
  EXPECT_LT((g.predict(Eigen::Vector2d(3, 1)) - Eigen::Vector2d(2.9, 1)).norm(), 1e-15);
}

}  // namespace
}  // namespace uwb::model
