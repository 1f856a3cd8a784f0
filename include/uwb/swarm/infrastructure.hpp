/// @file infrastructure.hpp
/// The swarm's own positions (the "infrastructure"), thesis 3.3.1-3.3.2, through uwb::relative:
///
///  - at l = 0 the initial guess X_0: classical MDS (3.20)-(3.22) of the measured ranges, then
///    the rotation (3.23), the flip (3.24) and the translation removed. The thesis takes this
///    step from WAY ([187]: one agent moves first with a known turn sense) and then "assume[s]
///    that the estimates X are without the rotational (3.23) and flipping (3.24) ambiguities
///    when the algorithm starts". We realise exactly that assumption: the MDS map is aligned by
///    relative::align_procrustes (reflection allowed) onto a reference configuration (in the
///    simulations, the true start), which fixes the gauge and leaves the map's shape error;
///  - at every later l the distributed majorization (3.28)-(3.31), relative::swarm_distributed,
///    with w_ij = 1 / sigma_rho^2, gamma_i = 100 for hovering and 4 for moving UAVs and the stop
///    rule Delta = 0.1 (thesis 3.3.3); hovering UAVs are not updated (thesis end of 3.3.2).
///
/// Ranges. The thesis works in the plane, with the UAVs at known heights (barometer, sonar);
/// measured ranges are 3-D, so they are projected with the known heights,
/// rho_planar = sqrt(max(0, rho^2 - (h_i - h_j)^2)) (planar_ranges).
#pragma once

#include <string>

#include "uwb/relative/distributed_majorization.hpp"
#include "uwb/swarm/roles.hpp"

namespace uwb::swarm {

/// Estimator settings; defaults from thesis 3.3.3.
struct InfrastructureOptions {
  double sigma_rho_m = 0.1;      ///< ranging sigma the weights assume: w_ij = 1 / sigma^2 [m]
  double gamma_hovering = 100;   ///< gamma_i = 1 / sigma_hat^2, sigma_hat = 0.1 m
  double gamma_moving = 4;       ///< gamma_i = 1 / (5 sigma_hat)^2
  relative::SwarmOptions majorization;  ///< Delta = 0.1, the accumulated-cost rule (see there)

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// Planar ranges from 3-D ranges (q x q) and the UAVs' known heights (q) [m]. Precondition:
/// sizes agree.
MatX planar_ranges(const MatX& range_m, const VecX& height_m);

/// The initial guess X_0.
struct InitialEstimate {
  relative::Points<2> p;       ///< 2 x q, in the reference's frame [m]
  double stress = 0;           ///< MDS raw stress [m^2]
  double align_rms_m = 0;      ///< residual of the alignment onto the reference [m]
  SolveStatus status = SolveStatus::kInvalidInput;  ///< MDS's, else the alignment's
};

/// X_0 from the planar ranges (q x q, complete) by classical MDS, rotation / flip / translation
/// removed against `reference` (2 x q). Never NaN: p is zero when the status is not usable.
/// Precondition: shapes agree, q >= 3.
InitialEstimate initial_infrastructure(const MatX& planar_range_m,
                                       const relative::Points<2>& reference);

/// The problem of (3.28) at one epoch: all links present with w = 1 / sigma_rho^2, gamma by
/// role, the prior as given. Precondition: opts valid, roles valid, shapes agree.
relative::SwarmProblem<2> infrastructure_problem(const MatX& planar_range_m,
                                                 const relative::Points<2>& prior,
                                                 const Roles& roles,
                                                 const InfrastructureOptions& opts);

/// One epoch l: swarm_distributed on infrastructure_problem. The hovering UAVs' columns are
/// their priors.
relative::SwarmResult<2> update_infrastructure(const MatX& planar_range_m,
                                               const relative::Points<2>& prior,
                                               const Roles& roles,
                                               const InfrastructureOptions& opts);

}  // namespace uwb::swarm
