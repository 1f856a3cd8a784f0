/// @file channel_defaults.hpp
/// Default two-way-ranging channel model (thesis eq. (3.2): rho = beta(rho_bar) + rho_bar + eta,
/// eta ~ N(0, sigma(rho_bar)^2)), fitted on real DWM1001 ranges: the static measurements of the
/// Hanyang outdoor dataset (../shared/data/hanyang/Static_measurements, 2-60 m, 13 antenna
/// heights 0.5-2.0 m, LOS and NLOS). Produced by
///
///     uwbkit hanyang fit ../shared/data/hanyang/Static_measurements
///
/// Rule of the fit: for each file (one distance d, one height) the mean error mean(rho) - d and
/// the sample standard deviation of rho; then an ordinary least-squares line through those
/// per-file points versus d, all heights pooled, LOS and NLOS separately. Files with fewer than
/// 10 ranges are skipped (far NLOS files hold a header only), malformed rows are skipped and
/// counted (lenient read). See docs/validation.md for the table and the residual scatter.
#pragma once

#include "uwb/model/range_model.hpp"

namespace uwb::model {

/// Floor of the fitted sigma [m]: the DW1000 range resolution order (about 1 cm).
inline constexpr double kSigmaFloor_m = 0.01;

/// LOS: 384 files, 34406 ranges; line rms 4.6 cm (bias), 1.9 cm (sigma). At 50 m: bias 0.30 m,
/// sigma 2.5 cm. The slope of sigma is not significant (sigma is flat at 2-3 cm).
inline constexpr RangeBias kHanyangLosBias{0.0928669, 0.00423506};
inline constexpr RangeSigma kHanyangLosSigma{0.0319474, -0.000148302, kSigmaFloor_m};
/// NLOS: 366 files, 32673 ranges; line rms 5.3 cm (bias), 1.8 cm (sigma).
inline constexpr RangeBias kHanyangNlosBias{0.14309, 0.00387998};
inline constexpr RangeSigma kHanyangNlosSigma{0.026466, 3.36482e-05, kSigmaFloor_m};

}  // namespace uwb::model
