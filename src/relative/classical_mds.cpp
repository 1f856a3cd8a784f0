// Classical MDS, thesis eqs. (2.3)-(2.7), and its shortest-path start for incomplete matrices
// (classical_mds.hpp).
#include "uwb/relative/classical_mds.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "uwb/core/check.hpp"

namespace uwb::relative {

std::string MdsOptions::validate() const {
  if (!(degenerate_eigen_ratio >= 0 && degenerate_eigen_ratio < 1))
    return "degenerate_eigen_ratio: must be in [0, 1)";
  return {};
}

namespace {

template <int D>
Embedding<D> failed(int n, SolveStatus s) {
  Embedding<D> e;
  e.points = Points<D>::Zero(D, n);
  e.status = s;
  return e;
}

// The D largest eigenpairs of the symmetric g by subspace iteration on a block of D + 2
// vectors with Rayleigh-Ritz (Golub & Van Loan, 8.2.4), for n > kSubspaceMinNodes. A distance
// matrix of points in R^D gives G of rank D plus noise, so the block converges in a few
// products. Returns false (use the full solver) for small n, when a large negative eigenvalue
// could take a place in the block, or without convergence in kSubspaceMaxIterations.
constexpr int kSubspaceMinNodes = 24;
constexpr int kSubspaceMaxIterations = 100;
constexpr double kSubspaceTolerance = 1e-12;  // residual norm relative to the top eigenvalue

template <int D>
bool leading_eigenpairs(const MatX& g, VecX& values, MatX& vectors) {
  const int n = static_cast<int>(g.rows());
  constexpr int b = D + 2;
  if (n <= kSubspaceMinNodes) return false;
  MatX q(n, b);
  std::mt19937_64 rng(1);  // fixed start: results repeat
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Eigen::Index k = 0; k < q.size(); ++k) q(k) = u(rng);
  MatX z(n, b);
  Eigen::Matrix<double, b, b> t;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, b, b>> small;
  for (int it = 0; it < kSubspaceMaxIterations; ++it) {
    z.noalias() = g * q;
    Eigen::HouseholderQR<MatX> qr(z);
    q = qr.householderQ() * MatX::Identity(n, b);
    z.noalias() = g * q;
    t.noalias() = q.transpose() * z;
    small.compute(t);
    // Ritz pairs, largest first; residuals of the D wanted ones.
    const Eigen::Matrix<double, b, 1> ev = small.eigenvalues().reverse();
    const Eigen::Matrix<double, b, b> ew = small.eigenvectors().rowwise().reverse();
    const double top = std::max(std::abs(ev(0)), std::abs(ev(b - 1)));
    if (!(top > 0)) return false;
    if (std::abs(ev(b - 1)) > ev(D - 1)) return false;  // a negative one dominates the block
    double worst = 0;
    for (int k = 0; k < D; ++k) {
      const VecX x = q * ew.col(k);
      worst = std::max(worst, (z * ew.col(k) - ev(k) * x).norm());
    }
    if (worst <= kSubspaceTolerance * top) {
      values = ev;
      vectors = q * ew.leftCols(D);
      return true;
    }
    q = q * ew;  // rotate the block to the Ritz vectors for the next product
  }
  return false;
}

// Classical MDS core on `m`, squared distances when `squared`, else ranges (squared here);
// entries assumed finite and >= 0. The stress is against the ranges, on the links of `weight`.
template <int D>
Embedding<D> classical_core(const MatX& m, bool squared, const MatX& weight,
                            const MdsOptions& opts) {
  const int n = static_cast<int>(m.rows());
  auto sq = [&](int i, int j) { return squared ? m(i, j) : m(i, j) * m(i, j); };
  // eq. (2.5) without forming H: G_ij = -1/2 (D_ij - r_i - r_j + mu), r = row means (D is
  // symmetric), mu = grand mean; this is -1/2 H D H with H of (2.4).
  VecX r = VecX::Zero(n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) r(i) += sq(i, j);
  r /= n;
  const double mu = r.mean();
  MatX g(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) g(i, j) = -0.5 * (sq(i, j) - r(i) - r(j) + mu);
  // eq. (2.7): P = U sqrt(V) with the D largest eigenpairs.
  Embedding<D> e;
  MatX u;  // n x D eigenvectors, largest first
  if (!leading_eigenpairs<D>(g, e.eigenvalues, u)) {
    Eigen::SelfAdjointEigenSolver<MatX> es(g);  // small n, or the subspace did not converge
    if (es.info() != Eigen::Success) return failed<D>(n, SolveStatus::kDiverged);
    e.eigenvalues = es.eigenvalues().reverse();
    u = es.eigenvectors().rowwise().reverse().leftCols(D);
  }
  e.points.resize(D, n);
  for (int k = 0; k < D; ++k) {
    const double lambda = std::max(0.0, e.eigenvalues(k));
    e.points.row(k) = std::sqrt(lambda) * u.col(k).transpose();
  }
  const double top = e.eigenvalues(0);
  const bool degenerate = !(top > 0) || e.eigenvalues(D - 1) <= opts.degenerate_eigen_ratio * top;
  const bool all = weight.size() == 0;
  double stress = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) {
      const double w = all ? 1.0 : weight(i, j);
      if (!(w > 0)) continue;
      const double res = (squared ? std::sqrt(m(i, j)) : m(i, j)) -
                         (e.points.col(i) - e.points.col(j)).norm();
      stress += w * res * res;
    }
  e.stress = stress;
  e.status = degenerate ? SolveStatus::kDegenerateGeometry : SolveStatus::kOk;
  return e;
}

}  // namespace

template <int D>
Embedding<D> classical_mds(const MatX& d2_m2, const MdsOptions& opts) {
  UWB_CHECK(opts.validate().empty(), "classical_mds: invalid MdsOptions");
  UWB_CHECK(d2_m2.rows() == d2_m2.cols(), "classical_mds: d2_m2 must be square");
  const int n = static_cast<int>(d2_m2.rows());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(d2_m2(i, j)) || d2_m2(i, j) < 0)
        return failed<D>(n, SolveStatus::kInvalidInput);
  if (n < D + 1) return failed<D>(n, SolveStatus::kTooFewMeasurements);
  return classical_core<D>(d2_m2, true, MatX(), opts);
}

template <int D>
Embedding<D> classical_mds_ranges(const MatX& range_m, const MdsOptions& opts) {
  UWB_CHECK(opts.validate().empty(), "classical_mds_ranges: invalid MdsOptions");
  UWB_CHECK(range_m.rows() == range_m.cols(), "classical_mds_ranges: range_m must be square");
  const int n = static_cast<int>(range_m.rows());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(range_m(i, j)) || range_m(i, j) < 0)
        return failed<D>(n, SolveStatus::kInvalidInput);
  if (n < D + 1) return failed<D>(n, SolveStatus::kTooFewMeasurements);
  return classical_core<D>(range_m, false, MatX(), opts);
}

template <int D>
Embedding<D> classical_mds_incomplete(const MatX& range_m, const MatX& weight,
                                      const MdsOptions& opts) {
  UWB_CHECK(opts.validate().empty(), "classical_mds_incomplete: invalid MdsOptions");
  UWB_CHECK(range_m.rows() == range_m.cols(), "classical_mds_incomplete: range_m not square");
  const int n = static_cast<int>(range_m.rows());
  UWB_CHECK(weight.size() == 0 || (weight.rows() == n && weight.cols() == n),
            "classical_mds_incomplete: weight must be empty or n x n");
  const bool all = weight.size() == 0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  MatX sp(n, n);  // shortest paths over present links (Floyd-Warshall)
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i == j) {
        sp(i, j) = 0;
        continue;
      }
      const bool present = all || weight(i, j) > 0;
      if (present && !std::isfinite(range_m(i, j)))
        return failed<D>(n, SolveStatus::kInvalidInput);
      sp(i, j) = present ? std::max(0.0, range_m(i, j)) : kInf;  // a negative range: 0
    }
  if (n < D + 1) return failed<D>(n, SolveStatus::kTooFewMeasurements);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) sp(i, j) = std::min(sp(i, j), sp(i, k) + sp(k, j));
  if (!sp.allFinite()) return failed<D>(n, SolveStatus::kNotRigid);  // disconnected
  const MatX sym = 0.5 * (sp + sp.transpose());
  Embedding<D> e = classical_core<D>(sym, false, MatX(), opts);
  e.stress = raw_stress<D>(range_m, weight, e.points);  // on the present links only
  return e;
}

template Embedding<2> classical_mds<2>(const MatX&, const MdsOptions&);
template Embedding<3> classical_mds<3>(const MatX&, const MdsOptions&);
template Embedding<2> classical_mds_ranges<2>(const MatX&, const MdsOptions&);
template Embedding<3> classical_mds_ranges<3>(const MatX&, const MdsOptions&);
template Embedding<2> classical_mds_incomplete<2>(const MatX&, const MatX&, const MdsOptions&);
template Embedding<3> classical_mds_incomplete<3>(const MatX&, const MatX&, const MdsOptions&);

}  // namespace uwb::relative
