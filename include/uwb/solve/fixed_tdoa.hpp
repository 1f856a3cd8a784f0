/// @file fixed_tdoa.hpp
/// Allocation-free TDoA solve for the DTDoA case (thesis 2.5, eq. (2.46) as distances): every
/// difference is taken against one shared reference anchor r (the master),
///     delta_k = d(p, a_k) - d(p, a_r) + e_k - e_r,   k = 1..m, the a_k distinct anchors,
/// with independent per-anchor time-of-arrival noise e_i ~ N(0, s_i^2), so
///     C_delta = s_r^2 1 1^T + diag(s_k^2)
/// (TdoaProblem's noise model restricted to reference-shared pairs). C_delta^-1 is applied by
/// Sherman-Morrison, C^-1 = D^-1 - c (D^-1 1)(D^-1 1)^T with D = diag(s_k^2) and
/// c = 1 / (1 / s_r^2 + sum_k 1 / s_k^2), so no m x m matrix is ever formed or factorised.
///
/// `FixedTdoa<Dim, MaxPairs>` is this storage of the one TDoA algorithm, detail::TdoaCore
/// (detail/tdoa_core.hpp), on Eigen fixed-capacity arrays (like FixedMultilateration); the dense
/// storage of tdoa.cpp (any pair graph, any covariance) runs the same code:
///  - closed form: Chan & Ho (1994) on q = p - a_r, 2 b_k^T q + 2 delta_k rho_r = |b_k|^2 -
///    delta_k^2 (b_k = a_k - a_r) weighted by (B C_delta B)^-1, B = diag(rho_k); candidates
///    Chan's step 1, step 2 and the two roots of the spherical-intersection quadratic, each pass
///    keeping the one with the smallest whitened TDoA cost (detail::chan_pass); pass 1 with
///    B = I, pass 2 with B at the best estimate (solve_tdoa_linear uses both, solve_tdoa's start
///    only the first);
///  - refinement: Levenberg-Marquardt with Marquardt's diagonal scaling on the whitened
///    differences, taking the exact (Newton) Hessian J^T C^-1 J - sum_i c_i (I - u_i u_i^T) /
///    rho_i whenever it is positive definite, the chord stop and the stationary-point exit
///    (kOk or kStalled) of TdoaCore::gn_impl; cov = (J^T C^-1 J)^-1 at the estimate;
///  - what this storage gives: one pass over the anchors per model evaluation, two anchors at
///    a time, nothing allocated; and a solve can leave its solution's linear model
///    (FixedTdoaLinearization) for the next solve of the same anchors, solve(lin), whose first
///    step is the Gauss-Newton step that model predicts (a DTDoA tag's next cycle).
/// solve_tdoa / solve_tdoa_linear route every problem that fits (fits()) through it, via
/// solve_tdoa_fixed() below; FixedTdoa itself returns a FixedSolution and allocates nothing.
///
/// Unknowns. Dim == 3 solves x, y, z; Dim == 2 solves x, y, planar (anchor z taken as 0) or with
/// Options::known_height_m = h the 3-D distances with z fixed at h (problem.hpp).
///
/// Input rules (load()). Options that fail validate(), a non-finite anchor / difference /
/// sigma, sigma <= 0, a pair set that is not reference-shared with distinct other anchors, or
/// more than MaxPairs pairs -> kInvalidInput; fewer differences than Dim ->
/// kTooFewMeasurements. opts.dim != Dim is a programmer error (UWB_CHECK).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <utility>

#include "uwb/core/check.hpp"
#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"
#include "uwb/solve/fixed_multilateration.hpp"
#include "uwb/solve/detail/tdoa_core.hpp"
#include "uwb/solve/problem.hpp"

namespace uwb::solve {

/// Differences held on the stack by the routed solve_tdoa (above it, the general path).
inline constexpr int kFixedTdoaCapacity = 16;

/// One DTDoA difference against the shared reference: ddiff_m = d(p, anchor) - d(p, reference).
struct FixedTdoaObs {
  Vec3 anchor = Vec3::Zero();
  double ddiff_m = 0;
  double sigma_m = 1.0;  ///< this anchor's time-of-arrival sigma [m]; must be > 0
};

/// A converged FixedTdoa solve's linear model at its solution p, for the next solve of a problem
/// with the same anchors (FixedTdoa::solve(const FixedTdoaLinearization&, ...)): per difference
/// the value the model predicts at p, h_k = d(p, a_k) - d(p, a_ref), and its gradient, the
/// Jacobian row j_k = u_k - u_ref (unit vectors from the anchors to p), and the inverse normal
/// matrix cov = (J^T C^-1 J)^-1 of the solve (its covariance). For new differences delta the
/// Gauss-Newton step from p is then cov J^T C^-1 (delta - h), without evaluating the model at p
/// (FixedTdoa::predict); for noise-free differences, cov J^T C^-1 is the solution's sensitivity
/// dp / d delta. Differences are as loaded, d(p, a_k) - d(p, reference), one row each in load
/// order; anchors in the measurement frame. Plain data: a DTDoA tag keeps the one of its last
/// fix, and a solve reads and writes only the rows in use (one row is 56 bytes).
template <int MaxPairs = kFixedTdoaCapacity>
struct FixedTdoaLinearization {
  /// One difference: its anchor, the difference predicted at p, and its Jacobian row there.
  struct Row {
    double ax = 0, ay = 0, az = 0;  ///< the anchor
    double h = 0;                   ///< the difference predicted at p
    double j[3] = {0, 0, 0};        ///< d h / d p (x, y and, in 3-D, z)
  };
  bool valid = false;          ///< taken from a solve that converged (status kOk)
  int dim = 0, m = 0;          ///< that solve's Dim and number of differences (rows in use)
  Vec3 p_world = Vec3::Zero(); ///< its solution (site frame; in 2-D z is the known height, or 0)
  Vec3 ref = Vec3::Zero();     ///< its reference anchor
  double z_fixed = 0;          ///< its known height (2-D) ...
  bool planar = false;         ///< ... or planar mode
  Mat3 cov = Mat3::Zero();     ///< its covariance (the top-left dim x dim block)
  Row rows[MaxPairs];

  /// Copies `o` with only its rows in use (the others are never read): what a tag does to keep
  /// the model of a fix it accepts.
  void assign(const FixedTdoaLinearization& o) {
    valid = o.valid;
    dim = o.dim;
    m = o.m;
    p_world = o.p_world;
    ref = o.ref;
    z_fixed = o.z_fixed;
    planar = o.planar;
    cov = o.cov;
    for (int k = 0; k < o.m; ++k) rows[k] = o.rows[k];
  }
};


template <int Dim, int MaxPairs = kFixedTdoaCapacity>
class FixedTdoa : public detail::TdoaCore<FixedTdoa<Dim, MaxPairs>, Dim> {
  static_assert(MaxPairs > 0, "MaxPairs must be a fixed capacity");
  using Base = detail::TdoaCore<FixedTdoa<Dim, MaxPairs>, Dim>;
  friend Base;  // the algorithm calls evaluate_point() and hessian() of this storage

 public:
  using typename Base::VecD;
  using typename Base::MatD;
  using typename Base::Solution;
  using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxPairs, 1>;
  using Base::size;
  using Base::to_world;
  using Linearization = FixedTdoaLinearization<MaxPairs>;

  /// True when the problem has the reference-shared form this class solves: no explicit
  /// covariance, 2..MaxPairs pairs with valid indices, one anchor common to every pair and the
  /// other anchors all distinct.
  static bool fits(const TdoaProblem& pb) {
    const int m = static_cast<int>(pb.pairs.size());
    if (pb.covariance || m < 2 || (MaxPairs != Eigen::Dynamic && m > MaxPairs)) return false;
    return reference_of(pb) >= 0;
  }

  /// The shared reference anchor of a fitting pair set, else -1.
  static int reference_of(const TdoaProblem& pb) {
    const auto& P = pb.pairs;
    const int na = static_cast<int>(pb.anchors.size());
    if (P.size() < 2) return -1;
    const int r = (P[0].a == P[1].a || P[0].a == P[1].b) ? P[0].a
                  : (P[0].b == P[1].a || P[0].b == P[1].b) ? P[0].b
                                                           : -1;
    if (r < 0 || r >= na) return -1;
    for (std::size_t k = 0; k < P.size(); ++k) {
      const auto& p = P[k];
      if (p.a != r && p.b != r) return -1;
      const int o = p.a == r ? p.b : p.a;
      if (o == r || o < 0 || o >= na) return -1;
      for (std::size_t j = 0; j < k; ++j)
        if ((P[j].a == r ? P[j].b : P[j].a) == o) return -1;
    }
    return r;
  }

  /// Loads a TdoaProblem of the reference-shared form (checks in the order of the general path,
  /// so the statuses agree). The centroid (fallback point, kDiverged test) is over all anchors.
  SolveStatus load(const TdoaProblem& pb, const Options& opts) {
    m_ = 0;
    if (const SolveStatus s = load_options(opts); s != SolveStatus::kOk) return s;
    const int na = static_cast<int>(pb.anchors.size());
    for (const Vec3& a : pb.anchors)
      if (!detail::all_finite(a)) return SolveStatus::kInvalidInput;
    if (!pb.anchor_sigma_m.empty() && static_cast<int>(pb.anchor_sigma_m.size()) != na)
      return SolveStatus::kInvalidInput;
    for (double s : pb.anchor_sigma_m)
      if (!(s > 0) || !std::isfinite(s)) return SolveStatus::kInvalidInput;
    for (const auto& p : pb.pairs)
      if (!std::isfinite(p.ddiff_m)) return SolveStatus::kInvalidInput;
    if (!fits(pb)) return SolveStatus::kInvalidInput;
    const int m = static_cast<int>(pb.pairs.size());
    if (m < Dim) return SolveStatus::kTooFewMeasurements;
    const int r = reference_of(pb);
    const auto sigma = [&](int i) { return pb.anchor_sigma_m.empty() ? 1.0 : pb.anchor_sigma_m[i]; };
    ref_ = frame(pb.anchors[r]);
    const double sr = sigma(r);
    s2ref_ = sr * sr;
    Vec3 c = Vec3::Zero();
    for (const Vec3& a : pb.anchors) c += frame(a);
    for (int k = 0; k < m; ++k) {
      const auto& p = pb.pairs[k];
      const bool forward = p.a == r;  // d = d(p, b) - d(p, r)
      const int o = forward ? p.b : p.a;
      set_anchor(k, frame(pb.anchors[o]));
      sign_[k] = forward ? 1.0 : -1.0;
      hd_[k] = forward ? p.ddiff_m : -p.ddiff_m;
      const double s = sigma(o);
      hw_[k] = 1.0 / (s * s);
    }
    return finish_load(m, c / na);
  }

  /// Loads DTDoA differences against `reference` directly (the pipeline's entry: no
  /// TdoaProblem built). The centroid is over the reference and the obs anchors.
  SolveStatus load(const Vec3& reference, double reference_sigma_m, std::span<const FixedTdoaObs> obs,
                   const Options& opts) {
    m_ = 0;
    if (const SolveStatus s = set_options(opts); s != SolveStatus::kOk) return s;
    return load(reference, reference_sigma_m, obs);
  }

  /// Takes `opts` for the loads that follow without options (a pipeline solving many problems
  /// alike validates them once; options equal to those held are not validated again).
  /// kInvalidInput when they fail validate().
  SolveStatus set_options(const Options& opts) {
    if (options_loaded_ && opts == options_) return SolveStatus::kOk;
    return load_options(opts);
  }

  /// load() with the options last taken, by set_options or a load with options (kInvalidInput
  /// if none, or if the last ones failed validate()).
  SolveStatus load(const Vec3& reference, double reference_sigma_m, std::span<const FixedTdoaObs> obs) {
    m_ = 0;
    if (!options_loaded_) return SolveStatus::kInvalidInput;
    const auto m = static_cast<int>(obs.size());
    if (!detail::all_finite(reference) || !(reference_sigma_m > 0) || !std::isfinite(reference_sigma_m))
      return SolveStatus::kInvalidInput;
    for (const FixedTdoaObs& o : obs)
      if (!detail::all_finite(o.anchor) || !std::isfinite(o.ddiff_m) || !(o.sigma_m > 0) ||
          !std::isfinite(o.sigma_m))
        return SolveStatus::kInvalidInput;
    if (MaxPairs != Eigen::Dynamic && m > MaxPairs) return SolveStatus::kInvalidInput;
    if (m < Dim) return SolveStatus::kTooFewMeasurements;
    ref_ = frame(reference);
    s2ref_ = reference_sigma_m * reference_sigma_m;
    Vec3 c = ref_;
    for (int k = 0; k < m; ++k) {
      const FixedTdoaObs& o = obs[static_cast<std::size_t>(k)];
      const Vec3 a = frame(o.anchor);
      set_anchor(k, a);
      c += a;
      sign_[k] = 1.0;
      hd_[k] = o.ddiff_m;
      hw_[k] = 1.0 / (o.sigma_m * o.sigma_m);
    }
    return finish_load(m, c / (m + 1));
  }

  /// Residual (measured - predicted) of difference k at x, in the sign it was loaded with.
  double residual(int k, const VecD& x) const {
    const Vec3 p = to_world(x);
    return sign_[k] * (hd_[k] - ((p - anchor(k)).norm() - (p - ref_).norm()));
  }

  /// The closed form only (solve_tdoa_linear): iterations == 0.
  Solution linear() const {
    VecD x = centroid_.template head<Dim>();
    const SolveStatus st = linear_impl(detail::kTdoaLinearPasses, x);
    return finish(x, st);
  }

  /// Refinement from `initial` (site frame) or the closed form (solve_tdoa). With `lin`, the
  /// solution's linear model is written there (valid when the solve converged with kOk) for the
  /// next solve of the same anchors, solve(lin) below.
  Solution solve(const Vec3* initial = nullptr, Linearization* lin = nullptr) const {
    if (lin) lin->valid = false;
    VecD x = centroid_.template head<Dim>();
    if (m_ < Dim) {
      Solution out;
      out.status = SolveStatus::kInvalidInput;
      return out;
    }
    if (initial) {
      if (!detail::all_finite(*initial)) {
        Solution out;
        out.p = x;
        out.status = SolveStatus::kInvalidInput;
        return out;
      }
      x = initial->template head<Dim>();
    } else {
      linear_impl(1, x);  // a degenerate closed form leaves the centroid as the start
    }
    if ((to_world(x) - centroid_).norm() > max_distance_) return finish(centroid_.template head<Dim>(), SolveStatus::kDiverged);
    Point pts[2];
    evaluate_point(x, pts[0]);
    return refine(x, pts, 0, lin);
  }

  /// Where solve(from) takes its first step, for the loaded differences (site frame): from.p_world
  /// plus the Gauss-Newton step there, from.cov J^T C^-1 (delta - h) with this problem's
  /// weights; from.p_world itself when `from` does not apply (not valid, or other anchors, reference
  /// or height). With noise-free differences near those of `from`, predict() - from.p_world is the
  /// solution's first-order change.
  Vec3 predict(const Linearization& from) const {
    if (!from.valid || m_ < Dim || !same_anchors(from)) return from.p_world;
    double cost0 = 0;
    return to_world(from.p_world.template head<Dim>() + predicted_step(from, cost0));
  }

  /// The next solve after one that left `from` (a DTDoA tag's next cycle: the same anchors, the
  /// differences changed): solve(&from.p_world), except that its first step is the Gauss-Newton step
  /// of predict(), taken without evaluating the model at from.p_world (from.cov stands in for the
  /// normal matrix there). The step is kept, as Levenberg-Marquardt keeps a step, when it does
  /// not raise the whitened cost (known at p from the residuals delta - h there); else the solve
  /// goes on from p as solve(&from.p_world) does, one model evaluation later. The step counts as an
  /// iteration. When `from` is not valid, or was taken on other anchors, reference or height
  /// (or Options::max_iterations is 1): solve(&from.p_world), or the closed-form start when it is not
  /// valid. `lin` as in solve().
  Solution solve(const Linearization& from, Linearization* lin = nullptr) const {
    if (!from.valid) return solve(nullptr, lin);
    if (m_ < Dim || max_iterations_ < 2 || !same_anchors(from)) return solve(&from.p_world, lin);
    if (lin) lin->valid = false;
    VecD x = from.p_world.template head<Dim>();
    if ((to_world(x) - centroid_).norm() > max_distance_) return finish(centroid_.template head<Dim>(), SolveStatus::kDiverged);
    double cost0 = 0;
    const VecD dx = predicted_step(from, cost0);
    Point pts[2];
    const VecD x1 = x + dx;
    if (detail::all_finite(x1) && (to_world(x1) - centroid_).squaredNorm() <= max_distance_ * max_distance_) {
      evaluate_point(x1, pts[0]);
      // Kept as gn_impl keeps a step: no higher cost, or a change within the cost's rounding.
      if (pts[0].cost <= cost0 + detail::kTdoaCostRounding * (cost0 + m_)) return refine(x1, pts, 1, lin);
    }
    evaluate_point(x, pts[0]);
    return refine(x, pts, 1, lin);
  }

 private:
  using Base::m_, Base::centroid_, Base::max_iterations_, Base::step_tol_, Base::max_distance_,
      Base::rcond_min_, Base::planar_, Base::z_fixed_;
  using Base::frame, Base::finish, Base::cost_at;
  using VecD1 = Eigen::Matrix<double, Dim + 1, 1>;
  using MatD1 = Eigen::Matrix<double, Dim + 1, Dim + 1>;

  struct Point;

  /// The Gauss-Newton step at from.p_world (same anchors) for the loaded differences, from.cov
  /// J^T C^-1 r with r = delta - h, J^T C^-1 r = sum_k w_k r_k j_k - c (sum_k w_k j_k)
  /// (sum_k w_k r_k) by Sherman-Morrison; and the whitened cost at from.p_world in `cost0`.
  VecD predicted_step(const Linearization& from, double& cost0) const {
    double s = 0, wr = 0;
    VecD wjr = VecD::Zero(), wj = VecD::Zero();
    for (int k = 0; k < m_; ++k) {
      const auto& row = from.rows[k];
      const double r = hd_[k] - row.h;
      const double w = hw_[k] * r;
      s += w * r;
      wr += w;
      for (int i = 0; i < Dim; ++i) {
        wjr(i) += w * row.j[i];
        wj(i) += hw_[k] * row.j[i];
      }
    }
    cost0 = s - c_ * wr * wr;
    const VecD g = wjr - (c_ * wr) * wj;
    return from.cov.template topLeftCorner<Dim, Dim>() * g;
  }

  /// gn_impl from x (pts[0] of two evaluated there, `iterations` steps taken so far), the solution, and
  /// with `lin` its linear model.
  Solution refine(VecD x, Point* pts, int iterations, Linearization* lin) const {
    const Point* last = nullptr;
    Solution out = Base::refine(x, pts, iterations, &last);
    if (lin && last && out.status == SolveStatus::kOk) linearize(out, *last, *lin);
    return out;
  }

  /// `from` was taken on this problem's anchors, reference and height (exactly: the anchors of a
  /// site are copied, never recomputed).
  bool same_anchors(const Linearization& from) const {
    if (from.dim != Dim || from.m != m_ || from.ref != ref_ || from.z_fixed != z_fixed_ || from.planar != planar_)
      return false;
    bool same = true;
    for (int k = 0; k < m_; ++k) {
      const auto& row = from.rows[k];
      same &= row.ax == hx_[k] && row.ay == hy_[k] && row.az == hz_[k];
    }
    return same;
  }

  /// The linear model at the solution `out` from the point its covariance was taken at (within
  /// the step tolerance of it): h_k = rho_k - rho_ref and j_k = u_k - u_ref there.
  void linearize(const Solution& out, const Point& pt, Linearization& lin) const {
    const double* u[3] = {pt.ux, pt.uy, pt.uz};
    for (int k = 0; k < m_; ++k) {
      auto& row = lin.rows[k];
      for (int i = 0; i < Dim; ++i) row.j[i] = u[i][k] - pt.ur(i);
      row.h = pt.rho[k] - pt.rho_ref;
      row.ax = hx_[k];
      row.ay = hy_[k];
      row.az = hz_[k];
    }
    lin.dim = Dim;
    lin.m = m_;
    lin.p_world = to_world(out.p);
    lin.ref = ref_;
    lin.z_fixed = z_fixed_;
    lin.planar = planar_;
    lin.cov.template topLeftCorner<Dim, Dim>() = out.cov;
    lin.valid = true;
  }

  /// Takes valid options into the members below (and options_); kInvalidInput otherwise.
  SolveStatus load_options(const Options& opts) {
    options_loaded_ = false;
    if (const SolveStatus s = this->take_options(opts); s != SolveStatus::kOk) return s;
    options_ = opts;
    options_loaded_ = true;
    return SolveStatus::kOk;
  }

  /// Anchor k of the loaded problem (measurement frame).
  Vec3 anchor(int k) const { return Vec3(hx_[k], hy_[k], hz_[k]); }
  void set_anchor(int k, const Vec3& a) {
    hx_[k] = a.x();
    hy_[k] = a.y();
    hz_[k] = a.z();
  }

  SolveStatus finish_load(int m, const Vec3& centroid) {
    centroid_ = centroid;
    if (Dim == 2) centroid_.z() = z_fixed_;
    mp_ = (m + 1) & ~1;
    if (mp_ > m) {  // the pad: weightless, far from any tag
      hx_[m] = hy_[m] = hz_[m] = 1e6;
      hd_[m] = hw_[m] = 0;
    }
    wsum_ = 0;
    for (int k = 0; k < m; ++k) wsum_ += hw_[k];
    c_ = 1.0 / (1.0 / s2ref_ + wsum_);
    m_ = m;
    return SolveStatus::kOk;
  }

  /// The closed form (file comment; linear_impl of tdoa.cpp). On kOk, x holds the estimate.
  SolveStatus linear_impl(int passes, VecD& x) const {
    // C_delta^-1 = Nd must be usable: exact 1-norm rcond from the structure.
    {
      double ncol = 0, ccol = 0;
      for (int k = 0; k < m_; ++k) {
        const double w = hw_[k];
        ncol = std::max(ncol, w - c_ * w * w + c_ * w * (wsum_ - w));
        ccol = std::max(ccol, m_ * s2ref_ + 1.0 / w);
      }
      if (!(1.0 / (ncol * ccol) >= rcond_min_)) return SolveStatus::kDegenerateGeometry;
    }
    const double cz = Dim == 2 ? z_fixed_ - ref_.z() : 0.0;
    // Rows of G = [Gq g] and h.
    Eigen::Matrix<double, Eigen::Dynamic, Dim + 1, Eigen::RowMajor, MaxPairs, Dim + 1> G(m_, Dim + 1);
    VecN h(m_), bscale(m_);
    for (int k = 0; k < m_; ++k) {
      const Vec3 b = anchor(k) - ref_;
      G.row(k).template head<Dim>() = 2.0 * b.template head<Dim>().transpose();
      G(k, Dim) = 2.0 * hd_[k];
      h(k) = b.squaredNorm() - hd_[k] * hd_[k] - (Dim == 2 ? 2.0 * b.z() * cz : 0.0);
      bscale(k) = 1.0;
    }
    const VecD aref = ref_.template head<Dim>();
    double best_cost = std::numeric_limits<double>::infinity();
    VecD best = x;
    const auto consider = [&](const VecD& q) {
      const VecD xc = q + aref;
      if (!detail::all_finite(xc)) return;
      const double c = cost_at(xc);
      if (c < best_cost) {
        best_cost = c;
        best = xc;
      }
    };
    for (int pass = 0; pass < passes; ++pass) {
      // W1 = (B C_delta B)^-1 = diag(u) - c v v^T, u = winv / b^2, v = winv / b.
      MatD1 N1 = MatD1::Zero();
      VecD1 Gv = VecD1::Zero(), Gh = VecD1::Zero();
      double vh = 0;
      for (int k = 0; k < m_; ++k) {
        const double v = hw_[k] / bscale(k), u = v / bscale(k);
        const VecD1 gk = G.row(k).transpose();
        N1.noalias() += (u * gk) * gk.transpose();
        Gh += (u * h(k)) * gk;
        Gv += v * gk;
        vh += v * h(k);
      }
      N1.noalias() -= (c_ * Gv) * Gv.transpose();
      Gh -= (c_ * vh) * Gv;  // G^T W1 h
      if (!detail::chan_pass<Dim>(N1, Gh, cz, rcond_min_, consider)) {
        if (pass == 0) return SolveStatus::kDegenerateGeometry;  // anchors do not span the space
        break;
      }
      if (!std::isfinite(best_cost)) break;
      const Vec3 p = to_world(best);
      for (int k = 0; k < m_; ++k)
        bscale(k) = std::max(detail::kTdoaMinWeightRange_m, (p - anchor(k)).norm());
    }
    if (!std::isfinite(best_cost)) return SolveStatus::kDegenerateGeometry;
    x = best;
    return SolveStatus::kOk;
  }

  /// Everything an iteration needs at one point, from one pass over the anchors (the hot loop
  /// of the DTDoA pipeline): N = J^T C^-1 J, g = J^T C^-1 r, the whitened cost and
  /// sum_k r_k / s_k^2, and per anchor what Newton's curvature needs (hessian()): the unit
  /// vector u_k, the residual and the range rho_k.
  /// The anchors are taken two at a time (Eigen::Array2d: one SSE2 / NEON register), on the
  /// structure-of-arrays copy hx_ ... hw_ padded to an even count with a weightless anchor; the
  /// two lanes are summed at the end, so the result depends on the count, never on the build.
  using Lane = Eigen::Array2d;
  static constexpr int kPadded = (MaxPairs + 1) & ~1;
  struct Point {
    MatD N;
    VecD g;
    double cost = 0, wr = 0;
    Vec3 ur = Vec3::Zero();
    double rho_ref = 0;
    alignas(16) double ux[kPadded], uy[kPadded], uz[kPadded], res[kPadded], rho[kPadded];
  };

  static Lane lane(const double* a) { return Eigen::Map<const Lane, Eigen::Aligned16>(a); }
  static void store(double* a, const Lane& v) { Eigen::Map<Lane, Eigen::Aligned16>{a} = v; }

  void evaluate_point(const VecD& x, Point& pt) const {
    const Vec3 p = to_world(x);
    const Vec3 dr = p - ref_;
    const double rr = dr.norm();
    const Vec3 ur = rr > 0 ? Vec3(dr / rr) : Vec3::Zero();
    pt.ur = ur;
    pt.rho_ref = rr;
    const Lane px = Lane::Constant(p.x()), py = Lane::Constant(p.y()), pz = Lane::Constant(p.z());
    const Lane lrr = Lane::Constant(rr);
    const Lane urx = Lane::Constant(ur.x()), ury = Lane::Constant(ur.y()), urz = Lane::Constant(ur.z());
    // N's lower triangle: (0,0) (1,0) (1,1) [(2,0) (2,1) (2,2)].
    constexpr int T = Dim * (Dim + 1) / 2;
    Lane N[T], g[Dim], wj[Dim];
    for (Lane& v : N) v.setZero();
    for (int i = 0; i < Dim; ++i) g[i].setZero(), wj[i].setZero();
    Lane wr = Lane::Zero(), s = Lane::Zero();
    for (int k = 0; k < mp_; k += 2) {
      const Lane dx = px - lane(hx_ + k), dy = py - lane(hy_ + k), dz = pz - lane(hz_ + k);
      const Lane rk = (dx * dx + dy * dy + dz * dz).sqrt();
      // rho = 0 only with d = 0: u = 0 then, as in the general path.
      const Lane inv = rk.max(std::numeric_limits<double>::min()).inverse();
      const Lane res = lane(hd_ + k) - (rk - lrr);
      const Lane w = lane(hw_ + k);
      const Lane u[3] = {dx * inv, dy * inv, dz * inv};
      store(pt.ux + k, u[0]);
      store(pt.uy + k, u[1]);
      store(pt.uz + k, u[2]);
      store(pt.res + k, res);
      store(pt.rho + k, rk);
      const Lane j[3] = {u[0] - urx, u[1] - ury, u[2] - urz};
      int t = 0;
      for (int i = 0; i < Dim; ++i) {
        const Lane wji = w * j[i];
        for (int l = 0; l <= i; ++l, ++t) N[t] += wji * j[l];
        g[i] += wji * res;
        wj[i] += wji;
      }
      const Lane wres = w * res;
      s += wres * res;
      wr += wres;
    }
    double Ns[T], gs[Dim], wjs[Dim];
    for (int t = 0; t < T; ++t) Ns[t] = N[t].sum();
    for (int i = 0; i < Dim; ++i) gs[i] = g[i].sum(), wjs[i] = wj[i].sum();
    const double wrs = wr.sum();
    const double cwr = c_ * wrs;
    int t = 0;
    for (int i = 0; i < Dim; ++i) {
      for (int l = 0; l <= i; ++l, ++t) pt.N(i, l) = pt.N(l, i) = Ns[t] - c_ * wjs[i] * wjs[l];
      pt.g(i) = gs[i] - cwr * wjs[i];
    }
    pt.cost = s.sum() - cwr * wrs;
    pt.wr = wrs;
  }

  /// Newton's Hessian at pt: N - sum_i coef_i (I - u_i u_i^T) / rho_i with coef = C^-1 r per
  /// anchor (member k: v_k = w_k (r_k - c wr); the reference: -sum_k v_k), as
  /// sum_i s_i u_i u_i^T - (sum_i s_i) I + N with s_i = coef_i / rho_i; a node within
  /// kTdoaMinWeightRange_m of the tag is left out.
  MatD hessian(const Point& pt) const {
    constexpr int T = Dim * (Dim + 1) / 2;
    Lane uu[T];
    for (Lane& v : uu) v.setZero();
    Lane vsum = Lane::Zero(), ssum = Lane::Zero();
    const Lane cwr = Lane::Constant(c_ * pt.wr);
    const Lane rmin = Lane::Constant(detail::kTdoaMinWeightRange_m);
    for (int k = 0; k < mp_; k += 2) {
      const Lane v = lane(hw_ + k) * (lane(pt.res + k) - cwr);
      vsum += v;
      const Lane rk = lane(pt.rho + k);
      const Lane sk = (rk < rmin).select(Lane::Zero(), v / rk.max(std::numeric_limits<double>::min()));
      const Lane u[3] = {lane(pt.ux + k), lane(pt.uy + k), lane(pt.uz + k)};
      int t = 0;
      for (int i = 0; i < Dim; ++i) {
        const Lane su = sk * u[i];
        for (int l = 0; l <= i; ++l, ++t) uu[t] += su * u[l];
      }
      ssum += sk;
    }
    const double sr = pt.rho_ref < detail::kTdoaMinWeightRange_m ? 0.0 : -vsum.sum() / pt.rho_ref;
    const double s_sum = ssum.sum() + sr;
    MatD H;
    int t = 0;
    for (int i = 0; i < Dim; ++i)
      for (int l = 0; l <= i; ++l, ++t)
        H(i, l) = H(l, i) = pt.N(i, l) + uu[t].sum() + sr * pt.ur(i) * pt.ur(l) - (i == l ? s_sum : 0.0);
    return H;
  }


  // The loaded problem as plain arrays (evaluate_point's loop takes them two at a time): the
  // other anchors' x, y, z (measurement frame), delta_k = d(p, a_k) - d(p, ref) and 1 / s_k^2,
  // padded to mp_ (even) entries; and each pair's sign (+1: a = reference).
  alignas(16) double hx_[kPadded], hy_[kPadded], hz_[kPadded], hd_[kPadded], hw_[kPadded];
  double sign_[kPadded];
  int mp_ = 0;
  Vec3 ref_ = Vec3::Zero();
  double s2ref_ = 1, wsum_ = 0, c_ = 0;
  bool options_loaded_ = false;
  Options options_;  // what set_options last took (options_loaded_)
};

/// solve_tdoa through FixedTdoa<opts.dim, kFixedTdoaCapacity> when FixedTdoa::fits(problem)
/// (a Result with the same fields as the general path), else nullopt. solve_tdoa calls it.
std::optional<Result> solve_tdoa_fixed(const TdoaProblem& problem, const Options& opts = {},
                                       const Vec3* initial = nullptr);

/// The same for solve_tdoa_linear.
std::optional<Result> solve_tdoa_linear_fixed(const TdoaProblem& problem, const Options& opts = {});

}  // namespace uwb::solve
