/// @file classical_mds.hpp
/// Classical (Torgerson) multidimensional scaling, thesis eqs. (2.3)-(2.7) (and (3.20)-(3.22)):
/// from the squared Euclidean distance matrix D (2.3), the Gram matrix G = -1/2 H D H (2.5) with
/// the double-centring matrix H = I - 11^T/n (2.4); the points P = U sqrt(V) (2.7) from the D
/// largest eigenpairs of G solve (2.6), argmin_P ||G - P P^T||^2. P equals the true
/// configuration up to a rotation, a reflection (the flip of (2.9)) and a translation.
///
/// Incomplete matrices: `classical_mds_incomplete` fills each missing squared distance with the
/// squared shortest-path length over the present links (the Isomap completion) and runs the
/// classical solution on it. That is only a start; SMACOF (smacof.hpp) then fits the present
/// links alone.
#pragma once

#include <string>

#include "uwb/relative/embedding.hpp"

namespace uwb::relative {

/// Options of classical MDS.
struct MdsOptions {
  /// The map is degenerate (collinear nodes in 2-D, coplanar in 3-D) when the D-th eigenvalue of
  /// G is below this fraction of the largest. Noise-free collinear nodes give exactly 0.
  double degenerate_eigen_ratio = 1e-9;

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// Classical MDS of the n x n squared distance matrix `d2_m2` (eq. (2.3); symmetric, zero
/// diagonal, entries >= 0). Status: kOk; kTooFewMeasurements when n < D + 1;
/// kDegenerateGeometry when the D-th eigenvalue is not clearly positive (collinear nodes:
/// points are still the best rank-D fit but the map is ambiguous); kInvalidInput on non-finite or
/// negative entries. Stress is computed against sqrt(d2).
template <int D>
Embedding<D> classical_mds(const MatX& d2_m2, const MdsOptions& opts = {});

/// The same from the ranges themselves (metres, >= 0; squared inside, without a squared copy):
/// what SMACOF's classical start calls.
template <int D>
Embedding<D> classical_mds_ranges(const MatX& range_m, const MdsOptions& opts = {});

/// Classical MDS on an incomplete matrix of ranges (metres, not squared) with link weights
/// (0 = missing): missing entries completed by shortest paths over the present links.
/// kNotRigid when the link graph is disconnected. Stress on the present links.
template <int D>
Embedding<D> classical_mds_incomplete(const MatX& range_m, const MatX& weight,
                                      const MdsOptions& opts = {});

}  // namespace uwb::relative
