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
// Routing: problems whose pairs all share one reference anchor (DTDoA) with the per-anchor noise
// model go through the allocation-free FixedTdoa of fixed_tdoa.hpp (the same algorithm on that
// structure); everything else through the general implementation below.
//
// Refinement: Levenberg-Marquardt (Marquardt's diagonal scaling, so with the default small damping
// it is Gauss-Newton with automatic step control) on the residuals whitened once per solve by the
// Cholesky factor of the covariance, with the exact Hessian in place of J^T C^-1 J whenever it is
// positive definite (cheap here, see gn_impl); cov = (J^T C^-1 J)^-1. A covariance that is only positive
// semi-definite (redundant pairs such as every pair of anchors under the per-anchor model) is
// whitened by its pseudo-inverse square root, which is exact there because the differences and
// their noise both lie in its range.
#include "uwb/solve/tdoa.hpp"

#include "uwb/solve/detail/chan_roots.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "uwb/model/range_model.hpp"
#include "uwb/solve/fixed_tdoa.hpp"

namespace uwb::solve {
namespace {

/// Eigenvalues of C below this fraction of the largest are its null space (redundant pairs).
constexpr double kNullEigenvalueFraction = 1e-12;
/// A covariance eigenvalue below -this fraction of the largest makes C not a covariance.
constexpr double kNegativeEigenvalueFraction = 1e-9;
/// Relative asymmetry tolerated in a user-given covariance.
constexpr double kSymmetryTolerance = 1e-9;
/// Ranges shorter than this get this value in Chan's weight B = diag(rho_i) [m].
constexpr double kMinWeightRange_m = 1e-3;
/// Marquardt scaling floor, relative to the largest diagonal entry of the normal matrix.
constexpr double kDiagonalFloor = 1e-9;
/// Chan's weight B = diag(rho_i) is unknown at first: pass 1 uses B = I, pass 2 the estimate.
constexpr int kLinearPasses = 2;
/// Damping beyond which no descent direction is left (then kOk or kStalled, see gn_impl).
constexpr double kMaxLambda = 1e12;
/// The shortest fraction of a rejected step the line search of gn_impl tries.
constexpr double kBacktrackMin = 0.1;
/// Relative rounding of the whitened cost (about the residuals' rounding times their count).
constexpr double kCostRounding = 64 * std::numeric_limits<double>::epsilon();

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

Vec3 to_point(const Prepared& pr, const VecX& x) {
  return pr.n == 3 ? Vec3(x(0), x(1), x(2)) : Vec3(x(0), x(1), pr.z_fixed);
}

/// r = measured - predicted at x; J (optional) = d predicted / d x.
void evaluate(const Prepared& pr, const TdoaProblem& prob, const VecX& x, VecX& r, MatX* J) {
  const Vec3 p = to_point(pr, x);
  Eigen::Matrix<double, 1, 3> Jk;
  for (Eigen::Index k = 0; k < r.size(); ++k) {
    const auto& pair = prob.pairs[k];
    const double h = model::TdoaRange{pr.A[pair.a], pr.A[pair.b]}.predict(p, J ? &Jk : nullptr);
    r(k) = pr.d(k) - h;
    if (J) J->row(k) = Jk.leftCols(pr.n);
  }
}

double whitened_cost(const Prepared& pr, const TdoaProblem& prob, const VecX& x, VecX& r) {
  evaluate(pr, prob, x, r, nullptr);
  return (pr.W * r).squaredNorm();
}

/// The closed-form first solution (see the file comment). On kOk, x holds the estimate.
SolveStatus linear_impl(const Prepared& pr, const TdoaProblem& prob, const Options& opts,
                        VecX& x, int passes) {
  const int n = pr.n;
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
  if (K < n) return SolveStatus::kDegenerateGeometry;  // component too small for the linear form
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
  if (lltd.info() != Eigen::Success || !(lltd.rcond() >= opts.degenerate_rcond))
    return SolveStatus::kDegenerateGeometry;
  const VecX delta = lltd.solve(WD.transpose() * (Wc * dc));

  // Chan & Ho's linear equations in q = p - a_ref.
  const Vec3 aref = pr.A[ref];
  const double cz = n == 2 ? pr.z_fixed - aref.z() : 0.0;  // fixed z offset of q (planar: 0)
  MatX Gq(K, n);
  VecX g(K), h(K);
  for (int j = 0; j < K; ++j) {
    const Vec3 b = pr.A[members[j]] - aref;
    Gq.row(j) = 2.0 * b.head(n).transpose();
    g(j) = 2.0 * delta(j);
    h(j) = b.squaredNorm() - delta(j) * delta(j) - (n == 2 ? 2.0 * b.z() * cz : 0.0);
  }

  double best_cost = std::numeric_limits<double>::infinity();
  VecX best(n), xc(n), rbuf(m);
  const auto consider = [&](const VecX& q) {
    xc = q + aref.head(n);
    if (!xc.allFinite()) return;
    const double c = whitened_cost(pr, prob, xc, rbuf);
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

    // Spherical intersection: q(rho) = qa + qb rho, then rho^2 = |q(rho)|^2 + cz^2.
    const MatX M = Gq.transpose() * W1 * Gq;
    Eigen::LLT<MatX> lltm(M);
    if (lltm.info() != Eigen::Success || !(lltm.rcond() >= opts.degenerate_rcond)) {
      if (pass == 0) return SolveStatus::kDegenerateGeometry;  // anchors do not span the space
      break;
    }
    const VecX qa = lltm.solve(Gq.transpose() * (W1 * h));
    const VecX qb = -lltm.solve(Gq.transpose() * (W1 * g));
    detail::chan_range_roots(qa, qb, cz, consider);

    // Chan's step 1: theta = [q; rho_r] free.
    MatX G(K, n + 1);
    G << Gq, g;
    const MatX N1 = G.transpose() * W1 * G;
    Eigen::LLT<MatX> llt1(N1);
    if (llt1.info() == Eigen::Success && llt1.rcond() >= opts.degenerate_rcond) {
      const VecX theta = llt1.solve(G.transpose() * (W1 * h));
      consider(theta.head(n));
      // Chan's step 2: unknowns q_k^2 from h' = [q_k^2; rho^2 - cz^2], G' = [I; 1^T], with
      // cov(h') = B' cov(theta) B', B' = diag(theta) (so its inverse is B'^-1 N1 B'^-1).
      VecX hp(n + 1), bp(n + 1);
      for (int k = 0; k <= n; ++k) {
        bp(k) = std::abs(theta(k)) > 1e-12 ? theta(k) : 1e-12;
        hp(k) = theta(k) * theta(k);
      }
      hp(n) -= cz * cz;
      MatX Wp = N1;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) Wp(i, j) /= bp(i) * bp(j);
      MatX Gp = MatX::Zero(n + 1, n);
      Gp.topRows(n).setIdentity();
      Gp.row(n).setOnes();
      Eigen::LLT<MatX> llt2(Gp.transpose() * Wp * Gp);
      if (llt2.info() == Eigen::Success) {
        const VecX z2 = llt2.solve(Gp.transpose() * (Wp * hp));
        VecX q(n);
        for (int k = 0; k < n; ++k) q(k) = std::copysign(std::sqrt(std::max(0.0, z2(k))), theta(k));
        consider(q);
      }
    }
    if (!std::isfinite(best_cost)) break;
    const Vec3 p = to_point(pr, best);
    for (int j = 0; j < K; ++j)
      bscale(j) = std::max(kMinWeightRange_m, (p - pr.A[members[j]]).norm());
  }
  if (!std::isfinite(best_cost)) return SolveStatus::kDegenerateGeometry;
  x = best;
  return SolveStatus::kOk;
}

/// Levenberg-Marquardt / Gauss-Newton from x. Returns kOk (converged), kMaxIterations,
/// kDiverged, kDegenerateGeometry or kStalled (no damped step lowers the cost, the undamped
/// step is not below the tolerance); x is the last accepted iterate.
SolveStatus gn_impl(const Prepared& pr, const TdoaProblem& prob, const Options& opts, VecX& x,
                    int& iterations) {
  const int n = pr.n;
  const Eigen::Index m = pr.d.size();
  VecX r(m), rn(m), rw(pr.W.rows()), g(n), dx(n), xn(n), diag(n);
  MatX J(m, n), Jn(m, n), Jw(pr.W.rows(), n), N(n, n), Ad(n, n);
  Eigen::LDLT<MatX> ldlt(n);
  Eigen::LLT<MatX> newton(n);
  VecX v(m), coef(static_cast<Eigen::Index>(pr.A.size()));
  MatX Hn(n, n);
  evaluate(pr, prob, x, r, &J);
  rw.noalias() = pr.W * r;
  double cost = rw.squaredNorm();
  double lambda = opts.lm_initial_lambda, nu = 2.0;
  iterations = 0;
  for (int it = 0; it < opts.max_iterations; ++it) {
    Jw.noalias() = pr.W * J;
    N.noalias() = Jw.transpose() * Jw;
    g.noalias() = Jw.transpose() * rw;
    const double dmax = N.diagonal().maxCoeff();
    if (!(dmax > 0) || !std::isfinite(dmax)) return SolveStatus::kDegenerateGeometry;
    diag = N.diagonal().cwiseMax(kDiagonalFloor * dmax);
    // Newton's Hessian adds -sum_k (C^-1 r)_k d2h_k; per anchor d2|p - a| = (I - u u^T) / rho,
    // so it costs one pass over the anchors. With noisy data and weak geometry (far outside the
    // hull) Gauss-Newton alone converges only linearly; the full Hessian, used when positive
    // definite, restores quadratic convergence. The covariance stays (J^T C^-1 J)^-1.
    v.noalias() = pr.W.transpose() * rw;
    coef.setZero();
    for (Eigen::Index k = 0; k < m; ++k) {
      coef(prob.pairs[k].b) += v(k);
      coef(prob.pairs[k].a) -= v(k);
    }
    Hn = N;
    {
      const Vec3 p = to_point(pr, x);
      for (Eigen::Index i = 0; i < coef.size(); ++i) {
        if (coef(i) == 0) continue;
        const Vec3 dv = p - pr.A[i];
        const double rho = dv.norm();
        if (rho < kMinWeightRange_m) continue;  // curvature unbounded at an anchor: leave it out
        const Vec3 ui = dv / rho;
        const Mat3 Hi = (Mat3::Identity() - ui * ui.transpose()) / rho;
        Hn -= coef(i) * Hi.topLeftCorner(n, n);
      }
    }
    // Newton where the damped Hessian is positive definite (as FixedTdoa decides it, with the
    // factorisation its first trial uses), else Gauss-Newton.
    Ad = Hn;
    Ad.diagonal() += lambda * diag;
    newton.compute(Ad);
    bool use_newton = newton.info() == Eigen::Success && Hn.allFinite();
    for (;;) {  // inner loop: raise the damping until the step lowers the cost
      Ad = use_newton ? Hn : N;
      Ad.diagonal() += lambda * diag;
      ldlt.compute(Ad);
      dx = ldlt.solve(g);
      ++iterations;
      if (!dx.allFinite()) return SolveStatus::kDegenerateGeometry;
      xn = x + dx;
      if (dx.norm() < opts.step_tolerance_m) {
        // Short because damped? (Only once the damping has been raised in this solve.)
        if (lambda > opts.lm_initial_lambda) {
          Eigen::LLT<MatX> lltn(N);
          if (lltn.info() != Eigen::Success) return SolveStatus::kDegenerateGeometry;
          const VecX d0 = lltn.solve(g);
          if (!(d0.allFinite() && d0.norm() < opts.step_tolerance_m)) return SolveStatus::kStalled;
        }
        x = xn;
        return SolveStatus::kOk;
      }
      evaluate(pr, prob, xn, rn, &Jn);
      rw.noalias() = pr.W * rn;
      const double cost_n = rw.squaredNorm();
      // A step whose predicted decrease is below the cost's rounding is taken as it is: there
      // cost_n <= cost is decided by rounding, and rejecting it stalled the iteration up to
      // ~1e-8 m (more in flat valleys) short of the minimum.
      if (cost_n <= cost || 0.5 * dx.dot(g) <= kCostRounding * (cost + static_cast<double>(m))) {
        x.swap(xn);
        r.swap(rn);
        J.swap(Jn);
        cost = cost_n;
        lambda = std::max(lambda / 3.0, 1e-15);
        nu = 2.0;
        if ((to_point(pr, x) - pr.centroid).norm() > opts.max_distance_m)
          return SolveStatus::kDiverged;
        // The chord stop (as FixedTdoa's): after a step of at most detail::kTdoaChordSteps
        // tolerances, its factorisation applied to the new gradient gives the next step; under
        // half the tolerance that step is taken as the last, without a new Hessian or
        // factorisation. (When it is not, the next iteration forms this gradient again: the
        // general path is not the hot one, and keeping the loop's shape keeps it beside
        // FixedTdoa's.)
        if (dx.norm() <= detail::kTdoaChordSteps * opts.step_tolerance_m && iterations < opts.max_iterations) {
          Jw.noalias() = pr.W * J;
          g.noalias() = Jw.transpose() * rw;
          const VecX dc = ldlt.solve(g);
          if (dc.norm() < 0.5 * opts.step_tolerance_m && dc.allFinite()) {
            ++iterations;
            x += dc;
            return SolveStatus::kOk;
          }
        }
        break;
      }
      if (iterations >= opts.max_iterations) return SolveStatus::kMaxIterations;
      // A Newton step that raised the cost: its model is the one that failed (near a singular
      // Hessian the step runs metres to tens of metres), so the same damping is tried once on
      // Gauss-Newton's positive semi-definite model before any shortening.
      if (use_newton) {
        use_newton = false;
        continue;
      }
      // The step overshot. Along it the cost is close to a parabola through f(0) = cost,
      // f'(0) = -2 g.dx and f(1) = cost_n: try its minimum (one evaluation, no factorisation)
      // before raising the damping, which from lm_initial_lambda needs several rejected steps
      // to shorten the step at all. Near a minimum the tail of a warm-started DTDoA solve
      // (8 or more iterations) went from 10 % to 3 % of the fixes with it.
      const double s = dx.dot(g);
      xn = x + std::max(kBacktrackMin, s / (cost_n - cost + 2.0 * s)) * dx;
      ++iterations;
      evaluate(pr, prob, xn, rn, &Jn);
      rw.noalias() = pr.W * rn;
      if (const double cost_b = rw.squaredNorm(); cost_b < cost) {
        x.swap(xn);
        r.swap(rn);
        J.swap(Jn);
        cost = cost_b;
        if ((to_point(pr, x) - pr.centroid).norm() > opts.max_distance_m)
          return SolveStatus::kDiverged;
        break;
      }
      lambda *= nu;
      nu *= 2.0;
      if (lambda > kMaxLambda) {
        // No damped step lowers the cost: a minimum to rounding when the undamped Gauss-Newton
        // step is below the tolerance (as FixedTdoa::stationary), else stalled.
        rw.noalias() = pr.W * r;
        Eigen::LLT<MatX> lltn(N);
        if (lltn.info() != Eigen::Success) return SolveStatus::kDegenerateGeometry;
        const VecX d0 = lltn.solve(g);
        return d0.allFinite() && d0.norm() < opts.step_tolerance_m ? SolveStatus::kOk
                                                                   : SolveStatus::kStalled;
      }
      if (iterations >= opts.max_iterations) return SolveStatus::kMaxIterations;
    }
    if (iterations >= opts.max_iterations) return SolveStatus::kMaxIterations;
  }
  return SolveStatus::kMaxIterations;
}

/// Fills the result at x: residuals, cost, covariance (J^T C^-1 J)^-1, status.
void finish(const Prepared& pr, const TdoaProblem& prob, const Options& opts, const VecX& x,
            SolveStatus st, Result& res) {
  const int n = pr.n;
  const Eigen::Index m = pr.d.size();
  const Vec3 p = to_point(pr, x);
  res.residuals_m.resize(m);
  res.weights = VecX::Ones(m);
  res.n_used = static_cast<int>(m);
  if (st == SolveStatus::kOk || st == SolveStatus::kMaxIterations) {
    if (!p.allFinite() || (p - pr.centroid).norm() > opts.max_distance_m) st = SolveStatus::kDiverged;
  }
  if (st == SolveStatus::kOk || st == SolveStatus::kMaxIterations) {
    MatX J(m, n);
    evaluate(pr, prob, x, res.residuals_m, &J);
    const MatX Jw = pr.W * J;
    res.cost = (pr.W * res.residuals_m).squaredNorm();
    Eigen::LLT<MatX> llt(Jw.transpose() * Jw);
    if (llt.info() == Eigen::Success && llt.rcond() >= opts.degenerate_rcond) {
      res.cov.setZero();
      res.cov.topLeftCorner(n, n) = llt.solve(MatX::Identity(n, n));
      res.p_world = p;
      res.status = st;
      if (res.cov.allFinite()) return;
    }
    st = SolveStatus::kDegenerateGeometry;
  }
  // Not usable: the best finite point (the given start if finite, else the centroid).
  res.p_world = p.allFinite() && (p - pr.centroid).norm() <= opts.max_distance_m ? p : pr.centroid;
  res.cov.setZero();
  VecX xf = res.p_world.head(n);
  evaluate(pr, prob, xf, res.residuals_m, nullptr);
  res.cost = (pr.W * res.residuals_m).squaredNorm();
  res.status = st;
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
  VecX x = pr.centroid.head(pr.n);
  const SolveStatus st = linear_impl(pr, problem, opts, x, kLinearPasses);
  finish(pr, problem, opts, x, st, res);
  res.iterations = 0;
  return res;
}

Result solve_tdoa_general(const TdoaProblem& problem, const Options& opts, const Vec3* initial) {
  Result res;
  Prepared pr;
  if (!prepare_or_fail(problem, opts, pr, res)) return res;
  VecX x = pr.centroid.head(pr.n);
  if (initial) {
    if (!initial->allFinite()) {
      res.status = SolveStatus::kInvalidInput;
      res.p_world = pr.centroid;
      return res;
    }
    x = initial->head(pr.n);
  } else {
    // A degenerate closed form (e.g. too few anchors in one connected set of pairs) still
    // leaves the iteration from the centroid, which reports its own status.
    linear_impl(pr, problem, opts, x, 1);  // a start only: the weight refresh is not needed
  }
  if ((to_point(pr, x) - pr.centroid).norm() > opts.max_distance_m) {
    finish(pr, problem, opts, pr.centroid.head(pr.n), SolveStatus::kDiverged, res);
    return res;
  }
  int iterations = 0;
  const SolveStatus st = gn_impl(pr, problem, opts, x, iterations);
  finish(pr, problem, opts, x, st, res);
  res.iterations = iterations;
  return res;
}

}  // namespace uwb::solve
