/// @file robust.hpp
/// Robust multilateration (ranges and TDoA): outliers detected and excluded by a chi-square
/// test of the normalised residuals u_i = r_i / sigma_i, then M-estimation by IRLS (Huber,
/// Cauchy or Tukey loss, loss.hpp) on the measurements kept.
///
///  - Detection: the kept set fails when sum u_i^2 exceeds the chi-square quantile at
///    RobustOptions::exclusion_probability (0.999), n_kept - dim degrees of freedom (TDoA: the
///    whitened cost with the pairs' covariance).
///  - Exclusion: the fewest measurements whose removal leaves a set that passes; ties between
///    such sets go to positive outliers (NLoS lengthens), then to a solution inside the anchors'
///    bounding box, then to the smaller cost (src/solve/robust_range.cpp says how sets are
///    searched and why; gate_sigma and reopen_sigma serve its greedy search for large sets).
///  - Scale: the IRLS weights take u / s, s = max(1, MAD scale of the kept residuals) fixed at
///    the start (RobustOptions::mad_scale): the given sigma is a floor, the residuals can only
///    widen it. The tests (detection, final) always use the given sigma: they test that model.
///  - Convergence: IRLS stops on a step below 1e-4 of the smallest sigma or a flat robust cost
///    (it cannot cycle: the scale is fixed, so each round lowers a fixed objective); each round
///    also tries Newton's step on that objective (curvature psi', not IRLS's psi/u), taken when it
///    lowers it, so a direction governed by a clipped residual does not crawl (ranges); the search
///    for what to reject is decided by the test, never by an iteration count.
///  - Status: kOk; kMaxIterations when IRLS did not converge in max_irls_iterations rounds;
///    kInconsistent when the kept set fails the test at consistency_probability (0.9999) at the
///    end (the budget spent, or nothing beyond the gate): the estimate and residuals are
///    reported, the covariance is zero; the plain solvers' statuses otherwise.
/// Result::weights and Result::rejected say what was done.
#pragma once

#include <span>

#include "uwb/solve/problem.hpp"

namespace uwb::solve {

Result solve_robust(std::span<const RangeObs> obs, const Options& opts = {},
                    const RobustOptions& robust = {}, const Vec3* initial = nullptr);

/// The same for range differences (weights on whitened residuals).
Result solve_tdoa_robust(const TdoaProblem& problem, const Options& opts = {},
                         const RobustOptions& robust = {}, const Vec3* initial = nullptr);

}  // namespace uwb::solve
