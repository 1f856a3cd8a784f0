// Tracking a walker from two-way ranges with the extended Kalman filter (docs/filters.md).
//
// Model. State x = [p; v] in the site frame, constant velocity driven by white acceleration
// (model::ConstantVelocity3D, q = 0.5 m^2/s^3, dt = 0.1 s); four anchors, one scalar range
// update per anchor and step (filter::RangeMeasurement, thesis eq. (3.1), sigma 0.1 m). Every
// 25th range is a multipath outlier 2 m too long (NLoS lengthens UWB ranges); the chi-square
// gate (p = 0.999) rejects it. At t = 10 s the walker "teleports" 4 m along x (a wrong anchor
// map reloaded, say). The gate rejects the ranges the jump made inconsistent; here some
// anchors' ranges stay close enough to pass, so the filter walks over on those (its covariance
// growing while the others are gated) and the re-open rule, which needs reopen_after = 5
// consecutive gated updates of the filter, does not have to fire. When every range is gated
// (tests/filter/kalman_test.cpp, KalmanGating.ReopensAfterATrueJump...) it does.
//
// Simulate, estimate, report: prints the RMSE before and after the jump, the update statuses
// counted, and how many steps the filter needed to come back within 0.3 m. Seed 1.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "uwb/filter/extended_kalman_filter.hpp"
#include "uwb/filter/random.hpp"
#include "uwb/filter/range_measurement.hpp"
#include "uwb/model/constant_velocity.hpp"

int main() {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  constexpr double kDt_s = 0.1, kSigma_m = 0.1, kOutlier_m = 2.0;
  constexpr int kSteps = 200, kJumpStep = 100;
  const std::vector<uwb::Vec3> anchors = {{0, 0, 2.5}, {10, 0, 0.5}, {10, 8, 2.5}, {0, 8, 0.5}};
  const uwb::model::ConstantVelocity3D motion{kDt_s, 0.5};
  uwb::filter::Rng rng(1);

  // Truth: a walk around the hall at 1 m/s, then the same walk shifted by 4 m in x.
  auto truth = [&](int k) {
    const double t = k * kDt_s, w = 1.0 / 3.0;
    uwb::Vec3 p(5 + 3 * std::cos(w * t), 4 + 3 * std::sin(w * t), 1.2);
    if (k >= kJumpStep) p.x() -= 4.0;
    return p;
  };

  Vec6 x0 = Vec6::Zero();
  x0.head<3>() = truth(0) + uwb::Vec3(0.3, -0.2, 0.1);
  const Mat6 P0 = Mat6::Identity();  // 1 m, 1 m/s
  uwb::filter::ExtendedKalmanFilter<6> ekf(x0, P0);  // default options: gate p = 0.999, K = 5

  std::map<std::string, int> counts;
  double se_before = 0, se_after = 0;
  int n_before = 0, n_after = 0, back_at = -1, range_index = 0;
  for (int k = 0; k < kSteps; ++k) {
    if (k > 0) ekf.predict(motion);
    const uwb::Vec3 p = truth(k);
    for (const uwb::Vec3& a : anchors) {
      double z = (p - a).norm() + kSigma_m * rng.normal();
      if (++range_index % 25 == 0) z += kOutlier_m;
      const auto r = ekf.update(uwb::filter::RangeMeasurement<6>{a, kSigma_m}, z);
      ++counts[std::string(uwb::filter::to_string(r.status))];
    }
    const double e2 = (ekf.state().head<3>() - p).squaredNorm();
    if (k >= 10 && k < kJumpStep) {
      se_before += e2;
      ++n_before;
    }
    if (k >= kJumpStep && back_at < 0 && e2 < 0.09) back_at = k - kJumpStep;
    if (k >= kJumpStep + 20) {
      se_after += e2;
      ++n_after;
    }
  }
  std::printf("EKF, constant velocity 3-D, %zu anchors, sigma %.2f m, every 25th range +%.1f m, 4 m jump at t = %.1f s\n",
              anchors.size(), kSigma_m, kOutlier_m, kJumpStep * kDt_s);
  std::printf("position RMSE before the jump %.3f m, after it (from 2 s on) %.3f m\n", std::sqrt(se_before / n_before),
              std::sqrt(se_after / n_after));
  std::printf("back within 0.3 m %d steps (%.1f s) after the jump\n", back_at, back_at * kDt_s);
  std::printf("updates:");
  for (const auto& [name, n] : counts) std::printf(" %s %d", name.c_str(), n);
  std::printf("\n");
  return 0;
}
