/// @file range_dispatch.hpp
/// Internal: runs an algorithm of FixedMultilateration on the right instantiation for a span of
/// RangeObs (fixed capacity for n <= kFixedCapacity, heap storage above) and converts its
/// FixedSolution into a Result. Used by multilateration.cpp and robust_range.cpp so that each
/// algorithm has one implementation.
#pragma once

#include <cmath>
#include <span>

#include "uwb/core/check.hpp"
#include "uwb/solve/fixed_multilateration.hpp"
#include "uwb/solve/problem.hpp"

namespace uwb::solve::detail {

/// Result for a problem that did not load (bad input, too few anchors): the finite anchors'
/// centroid (or the origin), zero covariance, zero residuals and weights.
inline Result unloaded_result(std::span<const RangeObs> obs, const Options& opts,
                              SolveStatus status) {
  Result r;
  r.status = status;
  Vec3 c = Vec3::Zero();
  int k = 0;
  for (const RangeObs& o : obs)
    if (detail::all_finite(o.anchor)) {
      c += o.anchor;
      ++k;
    }
  if (k > 0) c /= k;
  if (opts.dim == 2) c.z() = opts.known_height_m.value_or(0.0);
  r.p_world = c;
  r.residuals_m = VecX::Zero(static_cast<Eigen::Index>(obs.size()));
  r.weights = VecX::Zero(static_cast<Eigen::Index>(obs.size()));
  return r;
}

/// Converts a solution of solver `s` to a Result (residuals measured - predicted at the
/// estimate, weights from the solver, cov zero unless usable).
template <class Solver, int Dim>
Result to_result(const Solver& s, const FixedSolution<Dim>& sol) {
  Result r;
  r.status = sol.status;
  r.p_world = s.to_world(sol.p);
  if (usable(sol.status)) r.cov.template topLeftCorner<Dim, Dim>() = sol.cov;
  const int n = s.size();
  r.residuals_m.resize(n);
  r.weights.resize(n);
  r.n_used = 0;
  for (int i = 0; i < n; ++i) {
    r.residuals_m(i) = s.range(i) - s.predict(i, sol.p);
    r.weights(i) = s.weights()(i);
    if (s.weights()(i) > 0) ++r.n_used;
  }
  r.iterations = sol.iterations;
  r.cost = sol.cost;
  if (!detail::all_finite(r.p_world) || !detail::all_finite(r.cov) || !detail::all_finite(r.residuals_m) ||
      !std::isfinite(r.cost)) {  // defensive: never hand out NaN
    r.p_world = s.to_world(s.centroid());
    r.cov.setZero();
    r.residuals_m.setZero();
    r.cost = 0;
    r.status = SolveStatus::kDiverged;
  }
  return r;
}

/// Loads `obs` into the right FixedMultilateration and calls `f(solver) -> Result`.
template <class F>
Result with_range_solver(std::span<const RangeObs> obs, const Options& opts, F&& f) {
  const std::string err = opts.validate();
  UWB_CHECK(err.empty(), err.c_str());
  auto run = [&](auto& solver) -> Result {
    const SolveStatus st = solver.load(obs, opts);
    if (st != SolveStatus::kOk) return unloaded_result(obs, opts, st);
    return f(solver);
  };
  const bool small = obs.size() <= static_cast<std::size_t>(kFixedCapacity);
  if (opts.dim == 3) {
    if (small) {
      FixedMultilateration<3, kFixedCapacity> s;
      return run(s);
    }
    FixedMultilateration<3, Eigen::Dynamic> s;
    return run(s);
  }
  if (small) {
    FixedMultilateration<2, kFixedCapacity> s;
    return run(s);
  }
  FixedMultilateration<2, Eigen::Dynamic> s;
  return run(s);
}

}  // namespace uwb::solve::detail
