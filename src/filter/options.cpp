// Validation of the filter options: each rule names the field it guards (STYLE.md habit 4).
#include <cmath>
#include <string>

#include "uwb/filter/fix_tracker.hpp"
#include "uwb/filter/gating.hpp"
#include "uwb/filter/kalman_options.hpp"
#include "uwb/filter/particle_filter.hpp"

namespace uwb::filter {

std::string GateOptions::validate() const {
  if (!(probability > 0 && probability < 1)) return "probability: must be in (0, 1)";
  if (reopen_after < 1) return "reopen_after: must be >= 1";
  if (!(reopen_inflation > 1) || !std::isfinite(reopen_inflation)) return "reopen_inflation: must be > 1 and finite";
  if (!(max_inflation >= reopen_inflation) || !std::isfinite(max_inflation))
    return "max_inflation: must be >= reopen_inflation and finite";
  return {};
}

std::string KalmanOptions::validate() const {
  if (std::string e = gate.validate(); !e.empty()) return std::string("gate.").append(e);
  if (!(degenerate_rcond > 0 && degenerate_rcond < 1)) return "degenerate_rcond: must be in (0, 1)";
  return {};
}

std::string ParticleOptions::validate() const {
  if (particles < 1) return "particles: must be >= 1";
  if (!(resample_threshold > 0 && resample_threshold <= 1)) return "resample_threshold: must be in (0, 1]";
  if (std::isnan(min_log_likelihood) || min_log_likelihood == INFINITY)
    return "min_log_likelihood: must not be NaN or +inf";
  return {};
}

std::string FixTrackerOptions::validate() const {
  if (!(q_m2ps3 >= 0) || !std::isfinite(q_m2ps3)) return "q_m2ps3: must be >= 0 and finite";
  if (!(initial_speed_sigma_mps > 0) || !std::isfinite(initial_speed_sigma_mps))
    return "initial_speed_sigma_mps: must be > 0 and finite";
  if (!(max_gap_s > 0)) return "max_gap_s: must be > 0";
  if (std::string e = kalman.validate(); !e.empty()) return std::string("kalman.").append(e);
  return {};
}

}  // namespace uwb::filter
