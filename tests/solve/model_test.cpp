// Measurement models: TwrRange / TdoaRange Jacobians against central differences (random
// points, near an anchor, at an anchor), and the RangeModel bias/sigma correction with the
// thesis Table 3.4 preset.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/solve/problem.hpp"

namespace uwb::model {
namespace {

constexpr double kStep_m = 1e-6;     // central-difference step
constexpr double kJacTol = 1e-7;     // agreement of analytic and numerical derivatives

template <class Model>
Eigen::Matrix<double, 1, 3> numeric_jacobian(const Model& m, const Vec3& p) {
  Eigen::Matrix<double, 1, 3> J;
  for (int k = 0; k < 3; ++k) {
    Vec3 dp = Vec3::Zero();
    dp(k) = kStep_m;
    J(k) = (m.predict(p + dp) - m.predict(p - dp)) / (2 * kStep_m);
  }
  return J;
}

TEST(RangeModelJacobian, TwrAndTdoaAgainstCentralDifferences) {
  const std::uint64_t seed = 99;
  uwb::test::print_seed(seed);
  RecordProperty("seed", std::to_string(seed));
  uwb::Rng rng(seed);
  for (int t = 0; t < 200; ++t) {
    const Vec3 a = rng.uniform_vector<3>(-10, 10);
    const Vec3 b = rng.uniform_vector<3>(-10, 10);
    const Vec3 p = rng.uniform_vector<3>(-10, 10);
    Eigen::Matrix<double, 1, 3> J;
    const TwrRange twr{a};
    EXPECT_NEAR(twr.predict(p, &J), (p - a).norm(), 1e-12);
    EXPECT_LT((J - numeric_jacobian(twr, p)).norm(), kJacTol) << t;
    const TdoaRange tdoa{a, b};
    EXPECT_NEAR(tdoa.predict(p, &J), (p - b).norm() - (p - a).norm(), 1e-12);
    EXPECT_LT((J - numeric_jacobian(tdoa, p)).norm(), kJacTol) << t;
  }
  // Near an anchor (1 mm away) the gradient is still the unit vector.
  const TwrRange twr{Vec3(1, 2, 3)};
  Eigen::Matrix<double, 1, 3> J;
  twr.predict(Vec3(1.001, 2, 3), &J);
  EXPECT_NEAR(J(0), 1.0, 1e-12);
  EXPECT_LT((J - numeric_jacobian(twr, Vec3(1.001, 2, 3))).norm(), 1e-6);
  // At the anchor: zero, never NaN.
  EXPECT_EQ(twr.predict(Vec3(1, 2, 3), &J), 0.0);
  EXPECT_TRUE(J.allFinite());
  EXPECT_EQ(J.norm(), 0.0);
}

TEST(RangeModelCorrection, BiasInvertsAndSigmaAtCorrectedRange) {
  const RangeModel m{RangeBias{0.05, 0.01}, RangeSigma{0.02, 0.005, 0.01}};
  for (double rho : {0.5, 2.0, 10.0}) {
    const double measured = rho + m.bias(rho);
    const auto c = m.correct(measured);
    EXPECT_NEAR(c.range_m, rho, 1e-12);
    EXPECT_NEAR(c.sigma_m, 0.02 + 0.005 * rho, 1e-12);
  }
  std::vector<solve::RangeObs> obs = {{Vec3::Zero(), 3.0 + m.bias(3.0), 1.0},
                                      {Vec3::Ones(), 5.0 + m.bias(5.0), 1.0}};
  correct_all(obs, std::vector<RangeModel>{m});
  EXPECT_NEAR(obs[0].range_m, 3.0, 1e-12);
  EXPECT_NEAR(obs[1].range_m, 5.0, 1e-12);
  EXPECT_NEAR(obs[1].sigma_m, 0.045, 1e-12);
  // Per-anchor models: the second one leaves its range alone.
  std::vector<solve::RangeObs> two = {{Vec3::Zero(), 3.0 + m.bias(3.0), 1.0},
                                      {Vec3::Ones(), 5.0, 0.3}};
  correct_all(two, std::vector<RangeModel>{m, RangeModel{RangeBias{}, RangeSigma{0.3, 0, 0}}});
  EXPECT_NEAR(two[0].range_m, 3.0, 1e-12);
  EXPECT_NEAR(two[1].range_m, 5.0, 1e-12);
  EXPECT_NEAR(two[1].sigma_m, 0.3, 1e-12);
}

TEST(RangeModelCorrection, ThesisTable34Preset) {
  const RangeModel m = thesis_table_3_4_model();
  // Bias line is exact through the three measured points.
  EXPECT_NEAR(m.bias(1.0), 0.06, 1e-12);
  EXPECT_NEAR(m.bias(3.0), 0.10, 1e-12);
  EXPECT_NEAR(m.bias(7.0), 0.18, 1e-12);
  // Sigma: least-squares line floored at 0.0231 m.
  EXPECT_NEAR(m.sigma(1.0), 0.0231, 1e-12);
  EXPECT_NEAR(m.sigma(3.0), 0.05496, 1e-4);
  EXPECT_NEAR(m.sigma(7.0), 0.14938, 1e-4);
  EXPECT_NEAR(m.correct(7.18).range_m, 7.0, 1e-12);
}

}  // namespace
}  // namespace uwb::model
