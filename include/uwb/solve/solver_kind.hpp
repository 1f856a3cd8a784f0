/// @file solver_kind.hpp
/// The one choice of position solver shared by every per-epoch processor (solve::Locator,
/// solve::RangeTracker) and every face (the CLI's --solver, Python): its names, and the
/// dispatch to the solvers of multilateration.hpp, tdoa.hpp and robust.hpp.
///
/// For ranges: kLinear is eq. (3.4), kWls (3.11)-(3.13), kGaussNewton and kLevenbergMarquardt
/// iterate on (3.5), kRobust is the gated M-estimator of robust.hpp. For range differences the
/// TDoA solvers have no separate WLS or LM: kLinear is the closed-form first solution, kRobust the
/// robust TDoA solver, and kWls, kGaussNewton, kLevenbergMarquardt all run the weighted
/// Gauss-Newton of solve_tdoa (which damps its steps).
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>

#include "uwb/solve/problem.hpp"

namespace uwb::solve {

enum class SolverKind { kLinear, kWls, kGaussNewton, kLevenbergMarquardt, kRobust };

/// The names, in enum order: "lls", "wls", "gn", "lm", "robust" (the CLI's --solver values).
inline constexpr std::array<std::string_view, 5> kSolverKindNames = {"lls", "wls", "gn", "lm",
                                                                     "robust"};

/// The name of `kind` (one of kSolverKindNames).
std::string_view solver_name(SolverKind kind) noexcept;

/// The kind named `name` (kSolverKindNames; "linear" is accepted for kLinear), or nothing.
std::optional<SolverKind> parse_solver_kind(std::string_view name) noexcept;

/// Solves ranges with the chosen solver. `initial` starts the iterative ones (gn, lm, robust;
/// null: their own closed-form start); lls and wls ignore it. `robust` is used by kRobust only.
Result solve_ranges(SolverKind kind, std::span<const RangeObs> obs, const Options& opts = {},
                    const RobustOptions& robust = {}, const Vec3* initial = nullptr);

/// Solves range differences with the chosen solver (mapping in the file comment); same rules.
Result solve_differences(SolverKind kind, const TdoaProblem& problem, const Options& opts = {},
                         const RobustOptions& robust = {}, const Vec3* initial = nullptr);

}  // namespace uwb::solve
