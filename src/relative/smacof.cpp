// SMACOF with link weights (smacof.hpp): Guttman transform X <- V^+ B(Z) Z, V^+ applied through
// (V + 11^T/n)^{-1} (exact on centred right-hand sides, because 1^T B(Z) Z = 0), B(Z) Z and the
// stress accumulated pair by pair, Eigen packet arithmetic over each row's tail, all buffers
// allocated before the first iteration.
#include "uwb/relative/smacof.hpp"

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "uwb/core/check.hpp"
#include "uwb/relative/rigidity.hpp"

namespace uwb::relative {

std::string SmacofOptions::validate() const {
  if (max_iterations < 1) return "max_iterations: must be >= 1";
  if (!(relative_tolerance >= 0)) return "relative_tolerance: must be >= 0";
  if (!(absolute_tolerance_m2 >= 0)) return "absolute_tolerance_m2: must be >= 0";
  if (restarts < 0) return "restarts: must be >= 0";
  if (std::string e = classical.validate(); !e.empty()) {
    std::string out = "classical.";
    out += e;
    return out;
  }
  return {};
}

template <int D>
std::vector<int> underdetermined_nodes(const MatX& weight, int n) {
  std::vector<int> out;
  const std::vector<int> c = link_counts(weight, n);
  const int need = std::min(D + 1, n - 1);
  for (int i = 0; i < n; ++i)
    if (c[static_cast<std::size_t>(i)] < need) out.push_back(i);
  return out;
}

namespace {

template <int D>
using Rows = Eigen::Matrix<double, Eigen::Dynamic, D>;  // n x D, one row per node

// The per-call workspace: weights, weighted ranges, row buffers.
struct Work {
  MatX w;                   // w_ij (only when some weight is not 1)
  MatX wr;                  // w_ij * delta_ij (idem)
  MatX r_copy;              // delta_ij, 0 on missing links, negatives as 0 (when needed)
  const MatX* r = nullptr;  // the ranges the iteration reads: r_copy or the input itself
  Eigen::ArrayXd d, c, tmp;
};

// B(Z) Z into bz (n x D) and the raw stress of z, in one pass over the pairs i < j: for row i,
// the tail j > i as Eigen array expressions (packet sqrt and division), the differences
// recomputed rather than stored.
template <int D, bool kUnit>
double guttman_rhs(const Rows<D>& z, Work& wk, Rows<D>& bz) {
  const int n = static_cast<int>(z.rows());
  bz.setZero();
  double stress = 0;
  for (int i = 0; i + 1 < n; ++i) {
    const int len = n - i - 1;
    auto d = wk.d.head(len);
    if constexpr (D == 2) {
      d = ((z(i, 0) - z.col(0).segment(i + 1, len).array()).square() +
           (z(i, 1) - z.col(1).segment(i + 1, len).array()).square())
              .sqrt();
    } else {
      d.setZero();
      for (int k = 0; k < D; ++k) d += (z(i, k) - z.col(k).segment(i + 1, len).array()).square();
      d = d.sqrt();
    }
    // Columns of the symmetric matrices hold row i's tail contiguously.
    const auto r = wk.r->col(i).segment(i + 1, len).array();
    auto c = wk.c.head(len);
    if constexpr (kUnit) {  // every weight 1: w and w r are not read
      stress += (r - d).square().sum();
      c = (d > 0).select(r / d, 0.0);  // d = 0: the ratio is taken as 0
    } else {
      const auto w = wk.w.col(i).segment(i + 1, len).array();
      const auto wr = wk.wr.col(i).segment(i + 1, len).array();
      stress += (w * (r - d).square()).sum();
      c = (d > 0).select(wr / d, 0.0);
    }
    for (int k = 0; k < D; ++k) {
      auto t = wk.tmp.head(len);
      t = c * (z(i, k) - z.col(k).segment(i + 1, len).array());
      bz(i, k) += t.sum();
      bz.col(k).segment(i + 1, len).array() -= t;
    }
  }
  return stress;
}

template <int D>
Embedding<D> failed(int n, SolveStatus s) {
  Embedding<D> e;
  e.points = Points<D>::Zero(D, n);
  e.status = s;
  return e;
}

template <int D>
bool collinear(const Points<D>& p, double ratio) {
  const Points<D> c = p.colwise() - p.rowwise().mean();
  const MatD<D> s = c * c.transpose();
  Eigen::SelfAdjointEigenSolver<MatD<D>> es(s);
  const double top = es.eigenvalues()(D - 1);
  return !(top > 0) || es.eigenvalues()(0) <= ratio * top;
}

// The Guttman iteration from z (n x D) to convergence or the limit; returns the stress of z.
template <int D>
double iterate(Rows<D>& z, Work& wk, const MatX& m_inv, bool all, const SmacofOptions& opts,
               int* iterations, bool* converged) {
  const int n = static_cast<int>(z.rows());
  Rows<D> bz(n, D);
  double prev = 0;
  *converged = false;
  int it = 0;
  for (;; ++it) {
    // stress of z, and B(z) z
    const double s = all ? guttman_rhs<D, true>(z, wk, bz) : guttman_rhs<D, false>(z, wk, bz);
    if (s <= opts.absolute_tolerance_m2 ||
        (it > 0 && prev - s <= opts.relative_tolerance * prev)) {
      *converged = true;
      *iterations = it;
      return s;
    }
    if (it == opts.max_iterations) {
      *iterations = it;
      return s;
    }
    prev = s;
    if (all)
      z = bz / static_cast<double>(n);
    else
      z.noalias() = m_inv * bz;
  }
}

}  // namespace

template <int D>
Embedding<D> smacof(const MatX& range_m, const MatX& weight, const SmacofOptions& opts,
                    const Points<D>* init) {
  UWB_CHECK(opts.validate().empty(), "smacof: invalid SmacofOptions");
  UWB_CHECK(range_m.rows() == range_m.cols(), "smacof: range_m must be square");
  const int n = static_cast<int>(range_m.rows());
  UWB_CHECK(weight.size() == 0 || (weight.rows() == n && weight.cols() == n),
            "smacof: weight must be empty or n x n");
  UWB_CHECK(init == nullptr || init->cols() == n, "smacof: init must be D x n");
  bool all = weight.size() == 0;

  Work wk;
  bool complete = true;
  bool unit = true;      // every off-diagonal weight exactly 1
  bool negative = false;  // a present link with a negative range
  double r_max = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double w = i == j ? 0.0 : (all ? 1.0 : weight(i, j));
      if (!std::isfinite(w) || w < 0) return failed<D>(n, SolveStatus::kInvalidInput);
      const double r = range_m(i, j);
      if (w > 0 && !std::isfinite(r)) return failed<D>(n, SolveStatus::kInvalidInput);
      if (i != j && !(w > 0)) complete = false;
      if (i != j && w != 1.0) unit = false;
      if (w > 0) {
        negative = negative || r < 0;
        r_max = std::max(r_max, r);
      }
    }
  if (complete && !negative && range_m.diagonal().isZero(0)) {
    wk.r = &range_m;  // read in place: no n x n copy
  } else {
    wk.r_copy.resize(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double w = i == j ? 0.0 : (all ? 1.0 : weight(i, j));
        // a negative range (noise on a short link) counts as 0; missing links as 0
        wk.r_copy(i, j) = w > 0 ? std::max(0.0, range_m(i, j)) : 0.0;
      }
    wk.r = &wk.r_copy;
  }
  if (!unit) {
    wk.w.resize(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) wk.w(i, j) = i == j ? 0.0 : weight(i, j);
    wk.wr = wk.w.cwiseProduct(*wk.r);
  }
  if (n < D + 1) return failed<D>(n, SolveStatus::kTooFewMeasurements);
  if (!complete) {
    if (!links_connected(weight, n) || !underdetermined_nodes<D>(weight, n).empty())
      return failed<D>(n, SolveStatus::kNotRigid);
    if (opts.check_rigidity && !globally_rigid<D>(weight, n))
      return failed<D>(n, SolveStatus::kNotRigid);
  }

  Points<D> start;
  if (init) {
    if (!init->allFinite()) return failed<D>(n, SolveStatus::kInvalidInput);
    start = *init;
  } else {
    const Embedding<D> cl = complete
                                ? classical_mds_ranges<D>(*wk.r, opts.classical)
                                : classical_mds_incomplete<D>(*wk.r, weight, opts.classical);
    if (!usable(cl.status) && cl.status != SolveStatus::kDegenerateGeometry)
      return failed<D>(n, cl.status);
    start = cl.points;
  }

  // V + 11^T/n, inverted once (connected graph: positive definite). Unit weights on every link:
  // V^+ = H / n, and no matrix is needed.
  all = unit;
  MatX m_inv;
  if (!all) {
    MatX v = -wk.w;
    v.diagonal() = wk.w.rowwise().sum();
    v.array() += 1.0 / n;
    Eigen::LLT<MatX> llt(v);
    if (llt.info() != Eigen::Success) return failed<D>(n, SolveStatus::kDegenerateGeometry);
    m_inv = llt.solve(MatX::Identity(n, n));
  }
  wk.d.resize(n);
  wk.c.resize(n);
  wk.tmp.resize(n);

  Rows<D> best = start.transpose();
  int it = 0;
  bool converged = false;
  double best_s = iterate<D>(best, wk, m_inv, all, opts, &it, &converged);
  int total_it = it;
  if (!complete && init == nullptr && opts.restarts > 0) {
    std::mt19937_64 rng(opts.seed);
    std::uniform_real_distribution<double> u(0.0, std::max(r_max, 1.0));
    Rows<D> z(n, D);
    for (int k = 0; k < opts.restarts; ++k) {
      for (Eigen::Index q = 0; q < z.size(); ++q) z(q) = u(rng);
      int it_k = 0;
      bool conv_k = false;
      const double s = iterate<D>(z, wk, m_inv, all, opts, &it_k, &conv_k);
      total_it += it_k;
      if (s < best_s) {
        best_s = s;
        best = z;
        converged = conv_k;
      }
    }
  }
  Embedding<D> e;
  e.points = best.transpose();
  e.points = e.points.colwise() - e.points.rowwise().mean();
  e.iterations = total_it;
  e.stress = raw_stress<D>(range_m, weight, e.points);
  if (!e.points.allFinite()) return failed<D>(n, SolveStatus::kDiverged);
  if (collinear<D>(e.points, opts.classical.degenerate_eigen_ratio))
    e.status = SolveStatus::kDegenerateGeometry;
  else
    e.status = converged ? SolveStatus::kOk : SolveStatus::kMaxIterations;
  return e;
}

template std::vector<int> underdetermined_nodes<2>(const MatX&, int);
template std::vector<int> underdetermined_nodes<3>(const MatX&, int);
template Embedding<2> smacof<2>(const MatX&, const MatX&, const SmacofOptions&,
                                const Points<2>*);
template Embedding<3> smacof<3>(const MatX&, const MatX&, const SmacofOptions&,
                                const Points<3>*);

}  // namespace uwb::relative
