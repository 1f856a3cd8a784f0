// Validation of solver options: each rule names the field it guards (STYLE.md habit 4).
#include <cmath>
#include <string>

#include "uwb/solve/problem.hpp"

namespace uwb::solve {

std::string Options::validate() const {
  if (dim != 2 && dim != 3) return "dim: must be 2 or 3";
  if (known_height_m && dim != 2) return "known_height_m: only with dim == 2";
  if (known_height_m && !std::isfinite(*known_height_m)) return "known_height_m: must be finite";
  if (max_iterations < 1) return "max_iterations: must be >= 1";
  if (!(step_tolerance_m > 0)) return "step_tolerance_m: must be > 0";
  if (!(lm_initial_lambda > 0)) return "lm_initial_lambda: must be > 0";
  if (!(max_distance_m > 0)) return "max_distance_m: must be > 0";
  if (!(degenerate_rcond > 0 && degenerate_rcond < 1)) return "degenerate_rcond: must be in (0, 1)";
  return {};
}

std::string RobustOptions::validate() const {
  if (!(k > 0) || !std::isfinite(k)) return "k: must be > 0";
  if (!(gate_sigma > 0)) return "gate_sigma: must be > 0";
  if (!(reopen_sigma > 0 && reopen_sigma <= gate_sigma))
    return "reopen_sigma: must be in (0, gate_sigma]";
  if (!(exclusion_probability > 0 && exclusion_probability < 1))
    return "exclusion_probability: must be in (0, 1)";
  if (!(consistency_probability >= exclusion_probability && consistency_probability < 1))
    return "consistency_probability: must be in [exclusion_probability, 1)";
  if (max_irls_iterations < 1) return "max_irls_iterations: must be >= 1";
  if (max_rejected < -1) return "max_rejected: must be >= -1";
  return {};
}

}  // namespace uwb::solve
