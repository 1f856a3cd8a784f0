// The swarm's infrastructure estimate: MDS + gauge removal at l = 0, the distributed
// majorization (3.28)-(3.31) after (infrastructure.hpp).
#include "uwb/swarm/infrastructure.hpp"

#include <algorithm>
#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/relative/classical_mds.hpp"
#include "uwb/relative/procrustes.hpp"

namespace uwb::swarm {

std::string InfrastructureOptions::validate() const {
  if (!std::isfinite(sigma_rho_m) || !(sigma_rho_m > 0))
    return "sigma_rho_m: must be finite and > 0";
  if (!std::isfinite(gamma_hovering) || gamma_hovering < 0)
    return "gamma_hovering: must be finite and >= 0";
  if (!std::isfinite(gamma_moving) || gamma_moving < 0)
    return "gamma_moving: must be finite and >= 0";
  if (std::string e = majorization.validate(); !e.empty()) return "majorization." + e;
  return {};
}

MatX planar_ranges(const MatX& range_m, const VecX& height_m) {
  UWB_CHECK(range_m.rows() == range_m.cols() && range_m.rows() == height_m.size(),
            "planar_ranges: range_m must be q x q and height_m of size q");
  MatX out = range_m;
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    for (Eigen::Index j = 0; j < out.cols(); ++j) {
      const double dh = height_m(i) - height_m(j);
      const double r = range_m(i, j);
      out(i, j) = i == j ? 0.0 : std::sqrt(std::max(0.0, r * r - dh * dh));
    }
  return out;
}

InitialEstimate initial_infrastructure(const MatX& planar_range_m,
                                       const relative::Points<2>& reference) {
  const Eigen::Index q = reference.cols();
  UWB_CHECK(q >= 3, "initial_infrastructure: needs q >= 3");
  UWB_CHECK(planar_range_m.rows() == q && planar_range_m.cols() == q,
            "initial_infrastructure: planar_range_m must be q x q");
  InitialEstimate out;
  out.p = relative::Points<2>::Zero(2, q);
  // A negative range (noise on a short link) counts as 0, as everywhere in uwb::relative.
  const MatX r = planar_range_m.cwiseMax(0.0);
  const relative::Embedding<2> map = relative::classical_mds_ranges<2>(r);
  out.stress = map.stress;
  if (map.status != SolveStatus::kOk) {
    out.status = map.status;
    return out;
  }
  relative::ProcrustesOptions po;
  po.allow_reflection = true;  // the flip (3.24)
  const relative::Alignment<2> al =
      relative::align_procrustes<2>(map.points, reference, VecX(), po);
  out.align_rms_m = al.rms_m;
  if (al.status != SolveStatus::kOk) {
    out.status = al.status;
    return out;
  }
  out.p = al.dst_T_src.apply(map.points);
  out.status = SolveStatus::kOk;
  return out;
}

relative::SwarmProblem<2> infrastructure_problem(const MatX& planar_range_m,
                                                 const relative::Points<2>& prior,
                                                 const Roles& roles,
                                                 const InfrastructureOptions& opts) {
  UWB_CHECK(opts.validate().empty(), "infrastructure_problem: invalid InfrastructureOptions");
  UWB_CHECK(roles.validate().empty(), "infrastructure_problem: invalid Roles");
  const int q = roles.size();
  UWB_CHECK(prior.cols() == q && planar_range_m.rows() == q && planar_range_m.cols() == q,
            "infrastructure_problem: shapes must agree with the roles' q");
  relative::SwarmProblem<2> pb;
  pb.range_m = planar_range_m;
  // Thesis 3.3.2: all UAVs in line of sight, w_ij = 1 / sigma_rho^2, w_ii = 0.
  const double w = 1.0 / (opts.sigma_rho_m * opts.sigma_rho_m);
  pb.weight = MatX::Constant(q, q, w);
  pb.weight.diagonal().setZero();
  pb.moving = roles.moving_flags();
  pb.gamma = VecX(q);
  for (int i = 0; i < q; ++i)
    pb.gamma(i) = roles.moving(i) ? opts.gamma_moving : opts.gamma_hovering;
  pb.prior = prior;
  return pb;
}

relative::SwarmResult<2> update_infrastructure(const MatX& planar_range_m,
                                               const relative::Points<2>& prior,
                                               const Roles& roles,
                                               const InfrastructureOptions& opts) {
  return relative::swarm_distributed<2>(infrastructure_problem(planar_range_m, prior, roles, opts),
                                        opts.majorization);
}

}  // namespace uwb::swarm
