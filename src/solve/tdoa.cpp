// Position from range differences (TDoA): the noise model of the differences, a closed-form first
// solution and the non-linear weighted LS refinement. The measurement is the DTDoA difference of
// thesis eq. (2.46) expressed as a distance, d_ab = d(p, b) - d(p, a) + noise.
//
// Closed form. Every pair set is first converted against one reference anchor r (the anchor that
// appears in most pairs): the per-anchor differences delta_i = rho_i - rho_r are the generalised LS
// solution of d = D delta with the pairs' covariance, which returns the measurements unchanged when
// every pair already contains r. With q = p - a_r, b_i = a_i - a_r and rho_r = |q|, squaring
// rho_i = delta_i + rho_r gives the linear equations of Chan & Ho (1994)
//     2 b_i^T q + 2 delta_i rho_r = |b_i|^2 - delta_i^2,
// whose error is about 2 rho_i e_i, hence the weight (B C_delta B)^-1 with B = diag(rho_i).
// Candidates: Chan's step 1 (q and rho_r free) and step 2 (the squared-coordinate correction with
// rho_r^2 = |q|^2), and the two roots of the spherical-intersection quadratic obtained by solving
// for q as an affine function of rho_r and imposing rho_r = |q|, which also covers the minimal case
// (n pairs for n unknowns) and tags where Chan's step 1 is singular (e.g. equidistant from all
// anchors). Each is run twice (B = I, then B from the best estimate), and the candidate with the
// smallest whitened TDoA cost is kept: the root "consistent with the data".
//
// One algorithm, two storages: the closed form's candidates, the refinement and the solution's
// covariance are detail::TdoaCore (tdoa_core.hpp). Problems whose pairs all share one reference
// anchor (DTDoA) with the per-anchor noise model go through its allocation-free storage, FixedTdoa
// (fixed_tdoa.hpp); everything else through the dense storage below (DenseTdoa), which adds the
// conversion of any pair graph to differences against a reference and the whitening.
//
// Refinement (TdoaCore::gn_impl): Levenberg-Marquardt (Marquardt's diagonal scaling, so with the
// default small damping it is Gauss-Newton with automatic step control) on the residuals whitened
// once per solve by the Cholesky factor of the covariance, with the exact Hessian in place of
// J^T C^-1 J whenever it is positive definite; cov = (J^T C^-1 J)^-1. A covariance that is only
// positive semi-definite (redundant pairs such as every pair of anchors under the per-anchor
// model) is whitened by its pseudo-inverse square root, which is exact there because the
// differences and their noise both lie in its range.
#include "uwb/solve/tdoa.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "uwb/model/range_model.hpp"
#include "uwb/solve/detail/tdoa_core.hpp"
#include "uwb/solve/fixed_tdoa.hpp"

namespace uwb::solve {
namespace {

/// Eigenvalues of C below this fraction of the largest are its null space (redundant pairs).
constexpr double kNullEigenvalueFraction = 1e-12;
/// A covariance eigenvalue below -this fraction of the largest makes C not a covariance.
constexpr double kNegativeEigenvalueFraction = 1e-9;
/// Relative asymmetry tolerated in a user-given covariance.
constexpr double kSymmetryTolerance = 1e-9;

struct Prepared {
  int n = 3;
  double z_fixed = 0;   ///< z of the point when n == 2 (0 in planar mode)
  std::vector<Vec3> A;  ///< anchors in the measurement frame (planar: z = 0)
  VecX d;               ///< measured differences
  MatX C;               ///< pairs x pairs covariance
  MatX W;               ///< whitener, W^T W = C^-1 (or C^+), rows <= pairs
  Vec3 centroid = Vec3::Zero();
};

/// W with W^T W = C^-1 when C is positive definite (W = L^-1), else the pseudo-inverse square
/// root. False when C is not a covariance.
bool make_whitener(const MatX& C, MatX& W) {
  const Eigen::Index m = C.rows();
  Eigen::LLT<MatX> llt(C);
  if (llt.info() == Eigen::Success && llt.rcond() > kNullEigenvalueFraction) {
    W = llt.matrixL().solve(MatX::Identity(m, m));
    return W.allFinite();
  }
  Eigen::SelfAdjointEigenSolver<MatX> es(C);
  if (es.info() != Eigen::Success) return false;
  const VecX& l = es.eigenvalues();
  const double lmax = l.cwiseAbs().maxCoeff();
  if (!(lmax > 0) || l.minCoeff() < -kNegativeEigenvalueFraction * lmax) return false;
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < m; ++i) r += l(i) > kNullEigenvalueFraction * lmax;
  W.resize(r, m);
  r = 0;
  for (Eigen::Index i = 0; i < m; ++i)
    if (l(i) > kNullEigenvalueFraction * lmax)
      W.row(r++) = es.eigenvectors().col(i).transpose() / std::sqrt(l(i));
  return W.allFinite();
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

/// Checks the problem and builds the frame, covariance and whitener.
SolveStatus prepare(const TdoaProblem& prob, const Options& opts, Prepared& pr) {
  if (!opts.validate().empty()) return SolveStatus::kInvalidInput;
  const int na = static_cast<int>(prob.anchors.size());
  const int m = static_cast<int>(prob.pairs.size());
  for (const Vec3& a : prob.anchors)
    if (!a.allFinite()) return SolveStatus::kInvalidInput;
  if (!prob.anchor_sigma_m.empty() && static_cast<int>(prob.anchor_sigma_m.size()) != na)
    return SolveStatus::kInvalidInput;
  for (double s : prob.anchor_sigma_m)
    if (!(s > 0) || !std::isfinite(s)) return SolveStatus::kInvalidInput;
  for (const auto& p : prob.pairs)
    if (p.a < 0 || p.b < 0 || p.a >= na || p.b >= na || p.a == p.b || !std::isfinite(p.ddiff_m))
      return SolveStatus::kInvalidInput;
  if (prob.covariance) {
    const MatX& C = *prob.covariance;
    if (C.rows() != m || C.cols() != m || !C.allFinite()) return SolveStatus::kInvalidInput;
    if (m > 0 && (C - C.transpose()).cwiseAbs().maxCoeff() >
                     kSymmetryTolerance * C.cwiseAbs().maxCoeff())
      return SolveStatus::kInvalidInput;
  }
  pr.n = opts.dim;
  if (m < pr.n) return SolveStatus::kTooFewMeasurements;
  // Independent differences = anchors involved - connected components of the pair graph.
  std::vector<int> parent(na);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(na, 0);
  for (const auto& p : prob.pairs) {
    used[p.a] = used[p.b] = 1;
    parent[find_root(parent, p.a)] = find_root(parent, p.b);
  }
  int rank = 0;
  for (int i = 0; i < na; ++i)
    if (used[i]) rank += find_root(parent, i) != i;
  if (rank < pr.n) return SolveStatus::kTooFewMeasurements;

  const bool planar = opts.dim == 2 && !opts.known_height_m;
  pr.z_fixed = opts.dim == 2 && opts.known_height_m ? *opts.known_height_m : 0.0;
  pr.A.resize(na);
  pr.centroid.setZero();
  for (int i = 0; i < na; ++i) {
    pr.A[i] = planar ? Vec3(prob.anchors[i].x(), prob.anchors[i].y(), 0.0) : prob.anchors[i];
    pr.centroid += pr.A[i];
  }
  pr.centroid /= na;
  if (pr.n == 2) pr.centroid.z() = pr.z_fixed;
  pr.d.resize(m);
  for (int k = 0; k < m; ++k) pr.d(k) = prob.pairs[k].ddiff_m;
  pr.C = tdoa_covariance(prob);
  if (!make_whitener(pr.C, pr.W)) return SolveStatus::kInvalidInput;
  return SolveStatus::kOk;
}

/// The dense storage of the TDoA algorithm (detail::TdoaCore, tdoa_core.hpp): any pair graph,
/// the differences whitened by W (W^T W = C^-1, or C^+ when C is singular), on dynamic matrices.
template <int Dim>
class DenseTdoa : public detail::TdoaCore<DenseTdoa<Dim>, Dim> {
  using Base = detail::TdoaCore<DenseTdoa<Dim>, Dim>;
  friend Base;

 public:
  using typename Base::VecD;
  using typename Base::MatD;
  using typename Base::Solution;

  DenseTdoa(const Prepared& pr, const TdoaProblem& prob, const Options& opts) : pr_(pr), prob_(prob) {
    this->take_options(opts);  // validated by prepare()
    this->m_ = static_cast<int>(pr.d.size());
    this->centroid_ = pr.centroid;
  }

  /// The closed form only: iterations == 0.
  Solution linear() const {
    VecD x = this->centroid_.template head<Dim>();
    const SolveStatus st = linear_impl(x, detail::kTdoaLinearPasses);
    return this->finish(x, st);
  }

  /// Refinement from `initial` or the closed form's first pass.
  Solution solve(const Vec3* initial) const {
    VecD x = this->centroid_.template head<Dim>();
    // A degenerate closed form (e.g. too few anchors in one connected set of pairs) still
    // leaves the iteration from the centroid, which reports its own status.
    if (!initial) linear_impl(x, 1);  // a start only: the weight refresh is not needed
    Solution out;
    if (!this->start(initial, x, out)) return out;
    Point pts[2];
    evaluate_point(x, pts[0]);
    const Point* last = nullptr;
    return this->refine(x, pts, 0, &last);
  }

  /// r = measured - predicted at x (pair order and sign as given).
  void residuals(const VecD& x, VecX& r) const {
    r.resize(this->m_);
    evaluate(x, r, nullptr);
  }

 private:
  struct Point {
    MatD N;
    VecD g;
    double cost = 0;
    Vec3 p = Vec3::Zero();
    VecX coef;  ///< (C^-1 r) per anchor: d cost / d h_i's weight in Newton's curvature
  };

  void evaluate(const VecD& x, VecX& r, MatX* J) const {
    const Vec3 p = this->to_world(x);
    Eigen::Matrix<double, 1, 3> Jk;
    for (Eigen::Index k = 0; k < r.size(); ++k) {
      const auto& pair = prob_.pairs[k];
      const double h = model::TdoaRange{pr_.A[pair.a], pr_.A[pair.b]}.predict(p, J ? &Jk : nullptr);
      r(k) = pr_.d(k) - h;
      if (J) J->row(k) = Jk.leftCols(Dim);
    }
  }

  void evaluate_point(const VecD& x, Point& pt) const {
    const Eigen::Index m = pr_.d.size();
    VecX r(m);
    MatX J(m, Dim);
    evaluate(x, r, &J);
    const VecX rw = pr_.W * r;
    const MatX Jw = pr_.W * J;
    pt.N = Jw.transpose() * Jw;
    pt.g = Jw.transpose() * rw;
    pt.cost = rw.squaredNorm();
    pt.p = this->to_world(x);
    const VecX v = pr_.W.transpose() * rw;
    pt.coef = VecX::Zero(static_cast<Eigen::Index>(pr_.A.size()));
    for (Eigen::Index k = 0; k < m; ++k) {
      pt.coef(prob_.pairs[k].b) += v(k);
      pt.coef(prob_.pairs[k].a) -= v(k);
    }
  }

  /// Newton's Hessian N - sum_i coef_i (I - u_i u_i^T) / rho_i; an anchor within
  /// kTdoaMinWeightRange_m of the point is left out (its curvature is unbounded there).
  MatD hessian(const Point& pt) const {
    MatD H = pt.N;
    for (Eigen::Index i = 0; i < pt.coef.size(); ++i) {
      if (pt.coef(i) == 0) continue;
      const Vec3 dv = pt.p - pr_.A[static_cast<std::size_t>(i)];
      const double rho = dv.norm();
      if (rho < detail::kTdoaMinWeightRange_m) continue;
      const Vec3 u = dv / rho;
      const Mat3 Hi = (Mat3::Identity() - u * u.transpose()) / rho;
      H -= pt.coef(i) * Hi.template topLeftCorner<Dim, Dim>();
    }
    return H;
  }

  /// The closed form (see the file comment). On kOk, x holds the estimate.
  SolveStatus linear_impl(VecD& x, int passes) const {
    const Prepared& pr = pr_;
    const TdoaProblem& prob = prob_;
    const int na = static_cast<int>(pr.A.size());
    const int m = static_cast<int>(prob.pairs.size());
    // Reference: the anchor in most pairs; its connected component of the pair graph is used.
    std::vector<int> degree(na, 0), parent(na);
    std::iota(parent.begin(), parent.end(), 0);
    for (const auto& p : prob.pairs) {
      ++degree[p.a];
      ++degree[p.b];
      parent[find_root(parent, p.a)] = find_root(parent, p.b);
    }
    const int ref = static_cast<int>(std::max_element(degree.begin(), degree.end()) - degree.begin());
    const int ref_root = find_root(parent, ref);
    std::vector<int> col(na, -1), members;  // column of anchor i in delta (ref: none)
    for (int i = 0; i < na; ++i)
      if (i != ref && degree[i] > 0 && find_root(parent, i) == ref_root) {
        col[i] = static_cast<int>(members.size());
        members.push_back(i);
      }
    const int K = static_cast<int>(members.size());
    if (K < Dim) return SolveStatus::kDegenerateGeometry;  // component too small for the linear form
    std::vector<int> cp;
    for (int k = 0; k < m; ++k)
      if (find_root(parent, prob.pairs[k].a) == ref_root) cp.push_back(k);
    const int mc = static_cast<int>(cp.size());

    // Pairs -> per-anchor differences against the reference (generalised LS).
    MatX Cc(mc, mc), D = MatX::Zero(mc, K);
    VecX dc(mc);
    for (int i = 0; i < mc; ++i) {
      for (int j = 0; j < mc; ++j) Cc(i, j) = pr.C(cp[i], cp[j]);
      const auto& p = prob.pairs[cp[i]];
      if (col[p.b] >= 0) D(i, col[p.b]) += 1.0;
      if (col[p.a] >= 0) D(i, col[p.a]) -= 1.0;
      dc(i) = pr.d(cp[i]);
    }
    MatX Wc;
    if (mc == m) {
      Wc = pr.W;
    } else if (!make_whitener(Cc, Wc)) {
      return SolveStatus::kDegenerateGeometry;
    }
    const MatX WD = Wc * D;
    const MatX Nd = WD.transpose() * WD;  // = C_delta^-1
    Eigen::LLT<MatX> lltd(Nd);
    if (lltd.info() != Eigen::Success || !(lltd.rcond() >= this->rcond_min_))
      return SolveStatus::kDegenerateGeometry;
    const VecX delta = lltd.solve(WD.transpose() * (Wc * dc));

    // Chan & Ho's linear equations in q = p - a_ref: rows of G = [Gq g] and h.
    const Vec3 aref = pr.A[static_cast<std::size_t>(ref)];
    const double cz = Dim == 2 ? this->z_fixed_ - aref.z() : 0.0;  // fixed z offset of q (planar: 0)
    MatX G(K, Dim + 1);
    VecX h(K);
    for (int j = 0; j < K; ++j) {
      const Vec3 b = pr.A[static_cast<std::size_t>(members[j])] - aref;
      G.row(j).head(Dim) = 2.0 * b.head(Dim).transpose();
      G(j, Dim) = 2.0 * delta(j);
      h(j) = b.squaredNorm() - delta(j) * delta(j) - (Dim == 2 ? 2.0 * b.z() * cz : 0.0);
    }
    const VecD a0 = aref.template head<Dim>();
    double best_cost = std::numeric_limits<double>::infinity();
    VecD best = x;
    const auto consider = [&](const VecD& q) {
      const VecD xc = q + a0;
      if (!detail::all_finite(xc)) return;
      const double c = this->cost_at(xc);
      if (c < best_cost) {
        best_cost = c;
        best = xc;
      }
    };
    VecX bscale = VecX::Ones(K);
    for (int pass = 0; pass < passes; ++pass) {
      MatX W1 = Nd;  // (B C_delta B)^-1 = B^-1 C_delta^-1 B^-1
      for (int i = 0; i < K; ++i)
        for (int j = 0; j < K; ++j) W1(i, j) /= bscale(i) * bscale(j);
      const MatX WG = W1 * G;
      const Eigen::Matrix<double, Dim + 1, Dim + 1> N1 = G.transpose() * WG;
      const Eigen::Matrix<double, Dim + 1, 1> Gh = WG.transpose() * h;
      if (!detail::chan_pass<Dim>(N1, Gh, cz, this->rcond_min_, consider)) {
        if (pass == 0) return SolveStatus::kDegenerateGeometry;  // anchors do not span the space
        break;
      }
      if (!std::isfinite(best_cost)) break;
      const Vec3 p = this->to_world(best);
      for (int j = 0; j < K; ++j)
        bscale(j) = std::max(detail::kTdoaMinWeightRange_m, (p - pr.A[static_cast<std::size_t>(members[j])]).norm());
    }
    if (!std::isfinite(best_cost)) return SolveStatus::kDegenerateGeometry;
    x = best;
    return SolveStatus::kOk;
  }

  const Prepared& pr_;
  const TdoaProblem& prob_;
};

/// A solution of the dense storage as a Result (residuals in the pairs' order and sign, unit
/// weights).
template <int Dim>
Result dense_result(const DenseTdoa<Dim>& s, const FixedSolution<Dim>& sol) {
  Result res;
  res.status = sol.status;
  res.p_world = s.to_world(sol.p);
  res.cov.setZero();
  res.cov.template topLeftCorner<Dim, Dim>() = sol.cov;
  s.residuals(sol.p, res.residuals_m);
  res.weights = VecX::Ones(s.size());
  res.n_used = s.size();
  res.iterations = sol.iterations;
  res.cost = sol.cost;
  return res;
}

template <int Dim>
Result run_dense(const Prepared& pr, const TdoaProblem& problem, const Options& opts, const Vec3* initial,
                 bool linear_only) {
  const DenseTdoa<Dim> s(pr, problem, opts);
  if (!linear_only && initial && !initial->allFinite()) {
    Result res;
    res.status = SolveStatus::kInvalidInput;
    res.p_world = pr.centroid;
    return res;
  }
  return dense_result(s, linear_only ? s.linear() : s.solve(initial));
}

}  // namespace

MatX tdoa_covariance(const TdoaProblem& problem) {
  if (problem.covariance) return *problem.covariance;
  const auto& P = problem.pairs;
  const auto s2 = [&](int i) {
    const double s = problem.anchor_sigma_m.empty() ? 1.0 : problem.anchor_sigma_m.at(i);
    return s * s;
  };
  const Eigen::Index m = static_cast<Eigen::Index>(P.size());
  MatX C(m, m);
  // cov(d_ab, d_cd) = s_b^2 [b=d] + s_a^2 [a=c] - s_a^2 [a=d] - s_b^2 [b=c]
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) {
      const auto& u = P[i];
      const auto& v = P[j];
      double c = 0;
      if (u.b == v.b) c += s2(u.b);
      if (u.a == v.a) c += s2(u.a);
      if (u.a == v.b) c -= s2(u.a);
      if (u.b == v.a) c -= s2(u.b);
      C(i, j) = C(j, i) = c;
    }
  return C;
}

namespace {
/// prepare() for a public entry point: false (with `res` holding the failed status and the
/// anchors' centroid when there is one) when the problem cannot be solved.
bool prepare_or_fail(const TdoaProblem& problem, const Options& opts, Prepared& pr, Result& res) {
  res.status = prepare(problem, opts, pr);
  if (res.status == SolveStatus::kOk) return true;
  if (!pr.A.empty()) res.p_world = pr.centroid;
  return false;
}
}  // namespace

Result solve_tdoa_linear(const TdoaProblem& problem, const Options& opts) {
  if (auto fixed = solve_tdoa_linear_fixed(problem, opts)) return std::move(*fixed);
  return solve_tdoa_linear_general(problem, opts);
}

Result solve_tdoa(const TdoaProblem& problem, const Options& opts, const Vec3* initial) {
  if (auto fixed = solve_tdoa_fixed(problem, opts, initial)) return std::move(*fixed);
  return solve_tdoa_general(problem, opts, initial);
}

Result solve_tdoa_linear_general(const TdoaProblem& problem, const Options& opts) {
  Result res;
  Prepared pr;
  if (!prepare_or_fail(problem, opts, pr, res)) return res;
  return pr.n == 3 ? run_dense<3>(pr, problem, opts, nullptr, true) : run_dense<2>(pr, problem, opts, nullptr, true);
}

Result solve_tdoa_general(const TdoaProblem& problem, const Options& opts, const Vec3* initial) {
  Result res;
  Prepared pr;
  if (!prepare_or_fail(problem, opts, pr, res)) return res;
  return pr.n == 3 ? run_dense<3>(pr, problem, opts, initial, false) : run_dense<2>(pr, problem, opts, initial, false);
}

}  // namespace uwb::solve
