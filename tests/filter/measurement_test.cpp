// Measurement models of the filters: RangeMeasurement's Jacobian (3-D and 2-D with a known
// height, inside a [p; v] state) against central differences, its value at an anchor (zero
// Jacobian, never NaN), and PositionMeasurement's H = [I 0].
#include <gtest/gtest.h>

#include <cstdio>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/filter/position_measurement.hpp"
#include "uwb/filter/range_measurement.hpp"

namespace uwb::filter {
namespace {

constexpr double kStep_m = 1e-6;
constexpr double kJacTol = 1e-8;

template <class H>
Eigen::Matrix<double, H::kDim, H::State::RowsAtCompileTime> numeric_jacobian(const H& h,
                                                                             const typename H::State& x) {
  Eigen::Matrix<double, H::kDim, H::State::RowsAtCompileTime> J;
  for (int k = 0; k < x.size(); ++k) {
    typename H::State d = H::State::Zero();
    d(k) = kStep_m;
    J.col(k) = (h.predict(x + d) - h.predict(x - d)) / (2 * kStep_m);
  }
  return J;
}

TEST(RangeMeasurement, JacobianAgainstCentralDifferences) {
  const std::uint64_t seed = 7;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  for (int t = 0; t < 200; ++t) {
    const Vec3 a = rng.uniform_vector<3>(-10, 10);
    Eigen::Matrix<double, 6, 1> x6;
    for (int i = 0; i < 6; ++i) x6(i) = rng.uniform(-10, 10);
    const RangeMeasurement<6> h3{a, 0.1};
    Eigen::Matrix<double, 1, 6> J6;
    EXPECT_NEAR(h3.predict(x6, &J6)(0), (x6.head<3>() - a).norm(), 1e-12);
    EXPECT_LT((J6 - numeric_jacobian(h3, x6)).cwiseAbs().maxCoeff(), kJacTol) << t;
    EXPECT_EQ(J6.tail<3>().norm(), 0.0);  // velocities do not enter a range

    Eigen::Matrix<double, 4, 1> x4;
    for (int i = 0; i < 4; ++i) x4(i) = rng.uniform(-10, 10);
    const RangeMeasurement<4, 2> h2{a, 0.1, 1.2};
    Eigen::Matrix<double, 1, 4> J4;
    const double r = h2.predict(x4, &J4)(0);
    EXPECT_NEAR(r, (Vec3(x4(0), x4(1), 1.2) - a).norm(), 1e-12);
    EXPECT_LT((J4 - numeric_jacobian(h2, x4)).cwiseAbs().maxCoeff(), kJacTol) << t;
  }
}

TEST(RangeMeasurement, AtTheAnchorTheJacobianIsZeroNotNaN) {
  const RangeMeasurement<6> h{Vec3(1, 2, 3), 0.1};
  Eigen::Matrix<double, 6, 1> x;
  x << 1, 2, 3, 0, 0, 0;
  Eigen::Matrix<double, 1, 6> J;
  EXPECT_EQ(h.predict(x, &J)(0), 0.0);
  EXPECT_TRUE(J.allFinite());
  EXPECT_EQ(J.norm(), 0.0);
  EXPECT_NEAR(h.noise()(0, 0), 0.01, 1e-15);
}

TEST(PositionMeasurement, PicksThePositionOfTheState) {
  PositionMeasurement<4, 2> h;
  h.cov_m2 = thesis_leader_fix_cov_m2();
  Eigen::Vector4d x(1, 2, 3, 4);
  Eigen::Matrix<double, 2, 4> J;
  EXPECT_EQ(h.predict(x, &J), Eigen::Vector2d(1, 2));
  Eigen::Matrix<double, 2, 4> H;
  H << 1, 0, 0, 0, 0, 1, 0, 0;
  EXPECT_EQ(J, H);
  EXPECT_EQ(h.observation(), H);
  EXPECT_LT((numeric_jacobian(h, x) - H).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(h.noise()(0, 0), 0.627, 1e-15);
}

}  // namespace
}  // namespace uwb::filter
