/// @file problem.hpp
/// Inputs, options and results shared by every solver in `uwb::solve` (STYLE.md habit 4).
///
/// Frames: every point is in the site frame (`p_world`). Dimension: `Options::dim == 3` solves
/// x, y, z; `dim == 2` solves x, y. In 2-D the problem is planar (anchor z ignored) unless
/// `known_height_m` is set, in which case the 3-D ranges are used with z fixed to that height
/// (the conservative z = h projection of thesis 3.1.1).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"

namespace uwb::solve {

/// One range to an anchor at a known position. The same anchor may appear several times
/// (m_i repeated measurements, thesis text after eq. (3.5)).
struct RangeObs {
  Vec3 anchor = Vec3::Zero();
  double range_m = 0;
  double sigma_m = 1.0;  ///< standard deviation of this range [m]; must be > 0
};

/// A range-difference problem. `pairs[k]` measures d(p, anchors[b]) - d(p, anchors[a]).
/// Noise model: each anchor's time of arrival carries independent noise `anchor_sigma_m[i]`
/// (metres), so differences that share an anchor are correlated:
/// cov(d_ab, d_cd) = s_b^2 [b=d] + s_a^2 [a=c] - s_a^2 [a=d] - s_b^2 [b=c].
/// `covariance`, when set, replaces that model with a full pairs x pairs matrix.
struct TdoaProblem {
  struct Pair {
    int a = 0;
    int b = 0;
    double ddiff_m = 0;
  };
  std::vector<Vec3> anchors;
  std::vector<double> anchor_sigma_m;  ///< one per anchor; empty means all 1
  std::vector<Pair> pairs;
  std::optional<MatX> covariance;
};

/// Options common to the solvers, with documented defaults.
struct Options {
  int dim = 3;                            ///< 2 or 3
  std::optional<double> known_height_m;   ///< with dim == 2: z fixed to this height
  int max_iterations = 20;                ///< iterative solvers stop here (kMaxIterations)
  double step_tolerance_m = 1e-9;         ///< converged when the step is shorter than this
  double lm_initial_lambda = 1e-3;        ///< Levenberg-Marquardt initial damping (relative)
  double max_distance_m = 1e6;            ///< an iterate farther than this from the anchors'
                                          ///< centroid is kDiverged
  double degenerate_rcond = 1e-10;        ///< reciprocal condition below which geometry is
                                          ///< declared degenerate

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;

  bool operator==(const Options&) const = default;
};

/// Loss functions of the robust solver.
enum class Loss { kHuber, kCauchy, kTukey };

/// Options of the robust solver: outlier detection and exclusion decided by a chi-square test of
/// the normalised residuals, then M-estimation by IRLS on the accepted set (robust.hpp).
struct RobustOptions {
  Loss loss = Loss::kHuber;
  double k = 1.345;              ///< tuning constant in units of sigma (Huber 95 % efficiency)
  double gate_sigma = 3.0;       ///< a measurement is rejected only if its normalised residual
                                 ///< against the estimate from the others exceeds this
  double reopen_sigma = 2.0;     ///< a rejected measurement re-enters when its normalised
                                 ///< residual against the current estimate falls below this and
                                 ///< the set with it passes the consistency test
  double exclusion_probability = 0.999;  ///< outlier detection: the accepted set's chi-square
                                         ///< test, which a set that follows its sigma passes
                                         ///< with this probability (in (0, 1)); while it fails,
                                         ///< measurements are rejected
  double consistency_probability = 0.9999;  ///< the final test: a fix whose accepted set fails
                                            ///< the chi-square test at this probability is
                                            ///< kInconsistent (in [exclusion_probability, 1))
  bool mad_scale = true;         ///< IRLS weights on u / max(1, s_MAD), s_MAD the residuals' MAD
                                 ///< scale (robust.hpp); false: on u alone
  int max_irls_iterations = 30;  ///< IRLS rounds of the M-estimation (kMaxIterations beyond)
  int max_rejected = -1;         ///< at most this many rejections (-1: keep one redundant)
  bool prefer_positive_outliers = true;  ///< ranges: when choosing what to reject, prefer
                                         ///< explanations where the outlier is too long
                                         ///< (NLoS/multipath lengthen UWB ranges)

  std::string validate() const;
};

/// What a solver returns. Never NaN: when the status is not usable the estimate is the best
/// finite point available (the initial guess or the anchors' centroid; for kStalled the iterate
/// where no step lowered the cost; for kInconsistent the robust estimate) and the covariance is
/// zero.
struct Result {
  Vec3 p_world = Vec3::Zero();  ///< in 2-D: z = known height, else 0
  Mat3 cov = Mat3::Zero();      ///< position covariance [m^2]; unsolved rows/cols are zero
  VecX residuals_m;             ///< measured - predicted, one per measurement (input order)
  VecX weights;                 ///< final robust weight per measurement in [0, 1]
  std::vector<int> rejected;    ///< measurements gated out (input order indices)
  int iterations = 0;
  double cost = 0;              ///< sum of squared normalised residuals at the estimate
  int n_used = 0;               ///< measurements that contributed
  SolveStatus status = SolveStatus::kInvalidInput;
};

}  // namespace uwb::solve
