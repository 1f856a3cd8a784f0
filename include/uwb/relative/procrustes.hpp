/// @file procrustes.hpp
/// Rigid alignment of two point sets (orthogonal Procrustes / Kabsch, Umeyama 1991 without
/// scale): the rotation (optionally a reflection) R and translation t minimising
/// sum_i w_i ||dst_i - (R src_i + t)||^2. This is the roto-translation of thesis eq. (2.11),
/// argmin_{theta, T} ||P^k - (R(theta) alpha S P^{k+1} + T)||, with `allow_reflection` standing
/// for alpha S: between two MDS maps a reflection must be allowed, because each map carries its
/// own arbitrary flip (2.9).
#pragma once

#include <string>

#include <Eigen/LU>

#include "uwb/relative/embedding.hpp"

namespace uwb::relative {

/// x_dst = R x_src + t.
template <int D>
struct RigidTransform {
  MatD<D> R = MatD<D>::Identity();  ///< orthogonal; det = -1 when a reflection
  VecD<D> t = VecD<D>::Zero();

  VecD<D> apply(const VecD<D>& x) const { return R * x + t; }
  Points<D> apply(const Points<D>& x) const {
    return (R * x).colwise() + t;
  }
  bool reflection() const { return R.determinant() < 0; }
};

/// Options of the alignment.
struct ProcrustesOptions {
  bool allow_reflection = false;  ///< true: R may have det -1 (the alpha S of (2.11))
  /// Rank test on the singular values s_0 >= ... of the weighted cross-covariance: a value below
  /// rank_tolerance * s_0 counts as zero. With reflections allowed all D must be non-zero; for a
  /// proper rotation D - 1 must be (so collinear points align in 2-D but not in 3-D).
  double rank_tolerance = 1e-9;

  std::string validate() const;
};

/// Result: dst_T_src, the weighted RMS residual and a status.
template <int D>
struct Alignment {
  RigidTransform<D> dst_T_src;
  double rms_m = 0;  ///< sqrt(sum w ||dst - T src||^2 / sum w)
  SolveStatus status = SolveStatus::kInvalidInput;
};

/// Aligns `src` onto `dst` (both D x n, column i of one matching column i of the other), with
/// optional per-point weights (empty: all 1; a weight 0 drops the point). Status: kOk;
/// kTooFewMeasurements with fewer than 2 weighted points (3 in 3-D; D + 1 with reflections);
/// kDegenerateGeometry when the rank test fails (coincident points; collinear points when a
/// reflection must be decided or in 3-D): the returned transform is then one of several
/// equally good ones; kInvalidInput on non-finite input or negative weights.
template <int D>
Alignment<D> align_procrustes(const Points<D>& src, const Points<D>& dst,
                              const VecX& weights = VecX(),
                              const ProcrustesOptions& opts = {});

}  // namespace uwb::relative
