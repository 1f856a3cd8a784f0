/// @file tdoa.hpp
/// Position from range differences (TDoA): a closed-form first solution (Chan's two-step
/// estimator when all pairs share a reference anchor, otherwise spherical interpolation on the
/// pairs re-expressed against a reference) and non-linear weighted LS refinement with the full
/// correlated covariance of the differences (TdoaProblem's noise model). Works with the tag
/// outside the anchors' convex hull. Uses the same Options / Result as multilateration.
/// One algorithm (detail::TdoaCore, detail/tdoa_core.hpp) on two storages: pair sets that share
/// one reference anchor (DTDoA) go through the allocation-free FixedTdoa of fixed_tdoa.hpp,
/// others through the dense storage (dynamic matrices, any pair graph and covariance).
#pragma once

#include "uwb/solve/problem.hpp"

namespace uwb::solve {

/// The closed-form / linear first solution only (Result::iterations == 0).
Result solve_tdoa_linear(const TdoaProblem& problem, const Options& opts = {});

/// Gauss-Newton on the whitened differences, started from `initial` or solve_tdoa_linear;
/// cov = (J^T C^-1 J)^-1.
Result solve_tdoa(const TdoaProblem& problem, const Options& opts = {},
                  const Vec3* initial = nullptr);

/// The same algorithm on the dense storage (any pair graph, any covariance, dynamic matrices).
/// solve_tdoa_linear / solve_tdoa use it when the fixed storage (fixed_tdoa.hpp: pairs sharing
/// one reference anchor, per-anchor sigma, at most kFixedTdoaCapacity pairs) does not apply;
/// called directly on a problem that fits both, it gives the fixed storage's status and
/// iteration count and its estimate to rounding.
Result solve_tdoa_linear_general(const TdoaProblem& problem, const Options& opts = {});
Result solve_tdoa_general(const TdoaProblem& problem, const Options& opts = {},
                          const Vec3* initial = nullptr);

/// Builds the pairs x pairs covariance of the problem's differences (its `covariance` if set).
MatX tdoa_covariance(const TdoaProblem& problem);

}  // namespace uwb::solve
