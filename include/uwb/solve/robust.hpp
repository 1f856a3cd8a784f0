/// @file robust.hpp
/// Robust multilateration: M-estimation by iteratively reweighted least squares (Huber, Cauchy
/// or Tukey loss on residuals normalised by sigma, scale from the MAD when asked), followed by
/// residual gating. A gated measurement is re-tested against every new estimate and re-enters
/// when its normalised residual falls below RobustOptions::reopen_sigma, so one bad start
/// cannot keep a good anchor out. Result::weights and Result::rejected say what was done.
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
