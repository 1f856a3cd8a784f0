/// @file fixed_multilateration.hpp
/// The one implementation of range multilateration (thesis 3.1.1 and 3.2.3): linear LS by
/// differencing squared ranges against a reference anchor (eq. (3.3)-(3.4) and the
/// multi-measurement form after (3.5)), weighted LS with the covariance of the differenced
/// squared ranges (eq. (3.11)-(3.13), generalised to per-measurement sigma, see below), and
/// non-linear LS (eq. (3.5), weighted by 1/sigma^2) by Gauss-Newton or Levenberg-Marquardt.
///
/// `FixedMultilateration<Dim, MaxN>` keeps the problem on Eigen fixed-capacity storage
/// (`Eigen::Matrix<double, Dynamic, Dim, 0, MaxN, Dim>`) and allocates nothing while loading or
/// solving; it is header-only, has no virtual calls and solves Dim x Dim normal equations with
/// a closed-form fixed-size inverse. The span-based functions of multilateration.hpp dispatch to
/// `FixedMultilateration<Dim, kFixedCapacity>` for n <= kFixedCapacity and to
/// `FixedMultilateration<Dim, Eigen::Dynamic>` (same code, heap storage) above it.
///
/// Unknowns. Dim == 3 solves x, y, z. Dim == 2 solves x, y: planar (anchor z ignored, ranges
/// taken as planar) or, with Options::known_height_m = h, the 3-D ranges with z fixed at h, so
/// that a range predicts sqrt(|p_xy - a_xy|^2 + (z_a - h)^2) and the linear solve uses
/// rho^2 - (z_a - h)^2 as the planar squared range (thesis 3.1.1, the z = h projection).
///
/// Linear reference (eq. (3.3)). The reference is the first measurement's anchor a_r. Every
/// measurement to an anchor coincident with a_r (within kCoincidentAnchor_m) is a reference
/// measurement; the reference squared range is their mean qbar_r. Every other measurement i
/// gives one row 2 (a_i - a_r)^T (p - a_r) = |a_i - a_r|^2 - q_i + qbar_r, q_i = rho_i^2 (minus
/// (z_i - h)^2 with a known height). With one measurement per anchor this is exactly (3.4);
/// with repeated anchors every measurement is used (the thesis's paired j-th measurements need
/// equal m_i, the mean does not). Coordinates are shifted to a_r for conditioning.
///
/// WLS covariance (assumption, eq. (3.12) generalised). For rho_i = rhobar_i + eta_i,
/// eta_i ~ N(0, s_i^2), var(rho_i^2) = 4 rhobar_i^2 s_i^2 + 2 s_i^4 exactly (Gaussian eta). The
/// rows' right-hand sides are c_i = const - q_i + qbar_r, so their covariance is
///   N = diag(d_i) + v 1 1^T,  d_i = var(q_i),  v = var(qbar_r) = sum_{j in R} var(q_j) / m_r^2.
/// With one reference measurement and equal sigma, N = 4 sigma^2 (diag(rho_i^2) + rho_1^2 1 1^T)
/// + O(sigma^4): the thesis's (3.12) times 4 (the thesis omits the 4 because its (3.11) carries
/// a compensating 1/2 on the solution; the covariance (3.13) needs the factor). The 2 s^4 term
/// keeps N positive definite when the tag sits on an anchor. N^-1 is applied by
/// Sherman-Morrison in O(n). solve_wls evaluates N at the measured ranges, solves, re-evaluates
/// N at the estimate and solves again; cov = (A^T N^-1 A)^-1 (eq. (3.13)). The plain linear
/// solve reports the propagated cov = M^-1 A^T N A M^-1, M = A^T A, with N at the estimate.
///
/// Degeneracy. Fewer than Dim + 1 distinct anchors -> kTooFewMeasurements (this includes
/// repeated measurements of too few anchors). The linear solve declares kDegenerateGeometry when
/// the reciprocal 1-norm condition number of M = A^T A is below Options::degenerate_rcond:
/// collinear anchors in 2-D, coplanar anchors in 3-D. The non-linear solvers do not refuse that
/// geometry (rule): when the linear start is degenerate they start from the anchors' best-fit
/// line (2-D) or plane (3-D), solve the linear problem inside it, and lift the point off it by
/// the mean residual height sqrt(mean(q_i - |u - u_i|^2)) along the normal, towards the side of
/// the site origin (towards +y in 2-D / +z in 3-D when the origin lies on the line/plane; pass
/// `initial` to choose the other mirror solution). The rank of J^T W J then decides: an iterate
/// or solution whose normal matrix has rcond below degenerate_rcond is kDegenerateGeometry (the
/// tag in the anchors' plane), otherwise the solution stands.
///
/// Steps. Gauss-Newton uses the exact Hessian of the cost (J^T W J minus the residual
/// curvature sum w_i e_i (I - J_i J_i^T) / r_i) whenever it is positive definite, and the
/// Gauss-Newton matrix J^T W J otherwise: near the solution this is Newton's method, which
/// converges quadratically where plain GN crawls (the weak vertical direction of a flat array
/// needed up to 20+ GN steps at sigma 0.1 m). A Newton step that raises the cost is replaced by
/// the Gauss-Newton step from the same point (far from the minimum the residual curvature can
/// point the wrong way). Levenberg-Marquardt keeps J^T W J with damping.
///
/// Iterations. Converged (kOk) when a step is shorter than Options::step_tolerance_m, or when
/// two successive Newton steps s_prev, s (s < s_prev / 10) predict a next step s^3 / s_prev^2
/// below it (quadratic convergence: the step after would change nothing that matters); after
/// Options::max_iterations steps without that, kMaxIterations with the last iterate.
/// Levenberg-Marquardt: a rejected step shorter than the tolerance counts as converged only when
/// the undamped step J^T W J \ g is shorter too; when it is not and the damping has reached
/// kLmLambdaMax, kStalled (no step lowers the cost, yet the gradient is not zero: a kink such as
/// the tag on an anchor with a negative range). An iterate
/// (or start) farther than Options::max_distance_m from the anchors' centroid is kDiverged. At
/// the estimate: cov = (J^T W J)^-1, W = diag(w_i / s_i^2) (w_i the robust weights, 1 unless
/// set), cost = sum w_i (r_i / s_i)^2 with r = measured - predicted. A tag exactly on an anchor
/// gives that row a zero Jacobian (the range's gradient is undefined there), never NaN.
///
/// Input rules: a non-finite anchor, range or sigma, or sigma <= 0, or more than MaxN
/// measurements -> kInvalidInput from load(). Ranges may be negative (short ranges after bias
/// correction). Options that fail Options::validate() are a programmer error: UWB_CHECK.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <span>

#include "uwb/core/check.hpp"
#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"
#include "uwb/solve/problem.hpp"

namespace uwb::solve {

/// Measurements held on the stack by the span-based solvers (above it they use heap storage).
inline constexpr int kFixedCapacity = 16;

/// Two anchors closer than this (in the solved coordinates, max-norm) are the same anchor [m].
inline constexpr double kCoincidentAnchor_m = 1e-9;

/// Marquardt damping bounds: lambda is multiplied/divided by kLmLambdaFactor per rejected /
/// accepted step and kept in [kLmLambdaMin, kLmLambdaMax] (Nielsen-style simple schedule).
inline constexpr double kLmLambdaFactor = 10.0;
/// Two successive Newton steps count as quadratic convergence when the second is shorter than
/// this fraction of the first.
inline constexpr double kQuadraticPhaseRatio = 0.1;
inline constexpr double kLmLambdaMin = 1e-12;
inline constexpr double kLmLambdaMax = 1e12;

/// Estimate in the solved coordinates.
template <int Dim>
struct FixedSolution {
  Eigen::Matrix<double, Dim, 1> p = Eigen::Matrix<double, Dim, 1>::Zero();
  Eigen::Matrix<double, Dim, Dim> cov = Eigen::Matrix<double, Dim, Dim>::Zero();
  int iterations = 0;
  double cost = 0;
  SolveStatus status = SolveStatus::kInvalidInput;
};

namespace detail {

/// True when every coefficient is finite. A plain loop: Eigen's allFinite() goes through
/// recursive unrollers that GCC leaves as calls in this hot path.
template <class M>
inline bool all_finite(const M& m) {
  const double* d = m.data();
  bool ok = true;
  for (Eigen::Index i = 0; i < m.size(); ++i) ok &= std::isfinite(d[i]);
  return ok;
}

/// Reciprocal 1-norm condition number of a small SPD matrix, with its inverse (closed form for
/// fixed 2x2 / 3x3). Returns 0 when singular or non-finite.
template <class Mat>
double rcond_inverse(const Mat& m, Mat& inv) {
  const double det = m.determinant();
  if (!(std::abs(det) > 0) || !std::isfinite(det)) {
    inv.setZero();
    return 0;
  }
  inv = m.inverse();
  if (!all_finite(inv)) {
    inv.setZero();
    return 0;
  }
  const double n1 = m.cwiseAbs().colwise().sum().maxCoeff();
  const double ni = inv.cwiseAbs().colwise().sum().maxCoeff();
  const double rc = 1.0 / (n1 * ni);
  return std::isfinite(rc) ? rc : 0.0;
}

/// Inverse of a small symmetric matrix for an iteration step, with a cheap degeneracy guard
/// instead of the exact rcond (used once at the solution): det / (trace / D)^D, which is below
/// D^D * lambda_min / lambda_max for an SPD matrix, must reach `rcond_min`. False when the guard
/// fails or the matrix is not positive definite.
template <class Mat>
bool spd_inverse_guarded(const Mat& m, double rcond_min, Mat& inv) {
  constexpr int D = Mat::RowsAtCompileTime;
  const double det = m.determinant();
  const double t = m.trace() / D;
  if (!(t > 0) || !(det > 0)) return false;
  double tp = t;
  for (int k = 1; k < D; ++k) tp *= t;
  if (!(det >= rcond_min * tp)) return false;
  inv = m.inverse();
  return all_finite(inv);
}

/// Exact variance of rho^2 for rho = rhobar + N(0, s^2): 4 rhobar^2 s^2 + 2 s^4.
inline double var_sq_range(double rhobar2, double s) {
  const double s2 = s * s;
  return 4.0 * rhobar2 * s2 + 2.0 * s2 * s2;
}

}  // namespace detail

template <int Dim, int MaxN = kFixedCapacity>
class FixedMultilateration {
  static_assert(Dim == 2 || Dim == 3, "Dim must be 2 or 3");

 public:
  using VecD = Eigen::Matrix<double, Dim, 1>;
  using MatD = Eigen::Matrix<double, Dim, Dim>;
  using AnchorMat = Eigen::Matrix<double, Eigen::Dynamic, Dim, 0, MaxN, Dim>;
  using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxN, 1>;
  using Solution = FixedSolution<Dim>;

  /// Loads the problem. Returns kOk, kInvalidInput or kTooFewMeasurements (see the file doc).
  /// Robust weights are reset to 1. `opts` must pass validate() (UWB_CHECK) and have
  /// opts.dim == Dim.
  SolveStatus load(std::span<const RangeObs> obs, const Options& opts) {
    const std::string err = opts.validate();
    UWB_CHECK(err.empty(), err.c_str());
    UWB_CHECK(opts.dim == Dim, "FixedMultilateration: opts.dim must equal Dim");
    max_iterations_ = opts.max_iterations;
    step_tol_ = opts.step_tolerance_m;
    lm_lambda0_ = opts.lm_initial_lambda;
    max_distance_ = opts.max_distance_m;
    rcond_min_ = opts.degenerate_rcond;
    has_height_ = Dim == 2 && opts.known_height_m.has_value();
    height_ = has_height_ ? *opts.known_height_m : 0.0;
    n_ = 0;
    const auto n = static_cast<Eigen::Index>(obs.size());
    if (MaxN != Eigen::Dynamic && n > MaxN) return SolveStatus::kInvalidInput;
    a_.resize(n, Dim);
    range_.resize(n);
    sigma_.resize(n);
    inv_var_.resize(n);
    dz2_.resize(n);
    w_.resize(n);
    centroid_.setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const RangeObs& o = obs[static_cast<std::size_t>(i)];
      if (!detail::all_finite(o.anchor) || !std::isfinite(o.range_m) || !std::isfinite(o.sigma_m) ||
          !(o.sigma_m > 0))
        return SolveStatus::kInvalidInput;
      a_.row(i) = o.anchor.template head<Dim>().transpose();
      range_(i) = o.range_m;
      sigma_(i) = o.sigma_m;
      inv_var_(i) = 1.0 / (o.sigma_m * o.sigma_m);
      const double dz = has_height_ ? o.anchor.z() - height_ : 0.0;
      dz2_(i) = dz * dz;
      w_(i) = 1.0;
      centroid_ += a_.row(i).transpose();
    }
    n_ = static_cast<int>(n);
    if (n_ == 0) return SolveStatus::kTooFewMeasurements;
    centroid_ /= n_;
    int distinct = 0;
    for (int i = 0; i < n_; ++i) {
      bool seen = false;
      for (int j = 0; j < i && !seen; ++j) seen = coincident(i, j);
      distinct += seen ? 0 : 1;
    }
    distinct_ = distinct;
    ref_.resize(n);
    m_r_ = 0;
    for (int i = 0; i < n_; ++i) {
      ref_(i) = coincident(i, 0) ? 1.0 : 0.0;
      m_r_ += ref_(i) > 0 ? 1 : 0;
    }
    if (distinct_ < Dim + 1) return SolveStatus::kTooFewMeasurements;
    return SolveStatus::kOk;
  }

  int size() const { return n_; }
  int distinct_anchors() const { return distinct_; }
  const VecD& centroid() const { return centroid_; }

  /// Robust weights in [0, 1] multiplying 1/sigma^2 in the non-linear solvers (default 1).
  VecN& weights() { return w_; }
  const VecN& weights() const { return w_; }

  /// Predicted range of measurement i at p (3-D with the known height, else in Dim).
  double predict(int i, const VecD& p) const {
    return std::sqrt((p - a_.row(i).transpose()).squaredNorm() + dz2_(i));
  }
  /// Normalised residual (measured - predicted) / sigma of measurement i at p.
  double normalised_residual(int i, const VecD& p) const {
    return (range_(i) - predict(i, p)) / sigma_(i);
  }
  double range(int i) const { return range_(i); }
  double sigma(int i) const { return sigma_(i); }

  /// Solved coordinates <-> site frame (2-D: z is the known height or 0).
  Vec3 to_world(const VecD& p) const {
    Vec3 w(0, 0, height_);
    w.template head<Dim>() = p;
    return w;
  }
  static VecD from_world(const Vec3& p) { return p.template head<Dim>(); }

  /// Linear LS, eq. (3.4), with the propagated covariance.
  Solution linear() const { return linear_impl(false); }

  /// Weighted linear LS, eq. (3.11)-(3.13) (one refinement of N at the estimate).
  Solution wls() const { return linear_impl(true); }

  /// Gauss-Newton on eq. (3.5). Starts from `initial` (site frame) or the linear solution, or
  /// the lifted fallback when that is degenerate.
  Solution gauss_newton(const Vec3* initial = nullptr) const { return iterate(initial, false); }

  /// Levenberg-Marquardt (Marquardt's diagonal scaling) on eq. (3.5); same start rule.
  Solution levenberg_marquardt(const Vec3* initial = nullptr) const {
    return iterate(initial, true);
  }

  /// The start the non-linear solvers use without `initial`; false when none exists.
  bool start_point(VecD& p) const {
    const Solution lin = linear_impl(false, /*with_cov=*/false);
    if (lin.status == SolveStatus::kOk) {
      p = lin.p;
      return true;
    }
    return lifted_start(p);
  }

  /// Normal matrix H = J^T W J, gradient g = J^T W r and cost sum w (r/s)^2 at p. With
  /// `newton`, also the exact Hessian of the cost: H - sum w_i e_i (I - J_i J_i^T) / r_i
  /// (the second derivative of r_i = |p - a_i| is (I - J_i J_i^T) / r_i).
  double accumulate(const VecD& p, MatD& H, VecD& g, MatD* newton = nullptr) const {
    // Symmetric sums are accumulated on the upper triangle only and mirrored at the end;
    // the curvature is sum c_i I - sum c_i J_i J_i^T with c_i = w_i e_i / r_i.
    H.setZero();
    g.setZero();
    MatD K = MatD::Zero();  // sum c_i J_i J_i^T
    double csum = 0;
    double cost = 0;
    for (int i = 0; i < n_; ++i) {
      const VecD d = p - a_.row(i).transpose();
      const double r = std::sqrt(d.squaredNorm() + dz2_(i));
      const double wi = w_(i) * inv_var_(i);
      const double e = range_(i) - r;
      cost += wi * e * e;
      if (r > 0) {  // zero Jacobian row with the tag exactly on the anchor
        const double inv_r = 1.0 / r;
        const VecD J = d * inv_r;
        const double ci = wi * e * inv_r;
        g.noalias() += (wi * e) * J;
        for (int a = 0; a < Dim; ++a)
          for (int b = a; b < Dim; ++b) {
            const double jj = J(a) * J(b);
            H(a, b) += wi * jj;
            K(a, b) += ci * jj;
          }
        csum += ci;
      }
    }
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < a; ++b) {
        H(a, b) = H(b, a);
        K(a, b) = K(b, a);
      }
    if (newton) {
      *newton = H + K;
      newton->diagonal().array() -= csum;
    }
    return cost;
  }

  double cost_at(const VecD& p) const {
    double cost = 0;
    for (int i = 0; i < n_; ++i) {
      const double e = range_(i) - predict(i, p);
      cost += w_(i) * e * e * inv_var_(i);
    }
    return cost;
  }

 private:
  bool is_ref(int i) const { return ref_(i) > 0; }

  /// Mean squared range of the reference set R: the measurements coincident with the first
  /// measurement's anchor (eq. (3.3)'s reference, averaged over its repeats).
  double ref_mean_q() const {
    double sum = 0;
    for (int i = 0; i < n_; ++i)
      if (is_ref(i)) sum += q(i);
    return sum / m_r_;
  }

  bool coincident(int i, int j) const {
    return (a_.row(i) - a_.row(j)).cwiseAbs().maxCoeff() <= kCoincidentAnchor_m;
  }

  /// q_i: squared planar range used by the linear solve.
  double q(int i) const { return range_(i) * range_(i) - dz2_(i); }

  /// var(q_i) at the measured range (p == nullptr) or at the prediction from p.
  double var_q(int i, const VecD* p) const {
    const double rb2 = p ? (*p - a_.row(i).transpose()).squaredNorm() + dz2_(i)
                         : range_(i) * range_(i);
    return detail::var_sq_range(rb2, sigma_(i));
  }

  Solution fail(SolveStatus s) const {
    Solution out;
    out.p = centroid_;
    out.status = s;
    return out;
  }

  /// Linear / weighted linear solve (file doc, "Linear reference" and "WLS covariance").
  Solution linear_impl(bool weighted, bool with_cov = true) const {
    if (n_ < Dim + 1 || distinct_ < Dim + 1) return fail(SolveStatus::kTooFewMeasurements);
    const VecD ar = a_.row(0).transpose();
    const double qbar = ref_mean_q();
    // Plain normal matrix M = A^T A and rhs A^T c, rows A_i = 2 (a_i - a_r)^T.
    MatD M = MatD::Zero();
    VecD rhs = VecD::Zero();
    for (int i = 0; i < n_; ++i) {
      if (is_ref(i)) continue;
      const VecD b = a_.row(i).transpose() - ar;
      const VecD Ai = 2.0 * b;
      const double ci = b.squaredNorm() - q(i) + qbar;
      M.noalias() += Ai * Ai.transpose();
      rhs.noalias() += ci * Ai;
    }
    MatD Minv;
    if (detail::rcond_inverse(M, Minv) < rcond_min_) return fail(SolveStatus::kDegenerateGeometry);
    Solution out;
    out.status = SolveStatus::kOk;
    VecD x = Minv * rhs;  // p - a_r
    MatD cov = MatD::Zero();
    if (weighted) {
      // Two passes: N at the measured ranges, then at the first estimate (file doc).
      for (int pass = 0; pass < 2; ++pass) {
        const VecD p_est = x + ar;
        const VecD* at = pass == 0 ? nullptr : &p_est;
        double v = 0;
        for (int i = 0; i < n_; ++i)
          if (is_ref(i)) v += var_q(i, at);
        v /= double(m_r_) * m_r_;
        // A^T N^-1 A and A^T N^-1 c with N = D + v 1 1^T (Sherman-Morrison).
        MatD AtDA = MatD::Zero();
        VecD AtDc = VecD::Zero();
        VecD s = VecD::Zero();
        double sc = 0, sd = 0;
        for (int i = 0; i < n_; ++i) {
          if (is_ref(i)) continue;
          const VecD b = a_.row(i).transpose() - ar;
          const VecD Ai = 2.0 * b;
          const double ci = b.squaredNorm() - q(i) + qbar;
          const double di = 1.0 / var_q(i, at);
          AtDA.noalias() += (di * Ai) * Ai.transpose();
          AtDc.noalias() += (di * ci) * Ai;
          s.noalias() += di * Ai;
          sc += di * ci;
          sd += di;
        }
        const double gamma = v / (1.0 + v * sd);
        const MatD F = AtDA - gamma * s * s.transpose();
        const VecD fc = AtDc - gamma * sc * s;
        MatD Finv;
        if (detail::rcond_inverse(F, Finv) < rcond_min_)
          return fail(SolveStatus::kDegenerateGeometry);
        x = Finv * fc;
        cov = Finv;
      }
    } else if (with_cov) {
      // First-order propagation: cov = M^-1 A^T N A M^-1, N at the estimate.
      const VecD p_est = x + ar;
      double v = 0;
      for (int i = 0; i < n_; ++i)
        if (is_ref(i)) v += var_q(i, &p_est);
      v /= double(m_r_) * m_r_;
      MatD AtNA = MatD::Zero();
      VecD t = VecD::Zero();
      for (int i = 0; i < n_; ++i) {
        if (is_ref(i)) continue;
        const VecD Ai = 2.0 * (a_.row(i).transpose() - ar);
        AtNA.noalias() += (var_q(i, &p_est) * Ai) * Ai.transpose();
        t += Ai;
      }
      AtNA.noalias() += (v * t) * t.transpose();
      cov = Minv * AtNA * Minv;
    }
    out.p = x + ar;
    out.cov = 0.5 * (cov + cov.transpose());
    out.cost = cost_at(out.p);
    if (!detail::all_finite(out.p) || !detail::all_finite(out.cov)) return fail(SolveStatus::kDegenerateGeometry);
    return out;
  }

  /// Start for a linear-degenerate layout: linear LS inside the anchors' best-fit line / plane,
  /// lifted off it (file doc, "Degeneracy").
  bool lifted_start(VecD& p_out) const {
    constexpr int K = Dim - 1;
    MatD S = MatD::Zero();
    for (int i = 0; i < n_; ++i) {
      const VecD d = a_.row(i).transpose() - centroid_;
      S.noalias() += d * d.transpose();
    }
    // Closed form for 2x2 / 3x3 (no allocation; the iterative path trips GCC 12's
    // -Wmaybe-uninitialized inside Eigen for 2x2). Accurate enough for a start point.
    Eigen::SelfAdjointEigenSolver<MatD> es;
    es.computeDirect(S);
    if (es.info() != Eigen::Success) return false;
    const VecD ev = es.eigenvalues();  // ascending
    if (!(ev(1) > rcond_min_ * ev(Dim - 1))) return false;  // no line/plane (collinear in 3-D)
    VecD normal = es.eigenvectors().col(0);
    const Eigen::Matrix<double, Dim, K> B = es.eigenvectors().template rightCols<K>();
    using VecK = Eigen::Matrix<double, K, 1>;
    using MatK = Eigen::Matrix<double, K, K>;
    const VecK u0 = B.transpose() * (a_.row(0).transpose() - centroid_);
    const double qbar = ref_mean_q();
    MatK M = MatK::Zero();
    VecK rhs = VecK::Zero();
    for (int i = 0; i < n_; ++i) {
      if (is_ref(i)) continue;
      const VecK b = B.transpose() * (a_.row(i).transpose() - centroid_) - u0;
      M.noalias() += (2.0 * b) * (2.0 * b).transpose();
      rhs.noalias() += (b.squaredNorm() - q(i) + qbar) * (2.0 * b);
    }
    MatK Minv;
    if (detail::rcond_inverse(M, Minv) < rcond_min_) return false;
    const VecK u = u0 + Minv * rhs;
    double h2 = 0;
    for (int i = 0; i < n_; ++i) {
      const VecK ui = B.transpose() * (a_.row(i).transpose() - centroid_);
      h2 += q(i) - (u - ui).squaredNorm();
    }
    h2 = h2 > 0 ? h2 / n_ : 0.0;
    // Side: towards the site origin; +last axis when the origin lies on the line/plane.
    const double side = -normal.dot(centroid_);
    if (std::abs(side) > kCoincidentAnchor_m) {
      if (side < 0) normal = -normal;
    } else if (normal(Dim - 1) < 0) {
      normal = -normal;
    }
    p_out = centroid_ + B * u + std::sqrt(h2) * normal;
    return detail::all_finite(p_out);
  }

  bool too_far(const VecD& p) const { return !((p - centroid_).norm() <= max_distance_); }

  /// Fills cov and cost at the final point; degenerate when J^T W J is rank deficient.
  void finish(Solution& out) const {
    MatD H;
    VecD g;
    out.cost = accumulate(out.p, H, g);
    finish_with(out, H);
  }

  /// As finish(), with J^T W J already evaluated at (or within the step tolerance of) out.p.
  void finish_with(Solution& out, const MatD& H) const {
    MatD Hinv;
    if (detail::rcond_inverse(H, Hinv) < rcond_min_) {
      out.status = SolveStatus::kDegenerateGeometry;
      out.cov.setZero();
      return;
    }
    out.cov = 0.5 * (Hinv + Hinv.transpose());
  }

  Solution iterate(const Vec3* initial, bool lm) const {
    if (n_ < Dim + 1 || distinct_ < Dim + 1) return fail(SolveStatus::kTooFewMeasurements);
    VecD p;
    if (initial) {
      if (!detail::all_finite(*initial)) return fail(SolveStatus::kInvalidInput);
      p = from_world(*initial);
    } else if (!start_point(p)) {
      return fail(SolveStatus::kDegenerateGeometry);
    }
    const VecD p0 = p;
    Solution out;
    out.p = p;
    if (too_far(p)) {
      out = fail(SolveStatus::kDiverged);
      return out;
    }
    MatD H, Hinv, Hn;
    VecD g;
    double cost = accumulate(p, H, g, lm ? nullptr : &Hn);
    double lambda = lm_lambda0_;
    double prev_newton_step = 0;  // length of the last accepted Newton step (0: none)
    out.status = SolveStatus::kMaxIterations;
    for (int it = 1; it <= max_iterations_; ++it) {
      out.iterations = it;
      // Gauss-Newton takes the exact (Newton) Hessian whenever it is positive definite: plain
      // GN converges only linearly where the residual curvature is comparable to J^T W J (the
      // weak vertical direction of a flat anchor array), Newton quadratically; both stop at
      // the same minimum of eq. (3.5). Where it is not positive definite the GN step is used.
      const bool newton = !lm && detail::spd_inverse_guarded(Hn, rcond_min_, Hinv);
      MatD Hd = H;
      if (lm) Hd.diagonal() *= (1.0 + lambda);
      if (!newton && !detail::spd_inverse_guarded(Hd, rcond_min_, Hinv)) {
        out.p = p;
        out.status = SolveStatus::kDegenerateGeometry;
        break;
      }
      VecD step = Hinv * g;
      VecD p_new = p + step;
      bool small = step.norm() < step_tol_;
      if (newton && !small && prev_newton_step > 0) {
        // Quadratic phase: two Newton steps s_prev > s give the contraction constant
        // C = s / s_prev^2, so the next step would be about C s^2. When that is below the
        // tolerance the new iterate is converged, and H and the cost at its start (closer than
        // s, itself tiny) stand for it: no further evaluation is needed.
        const double s_now = step.norm();
        if (detail::all_finite(p_new) && s_now < kQuadraticPhaseRatio * prev_newton_step &&
            s_now * s_now * s_now < step_tol_ * prev_newton_step * prev_newton_step) {
          p = p_new;
          out.p = p;
          out.status = SolveStatus::kOk;
          break;
        }
      }
      if (newton && !small) {
        // Safeguard: a Newton step that raises the cost (far from the minimum, where the
        // residual curvature misleads) is replaced by the Gauss-Newton step from the same point.
        MatD H2, Hn2;
        VecD g2;
        const bool finite = detail::all_finite(p_new) && !too_far(p_new);
        const double cost_new = finite ? accumulate(p_new, H2, g2, &Hn2) : 0.0;
        if (finite && cost_new <= cost) {
          prev_newton_step = step.norm();
          p = p_new;
          H = H2;
          g = g2;
          Hn = Hn2;
          cost = cost_new;
          out.p = p;
          continue;
        }
        prev_newton_step = 0;
        if (!detail::spd_inverse_guarded(H, rcond_min_, Hinv)) {
          out.p = p;
          out.status = SolveStatus::kDegenerateGeometry;
          break;
        }
        step = Hinv * g;
        p_new = p + step;
        small = step.norm() < step_tol_;
      }
      if (!detail::all_finite(p_new) || too_far(p_new)) {
        out.p = p0;
        out.status = SolveStatus::kDiverged;
        break;
      }
      if (lm) {
        const double cost_new = cost_at(p_new);
        if (cost_new <= cost) {
          p = p_new;
          lambda = std::max(lambda / kLmLambdaFactor, kLmLambdaMin);
          cost = accumulate(p, H, g);
        } else {
          // A damped step can be short because the damping is large: converged only when the
          // undamped step from p is short too; with the damping at its cap and no step that
          // lowers the cost, the iterate is stalled (not a minimum: the gradient says so).
          if (small) {
            MatD H0inv;
            const bool flat = detail::spd_inverse_guarded(H, rcond_min_, H0inv) &&
                              (H0inv * g).norm() < step_tol_;
            if (!flat && lambda >= kLmLambdaMax) {
              out.p = p;
              out.status = SolveStatus::kStalled;
              break;
            }
            if (!flat) small = false;
          }
          lambda = std::min(lambda * kLmLambdaFactor, kLmLambdaMax);
        }
      } else {
        p = p_new;
        if (!small) cost = accumulate(p, H, g, &Hn);
      }
      out.p = p;
      if (small) {
        out.status = SolveStatus::kOk;
        break;
      }
    }
    if (out.status == SolveStatus::kDiverged) {
      out.cov.setZero();
      out.cost = cost_at(out.p);
      return out;
    }
    if (out.status == SolveStatus::kDegenerateGeometry || out.status == SolveStatus::kStalled) {
      out.cov.setZero();
      out.cost = cost_at(out.p);
      return out;
    }
    if (out.status == SolveStatus::kOk && !lm) {
      // The last step was shorter than the tolerance (or predicted the next one to be): H and
      // the cost at its start stand for the solution (they differ by O(step / range) relative).
      out.cost = cost;
      finish_with(out, H);
    } else {
      finish(out);
    }
    return out;
  }

  AnchorMat a_;
  VecN range_, sigma_, inv_var_, dz2_, w_, ref_;  // inv_var_ = 1 / sigma^2
  int m_r_ = 0;
  VecD centroid_ = VecD::Zero();
  int n_ = 0, distinct_ = 0;
  int max_iterations_ = 20;
  double step_tol_ = 1e-9, lm_lambda0_ = 1e-3, max_distance_ = 1e6, rcond_min_ = 1e-10;
  bool has_height_ = false;
  double height_ = 0;
};

}  // namespace uwb::solve
