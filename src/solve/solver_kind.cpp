// Names of the solver choice and its dispatch (solver_kind.hpp).
#include "uwb/solve/solver_kind.hpp"

#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::solve {

std::string_view solver_name(SolverKind kind) noexcept {
  return kSolverKindNames[static_cast<std::size_t>(kind)];
}

std::optional<SolverKind> parse_solver_kind(std::string_view name) noexcept {
  if (name == "linear") return SolverKind::kLinear;
  for (std::size_t i = 0; i < kSolverKindNames.size(); ++i)
    if (name == kSolverKindNames[i]) return static_cast<SolverKind>(i);
  return std::nullopt;
}

Result solve_ranges(SolverKind kind, std::span<const RangeObs> obs, const Options& opts,
                    const RobustOptions& robust, const Vec3* initial) {
  switch (kind) {
    case SolverKind::kLinear: return solve_linear(obs, opts);
    case SolverKind::kWls: return solve_wls(obs, opts);
    case SolverKind::kGaussNewton: return solve_gauss_newton(obs, opts, initial);
    case SolverKind::kLevenbergMarquardt: return solve_levenberg_marquardt(obs, opts, initial);
    case SolverKind::kRobust: return solve_robust(obs, opts, robust, initial);
  }
  return solve_gauss_newton(obs, opts, initial);  // unreachable for a valid enum value
}

Result solve_differences(SolverKind kind, const TdoaProblem& problem, const Options& opts,
                         const RobustOptions& robust, const Vec3* initial) {
  switch (kind) {
    case SolverKind::kLinear: return solve_tdoa_linear(problem, opts);
    case SolverKind::kRobust: return solve_tdoa_robust(problem, opts, robust, initial);
    case SolverKind::kWls:
    case SolverKind::kGaussNewton:
    case SolverKind::kLevenbergMarquardt: return solve_tdoa(problem, opts, initial);
  }
  return solve_tdoa(problem, opts, initial);
}

}  // namespace uwb::solve
