/// @file loss.hpp
/// Robust loss functions for M-estimation by iteratively reweighted least squares (IRLS), on
/// residuals normalised by their sigma (u = r / sigma) and a tuning constant k in sigma units.
/// Shared by the range and TDoA robust solvers. For each loss, rho(u) is the loss and
/// weight(u) = rho'(u) / u the IRLS weight (1 at u = 0):
///   Huber:  rho = u^2/2 (|u| <= k), k|u| - k^2/2 otherwise;      w = min(1, k/|u|)
///   Cauchy: rho = k^2/2 log(1 + (u/k)^2);                         w = 1 / (1 + (u/k)^2)
///   Tukey:  rho = k^2/6 (1 - (1 - (u/k)^2)^3) (|u| <= k), k^2/6;  w = (1 - (u/k)^2)^2 or 0
/// Usual constants for 95 % efficiency at the Gaussian: Huber 1.345, Cauchy 2.385, Tukey 4.685.
#pragma once

#include <cmath>

#include "uwb/solve/problem.hpp"

namespace uwb::solve {

/// IRLS weight of a normalised residual `u` under `loss` with constant `k` (> 0).
inline double loss_weight(Loss loss, double u, double k) noexcept {
  const double a = std::abs(u);
  switch (loss) {
    case Loss::kHuber: return a <= k ? 1.0 : k / a;
    case Loss::kCauchy: {
      const double t = u / k;
      return 1.0 / (1.0 + t * t);
    }
    case Loss::kTukey: {
      if (a >= k) return 0.0;
      const double t = u / k;
      const double s = 1.0 - t * t;
      return s * s;
    }
  }
  return 1.0;
}

/// Loss value rho(u) (see the file doc).
inline double loss_rho(Loss loss, double u, double k) noexcept {
  const double a = std::abs(u);
  switch (loss) {
    case Loss::kHuber: return a <= k ? 0.5 * u * u : k * a - 0.5 * k * k;
    case Loss::kCauchy: return 0.5 * k * k * std::log1p((u / k) * (u / k));
    case Loss::kTukey: {
      if (a >= k) return k * k / 6.0;
      const double s = 1.0 - (u / k) * (u / k);
      return k * k / 6.0 * (1.0 - s * s * s);
    }
  }
  return 0.5 * u * u;
}

/// Influence function psi(u) = rho'(u) (= u weight(u)).
inline double loss_psi(Loss loss, double u, double k) noexcept { return u * loss_weight(loss, u, k); }

/// Its derivative psi'(u) = rho''(u): the curvature Newton's method uses (IRLS uses weight(u)
/// instead). Huber: 1 inside k, 0 outside; Cauchy: (1 - t^2) / (1 + t^2)^2, t = u / k;
/// Tukey: (1 - t^2)(1 - 5 t^2) inside k, 0 outside. Negative where a redescending loss is
/// concave.
inline double loss_psi_derivative(Loss loss, double u, double k) noexcept {
  const double t = u / k;
  switch (loss) {
    case Loss::kHuber: return std::abs(u) <= k ? 1.0 : 0.0;
    case Loss::kCauchy: return (1.0 - t * t) / ((1.0 + t * t) * (1.0 + t * t));
    case Loss::kTukey: return std::abs(u) >= k ? 0.0 : (1.0 - t * t) * (1.0 - 5.0 * t * t);
  }
  return 1.0;
}

}  // namespace uwb::solve
