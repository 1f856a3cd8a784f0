/// @file smacof.hpp
/// Metric MDS by stress majorization (SMACOF, de Leeuw 1977; Borg & Groenen 2005, ch. 8):
/// minimises the raw stress sum_{i<j} w_ij (delta_ij - ||x_i - x_j||)^2 over the present links,
/// by the Guttman transform X <- V^+ B(Z) Z, which never increases the stress.
///
/// This is what the issue asks for where links are missing (a weighted stress with w_ij = 0 on
/// missing links) and the same majorization that the swarm's distributed update (3.29)-(3.31)
/// runs agent by agent (distributed_majorization.hpp). Start: the classical solution (2.7), on
/// the shortest-path completion when links are missing.
///
/// Speed: V^+ is applied through M = (V + 11^T/n)^{-1}, factorised (LLT) once per call; with all
/// weights 1 it is 1/n and no matrix is formed. B(Z) Z is accumulated pair by pair without
/// forming B. No allocation inside the iteration.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uwb/relative/classical_mds.hpp"
#include "uwb/relative/embedding.hpp"

namespace uwb::relative {

/// Options of SMACOF, with defaults.
struct SmacofOptions {
  int max_iterations = 300;              ///< stop here (kMaxIterations); sklearn's default
  double relative_tolerance = 1e-9;      ///< converged when (s_prev - s) <= tol * s_prev
  double absolute_tolerance_m2 = 1e-20;  ///< ... or when the stress is below this (exact fit)
  MdsOptions classical;                  ///< for the classical start
  /// With missing links (and no `init`), SMACOF also runs from this many random starts (uniform
  /// in a square / cube as wide as the largest range, drawn from `seed`) and keeps the lowest
  /// stress: the shortest-path start of a sparse graph can lead to a local minimum.
  int restarts = 8;
  std::uint64_t seed = 1;                ///< for the random starts (fixed: results repeat)
  /// With missing links, check generic global rigidity of the link graph
  /// (globally_rigid, rigidity.hpp) and return kNotRigid when it fails.
  bool check_rigidity = true;

  std::string validate() const;
};

/// SMACOF on the n x n ranges `range_m` (metres) with link weights `weight` (empty: all 1;
/// 0: missing link). Starts from `init` (D x n) when given, else from the classical solution.
/// Status: kOk (converged), kMaxIterations, kTooFewMeasurements (n < D + 1), kNotRigid (the
/// link graph disconnected, or a node with fewer than D + 1 links, whose position a mirror or a
/// rotation about its neighbours would leave undetermined: underdetermined_nodes lists them),
/// kDegenerateGeometry (the solution is collinear in 2-D / coplanar in 3-D), kInvalidInput
/// (a present link with a non-finite range, negative or non-finite weights). A negative range
/// (noise on a link shorter than its sigma) counts as 0.
/// With missing links, kNotRigid also when the graph is not generically globally
/// rigid (another map fits the same links exactly) and opts.check_rigidity is set.
template <int D>
Embedding<D> smacof(const MatX& range_m, const MatX& weight, const SmacofOptions& opts = {},
                    const Points<D>* init = nullptr);

/// The nodes of `smacof`'s kNotRigid rule: nodes with fewer than D + 1 links.
template <int D>
std::vector<int> underdetermined_nodes(const MatX& weight, int n);

}  // namespace uwb::relative
