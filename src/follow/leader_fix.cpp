// The leader fix of thesis 3.1.1: bias compensation (3.2) -> (3.1) per anchor, the z = h
// projection, then LLS (3.4) or NLLS (3.5) through uwb::solve. See leader_fix.hpp.
#include "uwb/follow/leader_fix.hpp"

#include <algorithm>
#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/solve/multilateration.hpp"

namespace uwb::follow {

std::string LeaderFixOptions::validate() const {
  if (method != LeaderMethod::kLinear && method != LeaderMethod::kGaussNewton &&
      method != LeaderMethod::kLevenbergMarquardt)
    return "method: not a LeaderMethod";
  if (!std::isfinite(height_m)) return "height_m: must be finite";
  if (height_m < 0) return "height_m: must be >= 0 (height above ground, Z_u down)";
  if (max_iterations < 1) return "max_iterations: must be >= 1";
  if (!(step_tolerance_m > 0) || !std::isfinite(step_tolerance_m))
    return "step_tolerance_m: must be finite and > 0";
  return {};
}

namespace {

// The fallback estimate: centroid of the finite anchors, z = h, zero covariance.
LeaderFix fallback(std::span<const Vec3> uav_p_anchor, double h, SolveStatus status) {
  LeaderFix f;
  f.status = status;
  Vec2 c = Vec2::Zero();
  int k = 0;
  for (const Vec3& a : uav_p_anchor)
    if (a.allFinite()) {
      c += a.head<2>();
      ++k;
    }
  if (k > 0) c /= k;
  f.uav_p_leader = Vec3(c.x(), c.y(), h);
  return f;
}

}  // namespace

LeaderFix locate_leader(std::span<const Vec3> uav_p_anchor,
                        std::span<const std::vector<double>> ranges_m,
                        std::span<const model::RangeModel> models, const LeaderFixOptions& opts) {
  const std::string err = opts.validate();
  UWB_CHECK(err.empty(), err.c_str());
  UWB_CHECK(ranges_m.size() == uav_p_anchor.size(),
            "locate_leader: need one range list per anchor");
  UWB_CHECK(models.size() == 1 || models.size() == uav_p_anchor.size(),
            "locate_leader: need one RangeModel per anchor, or one for all");

  const double h = opts.height_m;
  std::vector<solve::RangeObs> obs;
  int anchors_with_ranges = 0;
  for (std::size_t i = 0; i < uav_p_anchor.size(); ++i) {
    if (ranges_m[i].empty()) continue;
    if (!uav_p_anchor[i].allFinite()) return fallback(uav_p_anchor, h, SolveStatus::kInvalidInput);
    ++anchors_with_ranges;
    const model::RangeModel& m = models[models.size() == 1 ? 0 : i];
    // eq. (3.2) -> (3.1): bias-compensated range and its sigma for every repeat rho_{i,j}.
    double sum_m = 0;
    double sigma_m = 0;
    for (double rho : ranges_m[i]) {
      if (!std::isfinite(rho)) return fallback(uav_p_anchor, h, SolveStatus::kInvalidInput);
      const model::RangeModel::Corrected c = m.correct(rho);
      if (!std::isfinite(c.range_m) || c.range_m < 0 || !(c.sigma_m > 0))
        return fallback(uav_p_anchor, h, SolveStatus::kInvalidInput);
      if (opts.average_repeats) {
        sum_m += c.range_m;
        sigma_m = std::max(sigma_m, c.sigma_m);
      } else {
        obs.push_back({uav_p_anchor[i], c.range_m, c.sigma_m});
      }
    }
    if (opts.average_repeats) {
      const double n = static_cast<double>(ranges_m[i].size());
      // sigma of the mean of m_i independent ranges (largest repeat sigma: conservative).
      obs.push_back({uav_p_anchor[i], sum_m / n, sigma_m / std::sqrt(n)});
    }
  }
  // Three anchors are the minimum for the planar fix without ambiguity (3.1.1).
  if (anchors_with_ranges < 3) return fallback(uav_p_anchor, h, SolveStatus::kTooFewMeasurements);

  solve::Options so;
  so.dim = 2;
  so.known_height_m = h;  // the conservative z = h projection
  so.max_iterations = opts.max_iterations;
  so.step_tolerance_m = opts.step_tolerance_m;

  solve::Result r;
  switch (opts.method) {
    case LeaderMethod::kLinear: r = solve::solve_linear(obs, so); break;
    case LeaderMethod::kGaussNewton: r = solve::solve_gauss_newton(obs, so); break;
    case LeaderMethod::kLevenbergMarquardt: r = solve::solve_levenberg_marquardt(obs, so); break;
  }
  LeaderFix f;
  f.status = r.status;
  f.uav_p_leader = Vec3(r.p_world.x(), r.p_world.y(), h);
  f.cov_m2 = r.cov.topLeftCorner<2, 2>();
  f.iterations = r.iterations;
  f.n_used = r.n_used;
  if (!f.uav_p_leader.allFinite() || !f.cov_m2.allFinite())
    return fallback(uav_p_anchor, h, SolveStatus::kDiverged);
  if (!usable(f.status)) f.cov_m2.setZero();
  return f;
}

}  // namespace uwb::follow
