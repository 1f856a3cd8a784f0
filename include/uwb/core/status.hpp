/// @file status.hpp
/// Outcome of a numerical computation (STYLE.md habit 5, third channel). Results carry one of
/// these instead of NaN, a print or an exception.
#pragma once

#include <string_view>

namespace uwb {

enum class SolveStatus {
  kOk,                  ///< converged; estimate and covariance are meaningful
  kMaxIterations,       ///< stopped at the iteration limit; estimate is the last iterate
  kDegenerateGeometry,  ///< anchors collinear/coplanar/duplicated for the asked dimension,
                        ///< or the normal matrix is singular at the solution
  kTooFewMeasurements,  ///< fewer independent measurements than unknowns
  kDiverged,            ///< the iteration left the region where the model is valid
  kInvalidInput,        ///< non-finite or out-of-domain input (negative sigma, NaN range)
  kStalled,             ///< no step from the last iterate lowers the cost, yet the gradient
                        ///< there is not zero (to the solver's tolerance): not a minimum; the
                        ///< estimate is that iterate, the covariance zero
  kInconsistent,        ///< solved, but the residuals fail the solver's chi-square
                        ///< consistency test (the measurements disagree with the noise model
                        ///< beyond what the solver could reject); covariance zero in a solver's
                        ///< Result (and in `uwbkit locate`'s fixes); a DTDoA fix keeps the
                        ///< covariance it computed, flagged, for diagnosis
  kNotRigid,            ///< relative maps: the present links do not pin the configuration
                        ///< down up to an isometry (the link graph disconnected, a node with
                        ///< fewer than D + 1 links, or not generically globally rigid), so
                        ///< another map fits them equally; no map is returned
  kAmbiguousFlip,       ///< relative maps (WAY): the map fits, but its reflection (and, before
                        ///< the moving node's first step, its rotation) is not yet decided:
                        ///< no observable turn of the moving node so far (Corollary 2)
};

/// The number of statuses (they are numbered 0 .. kSolveStatusCount - 1 in declaration order;
/// a new status goes last and moves this).
inline constexpr int kSolveStatusCount = static_cast<int>(SolveStatus::kAmbiguousFlip) + 1;

/// Stable lower-case names used in `position` records (`status` field) and tools.
constexpr std::string_view to_string(SolveStatus s) noexcept {
  switch (s) {
    case SolveStatus::kOk: return "ok";
    case SolveStatus::kMaxIterations: return "max-iterations";
    case SolveStatus::kDegenerateGeometry: return "degenerate-geometry";
    case SolveStatus::kTooFewMeasurements: return "too-few-measurements";
    case SolveStatus::kDiverged: return "diverged";
    case SolveStatus::kInvalidInput: return "invalid-input";
    case SolveStatus::kStalled: return "stalled";
    case SolveStatus::kInconsistent: return "inconsistent";
    case SolveStatus::kNotRigid: return "not-rigid";
    case SolveStatus::kAmbiguousFlip: return "ambiguous-flip";
  }
  return "unknown";
}

/// Parses a name produced by to_string; returns false when `name` is not one of them.
constexpr bool parse_status(std::string_view name, SolveStatus& out) noexcept {
  for (SolveStatus s : {SolveStatus::kOk, SolveStatus::kMaxIterations,
                        SolveStatus::kDegenerateGeometry, SolveStatus::kTooFewMeasurements,
                        SolveStatus::kDiverged, SolveStatus::kInvalidInput, SolveStatus::kStalled,
                        SolveStatus::kInconsistent, SolveStatus::kNotRigid,
                        SolveStatus::kAmbiguousFlip}) {
    if (to_string(s) == name) {
      out = s;
      return true;
    }
  }
  return false;
}

/// True for statuses whose estimate may be used (possibly with care): ok and max-iterations.
/// Not stalled (the iterate is not a minimum, its covariance is not the estimate's) nor
/// inconsistent (the residuals say the covariance would be a lie).
constexpr bool usable(SolveStatus s) noexcept {
  return s == SolveStatus::kOk || s == SolveStatus::kMaxIterations;
}

}  // namespace uwb
