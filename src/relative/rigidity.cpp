// Generic global rigidity by the Gortler-Healy-Thurston stress-matrix rank test (rigidity.hpp).
#include "uwb/relative/rigidity.hpp"

#include <random>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "uwb/core/check.hpp"

namespace uwb::relative {

template <int D>
bool globally_rigid(const MatX& weight, int n, std::uint64_t seed) {
  if (weight.size() == 0) return true;
  UWB_CHECK(weight.rows() == n && weight.cols() == n, "globally_rigid: weight must be n x n");
  std::vector<std::pair<int, int>> edges;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i)
      if (weight(i, j) > 0) edges.emplace_back(i, j);
  const int m = static_cast<int>(edges.size());
  if (m == n * (n - 1) / 2) return true;  // complete
  if (n <= D + 1) return false;           // a simplex short of a link can fold
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatX p(D, n);
  for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = u(rng);
  // Rigidity matrix: one row per link, (p_i - p_j)^T at node i, (p_j - p_i)^T at node j.
  MatX r = MatX::Zero(m, n * D);
  for (int e = 0; e < m; ++e) {
    const auto [i, j] = edges[static_cast<std::size_t>(e)];
    for (int k = 0; k < D; ++k) {
      r(e, i * D + k) = p(k, i) - p(k, j);
      r(e, j * D + k) = p(k, j) - p(k, i);
    }
  }
  Eigen::ColPivHouseholderQR<MatX> qr(r);
  qr.setThreshold(1e-10);
  const int rank = static_cast<int>(qr.rank());
  if (rank < n * D - D * (D + 1) / 2) return false;  // not even infinitesimally rigid
  if (rank == m) return false;                        // no self-stress: not redundantly rigid
  // A random equilibrium stress: omega = Q [0; z], in the left null space of r.
  VecX v = VecX::Zero(m);
  for (int k = rank; k < m; ++k) v(k) = u(rng);
  const VecX omega = qr.householderQ() * v;
  MatX s = MatX::Zero(n, n);
  for (int e = 0; e < m; ++e) {
    const auto [i, j] = edges[static_cast<std::size_t>(e)];
    s(i, j) -= omega(e);
    s(j, i) -= omega(e);
    s(i, i) += omega(e);
    s(j, j) += omega(e);
  }
  Eigen::SelfAdjointEigenSolver<MatX> es(s, Eigen::EigenvaluesOnly);
  const double top = es.eigenvalues().cwiseAbs().maxCoeff();
  int nonzero = 0;
  for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k)
    if (std::abs(es.eigenvalues()(k)) > 1e-8 * top) ++nonzero;
  return nonzero == n - D - 1;
}

template bool globally_rigid<2>(const MatX&, int, std::uint64_t);
template bool globally_rigid<3>(const MatX&, int, std::uint64_t);

}  // namespace uwb::relative
