/// @file distributed_majorization.hpp
/// The swarm's distributed, uncertainty-aware MDS, thesis section 3.3.2, eqs. (3.28)-(3.31)
/// (after dwMDS, Costa, Patwari & Hero 2006, the thesis's [186]).
///
/// q agents; the moving ones (n) update their positions, the hovering ones (m = q - n) keep
/// theirs. Moving agent i knows only its own row of the range matrix (3.20) and minimises
///   S_i = sum_{j moving} w_ij (r_ij - d_ij)^2 + sum_{j hovering} 2 w_ij (r_ij - d_ij)^2
///         + gamma_i ||p_i - p_i^(0)||^2                                              (3.28)
/// by the majorization step p_i <- (gamma_i p_i^(0) + X b_i) / a_i (3.29), a_i of (3.30),
/// b_i of (3.31), X the estimates exchanged after the previous iteration. It stops on the
/// accumulated cost S_a,i = sum_k S_i^(k) (see StopRule). d_ij = 0 gives the ratio r/d the
/// value 0 (the choice of SMACOF and dwMDS: any unit vector majorizes there).
///
/// The fixed points of the agents' updates are the stationary points of the centralised cost
///   F = sum_{i<j, both moving} w_ij (r_ij - d_ij)^2 + sum_{i moving, j hovering} 2 w_ij (...)^2
///       + sum_{i moving} gamma_i ||p_i - p_i^(0)||^2,
/// because F restricted to p_i is S_i; `swarm_centralised` minimises F jointly (one Guttman-type
/// transform for all moving agents), the reference the distributed result is tested against.
#pragma once

#include <string>
#include <vector>

#include "uwb/relative/embedding.hpp"

namespace uwb::relative {

/// Stopping rule of an agent.
enum class StopRule {
  /// |S_i^(k) - S_i^(k-1)| <= delta: the cost reaches its steady state (our default reading of
  /// "the accumulated cost tends towards a limiting, steady state value").
  kCostSteady,
  /// |S_a,i^(k) - S_a,i^(k-1)| <= delta as printed; that difference is S_i^(k) itself, so this
  /// stops only when the cost falls below delta (noise-free data, or a large delta).
  kAccumulatedAsPrinted,
};

/// Options, with defaults from the thesis's experiment (3.3.3) where it gives them.
struct SwarmOptions {
  double delta = 0.1;              ///< stopping criterion Delta (thesis: 0.1)
  StopRule rule = StopRule::kCostSteady;
  int max_iterations = 200;        ///< per agent; kMaxIterations when an agent reaches it

  std::string validate() const;
};

/// The problem seen by the swarm at one time l delta_t.
template <int D>
struct SwarmProblem {
  MatX range_m;               ///< q x q measured ranges r_ij (3.25) [m]
  MatX weight;                ///< q x q w_ij = 1 / sigma^2 (0: no link); symmetric, zero diag
  std::vector<bool> moving;   ///< q flags: true = moving (updated), false = hovering (fixed)
  VecX gamma;                 ///< q priors gamma_i >= 0 (thesis: 100 hovering, 4 moving)
  Points<D> prior;            ///< D x q prior estimates X^(0) (the previous time's estimates)
};

/// Result: the estimates and each agent's bookkeeping. Never NaN.
template <int D>
struct SwarmResult {
  Points<D> points;               ///< D x q estimates (hovering agents: their prior)
  VecX cost;                      ///< S_i at the last iterate (0 for hovering agents)
  VecX accumulated_cost;          ///< S_a,i
  std::vector<int> iterations;    ///< per agent (0 for hovering agents)
  int rounds = 0;                 ///< exchange rounds until every agent stopped
  SolveStatus status = SolveStatus::kInvalidInput;
};

/// Agent i's cost S_i (3.28) at the estimates `x`, from its own row only.
template <int D>
double agent_cost(int i, const SwarmProblem<D>& pb, const Points<D>& x);

/// Agent i's update (3.29)-(3.31): its new position from its own row of the ranges and weights,
/// its prior and the exchanged estimates `x`.
template <int D>
VecD<D> agent_update(int i, const SwarmProblem<D>& pb, const Points<D>& x);

/// The distributed algorithm: rounds in which every moving agent that has not stopped computes
/// agent_update from the estimates of the previous round, then all estimates are exchanged.
/// Starts from the prior. Status: kOk (every agent stopped by the rule), kMaxIterations,
/// kTooFewMeasurements (a moving agent with no link and gamma 0), kInvalidInput.
template <int D>
SwarmResult<D> swarm_distributed(const SwarmProblem<D>& pb, const SwarmOptions& opts = {});

/// The centralised reference: minimises F (above) over all moving agents jointly by
/// majorization, from the prior, until the relative decrease of F is below `rel_tol`.
template <int D>
SwarmResult<D> swarm_centralised(const SwarmProblem<D>& pb, int max_iterations = 10000,
                                 double rel_tol = 1e-15);

/// The centralised cost F at `x`.
template <int D>
double swarm_cost(const SwarmProblem<D>& pb, const Points<D>& x);

}  // namespace uwb::relative
