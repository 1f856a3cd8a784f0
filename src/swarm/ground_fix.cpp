// The ground entity's DTDoA fix from the swarm's broadcast estimates (ground_fix.hpp).
#include "uwb/swarm/ground_fix.hpp"

#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::swarm {

std::string GroundFixOptions::validate() const {
  if (reference < 0) return "reference: must be >= 0";
  if (!std::isfinite(ground_height_m)) return "ground_height_m: must be finite";
  if (!std::isfinite(toa_sigma_m) || !(toa_sigma_m > 0))
    return "toa_sigma_m: must be finite and > 0";
  if (max_iterations < 1) return "max_iterations: must be >= 1";
  return {};
}

VecX ground_ddiff(const std::vector<Vec3>& uav_p, const Vec3& p_ground, int reference) {
  const auto q = static_cast<int>(uav_p.size());
  UWB_CHECK(reference >= 0 && reference < q, "ground_ddiff: reference out of range");
  VecX d(q);
  const double dr = (p_ground - uav_p[static_cast<std::size_t>(reference)]).norm();
  for (int k = 0; k < q; ++k)
    d(k) = k == reference ? 0.0 : (p_ground - uav_p[static_cast<std::size_t>(k)]).norm() - dr;
  return d;
}

VecX simulate_ground_ddiff(const std::vector<Vec3>& uav_p, const Vec3& p_ground, int reference,
                           double toa_sigma_m, Rng& rng) {
  VecX d = ground_ddiff(uav_p, p_ground, reference);
  VecX e(d.size());
  for (Eigen::Index k = 0; k < e.size(); ++k) e(k) = toa_sigma_m * rng.normal();
  for (Eigen::Index k = 0; k < d.size(); ++k)
    if (k != reference) d(k) += e(k) - e(reference);
  return d;
}

GroundFix locate_ground(const std::vector<Vec3>& broadcast_p, const VecX& ddiff_m,
                        const GroundFixOptions& opts) {
  GroundFix out;
  const auto q = static_cast<int>(broadcast_p.size());
  if (!opts.validate().empty() || q < 3 || ddiff_m.size() != q || opts.reference >= q)
    return out;
  solve::TdoaProblem pb;
  pb.anchors = broadcast_p;
  pb.anchor_sigma_m.assign(static_cast<std::size_t>(q), opts.toa_sigma_m);
  for (int k = 0; k < q; ++k)
    if (k != opts.reference) pb.pairs.push_back({opts.reference, k, ddiff_m(k)});
  solve::Options so;
  so.dim = 2;
  so.known_height_m = opts.ground_height_m;
  so.max_iterations = opts.max_iterations;
  const solve::Result r = solve::solve_tdoa(pb, so);
  out.p = r.p_world.head<2>();
  out.cov = r.cov.topLeftCorner<2, 2>();
  out.iterations = r.iterations;
  out.status = r.status;
  return out;
}

double dtdoa_toa_sigma_m(const sync::DtdoaEstimatorSpec& spec, int slots) {
  UWB_CHECK(slots >= 1, "dtdoa_toa_sigma_m: slots must be >= 1");
  double v = 0;
  for (int k = 1; k <= slots; ++k) v += sync::dtdoa_difference_variance_m2(spec, k);
  return std::sqrt(v / slots / 2);
}

}  // namespace uwb::swarm
