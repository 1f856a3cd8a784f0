/// @file embedding.hpp
/// Types shared by the relative-positioning module (thesis 2.2 and 3.3): point sets as D x n
/// Eigen matrices (one column per node), link weights, and the result of an embedding
/// (classical MDS, SMACOF).
///
/// Conventions. Distances are metres, squared distances m^2. A weight matrix is n x n,
/// symmetric, with a zero diagonal; `weight(i, j) == 0` means the link i-j is missing and its
/// range is ignored (it may be anything, NaN included). An empty (0 x 0) weight matrix means
/// every link is present with weight 1. A negative measured range (noise on a link shorter than
/// its sigma) counts as 0 everywhere in the module; a non-finite one on a present link is
/// kInvalidInput.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"

namespace uwb::relative {

/// D x n points, one column per node.
template <int D>
using Points = Eigen::Matrix<double, D, Eigen::Dynamic>;

template <int D>
using VecD = Eigen::Matrix<double, D, 1>;

template <int D>
using MatD = Eigen::Matrix<double, D, D>;

/// Result of an embedding from distances. Never NaN: when the status is not usable the points
/// are zero.
template <int D>
struct Embedding {
  Points<D> points;      ///< D x n, centred on the nodes' centroid (up to an isometry)
  double stress = 0;     ///< raw stress sum_{i<j} w_ij (delta_ij - d_ij)^2 [m^2]
  int iterations = 0;    ///< SMACOF iterations (0 for classical MDS)
  VecX eigenvalues;      ///< classical MDS: the leading eigenvalues of G (2.5), descending
                         ///< (all n for n <= 24, else the D + 2 of the subspace); else empty
  SolveStatus status = SolveStatus::kInvalidInput;
};

/// Raw stress of `points` against the ranges `range_m` with link weights `weight` (empty: all
/// ones): sum over i < j of w_ij (range_ij - ||p_i - p_j||)^2. The quantity SMACOF minimises and
/// the one sklearn.manifold.MDS reports (its `stress_`).
template <int D>
double raw_stress(const MatX& range_m, const MatX& weight, const Points<D>& points);

/// Number of present links of each node (weight > 0, off the diagonal); `weight` empty: n - 1.
std::vector<int> link_counts(const MatX& weight, int n);

/// True when the graph of present links over the nodes is connected.
bool links_connected(const MatX& weight, int n);

}  // namespace uwb::relative
