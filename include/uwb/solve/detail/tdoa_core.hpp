/// @file tdoa_core.hpp
/// Internal to uwb::solve: the one TDoA algorithm, generic over how a problem is stored. Two
/// storages use it:
///  - FixedTdoa<Dim, MaxPairs> (fixed_tdoa.hpp): differences against one shared reference anchor
///    with per-anchor noise, on fixed-capacity arrays, C^-1 applied by Sherman-Morrison
///    (allocation-free; the DTDoA pipeline's path);
///  - the dense storage of tdoa.cpp: any pair graph and any (even singular) covariance, on
///    dynamic matrices, whitened by W with W^T W = C^-1 (or C^+).
/// A storage `S` derives from TdoaCore<S, Dim> and provides
///  - `struct Point` with at least `MatD N` (J^T C^-1 J), `VecD g` (J^T C^-1 r) and `double cost`
///    (r^T C^-1 r), the model at one point;
///  - `void evaluate_point(const VecD& x, Point& pt) const`;
///  - `MatD hessian(const Point& pt) const`: Newton's Hessian N - sum_i (C^-1 r)_i d2 h_i there;
/// and fills the settings below when it loads (take_options, m_, centroid_). TdoaCore then holds
/// the algorithm: the refinement (gn_impl: Levenberg-Marquardt with Marquardt's scaling on the
/// whitened differences, Newton's Hessian where it is positive definite, the parabolic line
/// search, the chord stop, the stationary-point exit), the solution's covariance and fallbacks
/// (finish), and one pass of the closed form's candidates (chan_pass: Chan & Ho's step 1 and 2
/// and the spherical-intersection roots, given the pass's normal equations).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "uwb/core/check.hpp"
#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"
#include "uwb/solve/detail/chan_roots.hpp"
#include "uwb/solve/detail/small_cholesky.hpp"
#include "uwb/solve/fixed_multilateration.hpp"
#include "uwb/solve/problem.hpp"

namespace uwb::solve::detail {

/// Ranges shorter than this get this value in Chan's weight B and leave the Newton curvature [m].
inline constexpr double kTdoaMinWeightRange_m = 1e-3;
/// Marquardt scaling floor, relative to the largest diagonal entry of the normal matrix.
inline constexpr double kTdoaDiagonalFloor = 1e-9;
/// Damping beyond which no descent direction is left: the iterate is a minimum to rounding if
/// the undamped step there is below the step tolerance (kOk), else kStalled.
inline constexpr double kTdoaMaxLambda = 1e12;
/// The shortest fraction of a rejected step the line search of gn_impl tries.
inline constexpr double kTdoaBacktrackMin = 0.1;
/// Relative rounding of the whitened cost (about the residuals' rounding times their count).
inline constexpr double kTdoaCostRounding = 64 * std::numeric_limits<double>::epsilon();
/// Chan's weight refresh passes of the closed form (solve_tdoa_linear): pass 1 with B = I,
/// pass 2 with B = diag(rho_i) at the best estimate.
inline constexpr int kTdoaLinearPasses = 2;
/// The chord stop of gn_impl follows accepted steps of at most this many step tolerances: over
/// 1 cm at DTDoA's 1e-4 m the Hessian changes by about 1 cm / rho.
inline constexpr double kTdoaChordSteps = 100;

/// One pass of the closed form's candidates (Chan & Ho 1994) in q = p - a_ref, from the pass's
/// normal equations of theta = [q; rho_r]: N1 = G^T W1 G and Gh = G^T W1 h with G = [Gq g] the
/// rows 2 b_k^T, 2 delta_k, h_k = |b_k|^2 - delta_k^2 (- 2 b_k.z cz in 2-D with a fixed height)
/// and W1 = (B C_delta B)^-1. Candidates: the two roots of the spherical intersection
/// (q = qa + qb rho_r with rho_r^2 = |q|^2 + cz^2), Chan's step 1 (theta free) and step 2 (the
/// squared-coordinate correction), each passed to `consider(q)`. False when Gq^T W1 Gq is not
/// usable (the anchors do not span the space): no candidate then.
template <int Dim, class Consider>
bool chan_pass(const Eigen::Matrix<double, Dim + 1, Dim + 1>& N1, const Eigen::Matrix<double, Dim + 1, 1>& Gh,
               double cz, double rcond_min, Consider&& consider) {
  using VecD = Eigen::Matrix<double, Dim, 1>;
  using MatD = Eigen::Matrix<double, Dim, Dim>;
  using VecD1 = Eigen::Matrix<double, Dim + 1, 1>;
  using MatD1 = Eigen::Matrix<double, Dim + 1, Dim + 1>;
  // Spherical intersection: q(rho) = qa + qb rho, then rho^2 = |q(rho)|^2 + cz^2.
  const MatD M = N1.template topLeftCorner<Dim, Dim>();
  Eigen::LLT<MatD> lltm(M);
  if (lltm.info() != Eigen::Success || !(lltm.rcond() >= rcond_min)) return false;
  const VecD qa = lltm.solve(Gh.template head<Dim>());
  const VecD qb = -lltm.solve(N1.template topRightCorner<Dim, 1>());  // Gq^T W1 g
  chan_range_roots(qa, qb, cz, consider);
  // Chan's step 1: theta = [q; rho_r] free.
  Eigen::LLT<MatD1> llt1(N1);
  if (llt1.info() == Eigen::Success && llt1.rcond() >= rcond_min) {
    const VecD1 theta = llt1.solve(Gh);
    consider(VecD(theta.template head<Dim>()));
    // Chan's step 2: unknowns q_k^2 from h' = [q_k^2; rho^2 - cz^2], G' = [I; 1^T], with
    // cov(h') = B' cov(theta) B', B' = diag(theta) (so its inverse is B'^-1 N1 B'^-1).
    VecD1 hp, bp;
    for (int k = 0; k <= Dim; ++k) {
      bp(k) = std::abs(theta(k)) > 1e-12 ? theta(k) : 1e-12;
      hp(k) = theta(k) * theta(k);
    }
    hp(Dim) -= cz * cz;
    MatD1 Wp = N1;
    for (int i = 0; i <= Dim; ++i)
      for (int j = 0; j <= Dim; ++j) Wp(i, j) /= bp(i) * bp(j);
    Eigen::Matrix<double, Dim + 1, Dim> Gp = Eigen::Matrix<double, Dim + 1, Dim>::Zero();
    Gp.template topRows<Dim>().setIdentity();
    Gp.row(Dim).setOnes();
    Eigen::LLT<MatD> llt2(Gp.transpose() * Wp * Gp);
    if (llt2.info() == Eigen::Success) {
      const VecD z2 = llt2.solve(Gp.transpose() * (Wp * hp));
      VecD q;
      for (int k = 0; k < Dim; ++k) q(k) = std::copysign(std::sqrt(std::max(0.0, z2(k))), theta(k));
      consider(q);
    }
  }
  return true;
}

/// The algorithm over storage S (file comment). Dim == 3 solves x, y, z; Dim == 2 solves x, y,
/// planar (anchor z taken as 0) or with Options::known_height_m = h the 3-D distances with z
/// fixed at h.
template <class S, int Dim>
class TdoaCore {
  static_assert(Dim == 2 || Dim == 3, "Dim must be 2 or 3");

 public:
  using VecD = Eigen::Matrix<double, Dim, 1>;
  using MatD = Eigen::Matrix<double, Dim, Dim>;
  using Solution = FixedSolution<Dim>;

  /// Differences loaded (0 when the last load failed).
  int size() const { return m_; }

  /// Solved coordinates -> site frame (2-D: z is the known height, or 0 in planar mode).
  Vec3 to_world(const VecD& x) const {
    Vec3 p(0, 0, z_fixed_);
    p.template head<Dim>() = x;
    return p;
  }

  /// The fallback point (and the kDiverged test's centre): the anchors' centroid, in 2-D at
  /// the known height.
  const Vec3& centroid() const { return centroid_; }

 protected:
  const S& self() const { return static_cast<const S&>(*this); }

  /// Takes valid options into the settings below; kInvalidInput otherwise.
  SolveStatus take_options(const Options& opts) {
    if (!opts.validate().empty()) return SolveStatus::kInvalidInput;
    UWB_CHECK(opts.dim == Dim, "TDoA solver: opts.dim must equal Dim");
    max_iterations_ = opts.max_iterations;
    step_tol_ = opts.step_tolerance_m;
    lambda0_ = opts.lm_initial_lambda;
    max_distance_ = opts.max_distance_m;
    rcond_min_ = opts.degenerate_rcond;
    planar_ = Dim == 2 && !opts.known_height_m;
    z_fixed_ = Dim == 2 && opts.known_height_m ? *opts.known_height_m : 0.0;
    return SolveStatus::kOk;
  }

  /// The measurement frame: planar mode drops the anchors' z.
  Vec3 frame(const Vec3& a) const { return planar_ ? Vec3(a.x(), a.y(), 0.0) : a; }

  /// The whitened cost r^T C^-1 r at x.
  double cost_at(const VecD& x) const {
    typename S::Point pt;
    self().evaluate_point(x, pt);
    return pt.cost;
  }

  /// The start of a refinement from `initial` or the closed form (`x` holds the closed form's
  /// start on entry); kOk, or the solution to return (status kInvalidInput or kDiverged).
  bool start(const Vec3* initial, VecD& x, Solution& out) const {
    if (initial) {
      if (!all_finite(*initial)) {
        out.p = x;
        out.status = SolveStatus::kInvalidInput;
        return false;
      }
      x = initial->template head<Dim>();
    }
    if ((to_world(x) - centroid_).norm() > max_distance_) {
      out = finish(VecD(centroid_.template head<Dim>()), SolveStatus::kDiverged);
      return false;
    }
    return true;
  }

  /// gn_impl from x (pts[0] of two evaluated there, `iterations` steps taken so far) and the
  /// solution; `last` as gn_impl leaves it.
  template <class Point>
  Solution refine(VecD& x, Point* pts, int iterations, const Point** last) const {
    *last = nullptr;
    const SolveStatus st = gn_impl(x, pts, iterations, last);
    Solution out = finish(x, st, *last);
    out.iterations = iterations;
    return out;
  }

  /// Where no damped step lowers the cost: a minimum to rounding (kOk) when the undamped
  /// Gauss-Newton step N^-1 g there is shorter than the step tolerance, else kStalled (the
  /// gradient is not zero: a kink such as the tag on an anchor, or rounding far from a minimum).
  /// (Out of line and cold: reached only after the damping was raised, it stays out of the hot
  /// loop's code.)
  template <class Point>
  [[gnu::noinline, gnu::cold]] SolveStatus stationary(const Point& pt) const {
    MatD L;
    if (!cholesky(pt.N, L)) return SolveStatus::kDegenerateGeometry;
    const VecD dx = cholesky_solve(L, pt.g);
    return all_finite(dx) && dx.squaredNorm() < step_tol_ * step_tol_ ? SolveStatus::kOk : SolveStatus::kStalled;
  }

  /// Levenberg-Marquardt / Newton from x, with the model at x in pts[0] (of two) and
  /// `iterations` counting on from the steps taken before. Returns kOk, kMaxIterations,
  /// kDiverged, kDegenerateGeometry or kStalled (stationary()); x is the last accepted iterate.
  /// When it stops on a step shorter than the tolerance, `last` points to the model (normal
  /// matrix, cost) at the iterate that step was taken from, within step_tol_ of x; else it is
  /// left null.
  ///
  /// Newton's Hessian adds -sum_i (C^-1 r)_i d2 h_i; per anchor d2|p - a| = (I - u u^T) / rho, so
  /// it costs one pass over the anchors. With noisy data and weak geometry (far outside the
  /// hull) Gauss-Newton alone converges only linearly; the full Hessian, used when its damped
  /// form is positive definite, restores quadratic convergence. The covariance stays
  /// (J^T C^-1 J)^-1.
  template <class Point>
  SolveStatus gn_impl(VecD& x, Point* pts, int& iterations, const Point** last) const {
    // The model at the iterate and at the trial point; an accepted step flips `cur`.
    int cur = 0;
    MatD Ad, L;
    VecD dx, xn, diag;
    double cost = pts[0].cost;
    double lambda = lambda0_, nu = 2.0;
    const double step_tol2 = step_tol_ * step_tol_, max_d2 = max_distance_ * max_distance_;
    const double chord_max2 = kTdoaChordSteps * kTdoaChordSteps * step_tol2;
    for (int it = 0; it < max_iterations_; ++it) {
      const MatD& N = pts[cur].N;
      const MatD Hn = self().hessian(pts[cur]);
      const VecD& g = pts[cur].g;
      const double dmax = N.diagonal().maxCoeff();
      if (!(dmax > 0) || !std::isfinite(dmax)) return SolveStatus::kDegenerateGeometry;
      diag = N.diagonal().cwiseMax(kTdoaDiagonalFloor * dmax);
      // Newton's Hessian where, damped, it is positive definite, else Gauss-Newton's N. The
      // damped factorisation decides and is the first trial's: a non-finite Hn fails it (every
      // entry of a symmetric 3x3 reaches a pivot).
      Ad = Hn;
      Ad.diagonal() += lambda * diag;
      bool newton = cholesky(Ad, L);
      bool factored = newton;
      for (;;) {  // inner loop: raise the damping until the step lowers the cost
        ++iterations;
        if (!factored) {
          Ad = newton ? Hn : N;
          Ad.diagonal() += lambda * diag;
          // N (semi-definite) plus damping, or Hn plus damping that factored before: a failed
          // factorisation is rounding on a degenerate problem.
          if (!cholesky(Ad, L)) return SolveStatus::kDegenerateGeometry;
        }
        factored = false;
        dx = cholesky_solve(L, g);
        if (!all_finite(dx)) return SolveStatus::kDegenerateGeometry;
        xn = x + dx;
        if (dx.squaredNorm() < step_tol2) {
          // Short because damped? (Only once the damping has been raised in this solve.)
          if (lambda > lambda0_) {
            if (const SolveStatus st = stationary(pts[cur]); st != SolveStatus::kOk) return st;
          }
          x = xn;
          *last = &pts[cur];
          return SolveStatus::kOk;
        }
        Point& trial = pts[1 - cur];
        self().evaluate_point(xn, trial);
        const double cost_n = trial.cost;
        // A step whose predicted decrease is below the cost's rounding is taken as it is: there
        // cost_n <= cost is decided by rounding, and rejecting it stalled the iteration up to
        // ~1e-8 m (more in flat valleys) short of the minimum.
        if (cost_n <= cost || 0.5 * dx.dot(g) <= kTdoaCostRounding * (cost + m_)) {
          x = xn;
          cur = 1 - cur;
          cost = cost_n;
          lambda = std::max(lambda / 3.0, 1e-15);
          nu = 2.0;
          if ((to_world(x) - centroid_).squaredNorm() > max_d2) return SolveStatus::kDiverged;
          // The chord stop: after an accepted step no longer than kTdoaChordSteps tolerances,
          // that step's factorisation applied to the new gradient gives the next step to within
          // about |step| / rho relative (the Hessian changes that little over it); when that
          // chord step is under half the tolerance it is taken as the last one, which saves the
          // final Hessian and factorisation a solve spends only to find its step below the
          // tolerance.
          if (dx.squaredNorm() <= chord_max2 && iterations < max_iterations_) {
            const VecD dc = cholesky_solve(L, trial.g);
            if (dc.squaredNorm() < 0.25 * step_tol2 && all_finite(dc)) {
              ++iterations;
              x += dc;
              *last = &pts[cur];  // the trial, accepted above
              return SolveStatus::kOk;
            }
          }
          break;
        }
        if (iterations >= max_iterations_) return SolveStatus::kMaxIterations;
        // A Newton step that raised the cost: its model is the one that failed (near a
        // singular Hessian the step runs metres to tens of metres), so the same damping is
        // tried once on Gauss-Newton's positive semi-definite model before any shortening.
        if (newton) {
          newton = false;
          continue;
        }
        // The step overshot. Along it the cost is close to a parabola through f(0) = cost,
        // f'(0) = -2 g.dx and f(1) = cost_n: try its minimum (one evaluation, no factorisation)
        // before raising the damping, which from lambda0 needs several rejected steps to
        // shorten the step at all. Near a minimum the tail of a warm-started DTDoA solve
        // (8 or more iterations) went from 10 % to 3 % of the fixes with it.
        const double s = dx.dot(g);
        const double a = std::max(kTdoaBacktrackMin, s / (cost_n - cost + 2.0 * s));
        xn = x + a * dx;
        ++iterations;
        self().evaluate_point(xn, trial);
        if (trial.cost < cost) {
          x = xn;
          cur = 1 - cur;
          cost = trial.cost;
          if ((to_world(x) - centroid_).squaredNorm() > max_d2) return SolveStatus::kDiverged;
          break;
        }
        lambda *= nu;
        nu *= 2.0;
        if (lambda > kTdoaMaxLambda) return stationary(pts[cur]);
        if (iterations >= max_iterations_) return SolveStatus::kMaxIterations;
      }
      if (iterations >= max_iterations_) return SolveStatus::kMaxIterations;
    }
    return SolveStatus::kMaxIterations;
  }

  /// The solution at x: cost, covariance (J^T C^-1 J)^-1, status; an unusable status falls back
  /// to x when finite and near, else the centroid.
  /// With `last` (a converged gn_impl), N and the cost are taken from the last iterate, within
  /// the step tolerance of x, instead of being evaluated again at x: the covariance then differs
  /// by about step_tol_ / (distance to the anchors) relative, the cost by far less.
  template <class T = S>
  Solution finish(const VecD& x, SolveStatus st, const typename T::Point* last = nullptr) const {
    using Point = typename T::Point;
    Solution out;
    const Vec3 p = to_world(x);
    const bool near = all_finite(p) && (p - centroid_).norm() <= max_distance_;
    if ((st == SolveStatus::kOk || st == SolveStatus::kMaxIterations) && !near) st = SolveStatus::kDiverged;
    if (st == SolveStatus::kOk || st == SolveStatus::kMaxIterations) {
      MatD N;
      double cost = 0;
      if (last && st == SolveStatus::kOk) {
        N = last->N;
        cost = last->cost;
      } else {
        Point pt;
        self().evaluate_point(x, pt);
        N = pt.N;
        cost = pt.cost;
      }
      // cov = N^-1 by Cholesky; the geometry is degenerate when N is not positive definite or
      // its reciprocal 1-norm condition, exact at this size, is below the option's bound.
      MatD L;
      if (cholesky(N, L)) {
        out.cov = cholesky_inverse(L);
        if (1.0 / (norm1(N) * norm1(out.cov)) >= rcond_min_) {
          out.p = x;
          out.cost = cost;
          out.status = st;
          if (all_finite(out.cov)) return out;
        }
      }
      st = SolveStatus::kDegenerateGeometry;
    }
    out.p = near ? x : VecD(centroid_.template head<Dim>());
    out.cov.setZero();
    out.cost = cost_at(out.p);
    out.status = st;
    return out;
  }

  // Settings (take_options) and the loaded problem's size and centroid.
  int m_ = 0;
  Vec3 centroid_ = Vec3::Zero();
  int max_iterations_ = 20;
  double step_tol_ = 1e-9, lambda0_ = 1e-3, max_distance_ = 1e6, rcond_min_ = 1e-10;
  bool planar_ = false;
  double z_fixed_ = 0;
};

}  // namespace uwb::solve::detail
