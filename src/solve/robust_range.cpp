// Robust range multilateration (robust.hpp): outlier detection and exclusion decided by a
// chi-square test of the normalised residuals, then M-estimation by IRLS on the accepted set.
// Every solve is a (weighted) Gauss-Newton solve of eq. (3.5) on the shared
// FixedMultilateration (weights w_i / sigma_i^2), so no least squares is written twice.
//
// Rules (where robust.hpp leaves room):
//  - start: the unweighted Gauss-Newton solution of all (from `initial` or the linear / lifted
//    start); u_i = (measured - predicted) / sigma_i;
//  - detection: the set fails when sum u_i^2 over it exceeds the chi-square quantile at
//    RobustOptions::exclusion_probability with n_active - Dim degrees of freedom;
//  - exclusion, when all fail: every set without k measurements, k = 1, 2, .. the budget, each
//    solved from its own linear start, from the reflection of that solution through the
//    anchors' best-fit plane (line in 2-D, where the other minimum of a nearly planar subset
//    lies) and from the estimate of all, a solution that passes the test kept before one that
//    does not; a set counts when it passes the test. Of those at the smallest k, the best
//    ranked is kept: fewest left-out ranges shorter than predicted (with
//    prefer_positive_outliers: NLoS and multipath lengthen UWB ranges), then a solution inside
//    the anchors' bounding box before one outside (see below), then the smaller cost;
//  - when some k has more than kMaxSubsets sets (large n), a greedy search instead: while the
//    active set fails, the leave-one-out set ranked best (same keys, with the test's outcome
//    before the box) is rejected if its left-out measurement has |u| > gate_sigma against it; a rejected measurement whose |u| < reopen_sigma against the
//    new estimate re-enters when the set with it passes; every active set tried is remembered
//    and never tried again, so the search ends (no cycle);
//  - the budget: never more rejections than max_rejected, nor so many that fewer than Dim + 1
//    measurements stay (Dim + 2 when max_rejected == -1: one redundant is kept so that the test
//    can still fail);
//  - M-estimation on the accepted set: IRLS with the loss on u / s, s = max(1, 1.4826 median|u|
//    sqrt(n_a / (n_a - Dim))) taken once at the start (RobustOptions::mad_scale; the given
//    sigma is a floor: s can widen the loss for noise larger than stated, never narrow it).
//    Cauchy and Tukey are redescending: the Huber estimate first, from it theirs. Weights floored
//    at kMinIrlsWeight (Tukey cannot zero the rank). With s fixed the objective is fixed and
//    IRLS lowers it every round (a majorise-minimise method), so it cannot cycle; converged
//    when a round moves less than kIrlsStepFraction of the smallest sigma or changes the robust
//    cost by less than kIrlsCostRelTol relative; Aitken's extrapolation along two aligned steps
//    takes the slow direction in one jump when that lowers the cost, and so does Newton's step
//    on the fixed objective (curvature psi'(u) floored at kMinIrlsWeight, halved up to
//    kAitkenHalvings times across a kink); kMaxIterations after
//    max_irls_iterations rounds otherwise;
//  - the final test: sum u_i^2 of the accepted set at the estimate against the quantile at
//    consistency_probability; failing it is kInconsistent (covariance zero);
//  - Result::iterations counts the solves on accepted sets (not the subsets tried), weights are
//    the final loss weights (0 for rejected), cov = (J^T W J)^-1 with those weights, cost =
//    sum w_i u_i^2 over the used measurements.
// The bounding box (assumption): when two sets both pass, as the minima on both sides of a
// nearly planar subset can (a 20 x 15 m hall with anchors at 0.2-6.1 m had the tag's mirror
// 6 m up fit five ranges better than the truth), only a prior tells them apart; the one used
// is that tags are more often inside the anchors' box than outside. Where every tag is outside
// (below ceiling anchors) both rank alike and the cost decides.
#include <algorithm>
#include <array>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/core/chi_square.hpp"
#include "uwb/solve/detail/range_dispatch.hpp"
#include "uwb/solve/loss.hpp"
#include "uwb/solve/robust.hpp"
#include "subsets.hpp"

namespace uwb::solve {
namespace {

/// Smallest IRLS weight of an active measurement (keeps J^T W J full rank under Tukey).
constexpr double kMinIrlsWeight = 1e-6;

/// Reflects p (solver coordinates: the first Dim world coordinates) through the best-fit
/// hyperplane of the anchors (their centroid and the direction of least spread).
template <int Dim>
Eigen::Matrix<double, Dim, 1> mirror_through_anchors(const std::vector<RangeObs>& obs,
                                                     const Eigen::Matrix<double, Dim, 1>& p) {
  using VecD = Eigen::Matrix<double, Dim, 1>;
  using MatD = Eigen::Matrix<double, Dim, Dim>;
  VecD c = VecD::Zero();
  for (const auto& o : obs) c += o.anchor.template head<Dim>();
  c /= static_cast<double>(obs.size());
  MatD scatter = MatD::Zero();
  for (const auto& o : obs) {
    const VecD d = o.anchor.template head<Dim>() - c;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<MatD> eig(scatter);
  const VecD n = eig.eigenvectors().col(0);  // smallest eigenvalue first
  return p - 2.0 * (p - c).dot(n) * n;
}

/// Huber constant of the first phase for redescending losses (95 % Gaussian efficiency).
constexpr double kHuberK = 1.345;

/// MAD of normal residuals: sigma = kMadToSigma * median |u| ([Hub81] 5.1; 1 / Phi^-1(3/4)).
constexpr double kMadToSigma = 1.4826;

/// IRLS has converged when a round moves the estimate less than this fraction of the smallest
/// sigma, or lowers the robust cost by less than kIrlsCostRelTol relative: far below the noise,
/// far above rounding, so a linearly converging IRLS reaches it in a few rounds.
constexpr double kIrlsStepFraction = 1e-4;
constexpr double kIrlsCostRelTol = 1e-10;
/// Two IRLS steps count as along one line when the cosine of their angle exceeds this.
constexpr double kAitkenCosine = 0.99;
/// Halvings of an extrapolation that raised the cost before it is given up.
constexpr int kAitkenHalvings = 4;

/// Most subsets the exhaustive search of robust_impl solves for one number of rejections.
constexpr long kMaxSubsets = 1000;

using detail::binomial;
using detail::next_combination;

/// The chi-square consistency test (robust.hpp): sum u_i^2 with dof = n_active - Dim passes when
/// its upper-tail probability is at least 1 - probability; nothing to test without redundancy.
inline bool consistent(double chi2, int dof, double probability) {
  return dof <= 0 || chi_square_sf(chi2, dof) >= 1.0 - probability;
}

template <class S>
Result robust_impl(S& s, std::span<const RangeObs> obs, const Options& opts, const RobustOptions& ro,
                   const Vec3* initial) {
  constexpr int kDim = S::VecD::RowsAtCompileTime;
  const int n = s.size();
  auto sol = s.gauss_newton(initial);
  if (!usable(sol.status)) return detail::to_result(s, sol);
  const int floor_keep = kDim + 1 + (ro.max_rejected == -1 ? 1 : 0);
  int max_rej = n - floor_keep;
  if (ro.max_rejected >= 0) max_rej = std::min(max_rej, ro.max_rejected);
  max_rej = std::max(max_rej, 0);

  using VecN = typename S::VecN;
  using VecD = typename S::VecD;
  VecN active = VecN::Ones(n);
  S sub;                         // leave-one-out subsets, solved from their own start
  std::vector<RangeObs> subset;  // (allocates only when a rejection is considered)
  std::vector<VecN> visited;     // active sets already tried (cycle detection)
  VecD p = sol.p;
  double min_sigma = s.sigma(0);
  for (int i = 1; i < n; ++i) min_sigma = std::min(min_sigma, s.sigma(i));
  VecD box_lo = VecD::Constant(std::numeric_limits<double>::infinity()), box_hi = -box_lo;
  for (const RangeObs& o : obs) {
    box_lo = box_lo.cwiseMin(S::from_world(o.anchor));
    box_hi = box_hi.cwiseMax(S::from_world(o.anchor));
  }
  int n_rejected = 0;
  int solves = 0;  // weighted solves on the active set (Result::iterations)

  const auto n_active = [&](const VecN& a) { return static_cast<int>(a.sum()); };
  const auto chi2_at = [&](const VecN& a, const VecD& x) {
    double c = 0;
    for (int i = 0; i < n; ++i)
      if (a(i) > 0) {
        const double u = s.normalised_residual(i, x);
        c += u * u;
      }
    return c;
  };
  // Least squares on the set `a` (weights 1 / sigma^2) from x.
  const auto fit = [&](const VecN& a, const VecD& x) {
    for (int i = 0; i < n; ++i) s.weights()(i) = a(i);
    const Vec3 start = s.to_world(x);
    ++solves;
    return s.gauss_newton(&start);
  };
  const auto seen = [&](const VecN& a) {
    for (const VecN& v : visited)
      if (v == a) return true;
    return false;
  };

  // Detection: the whole set fails the chi-square test. Exclusion: every set without k of the
  // measurements is solved, k = 1 .. the rejection budget (from its own linear start, from the
  // estimate of all and from the reflection through the anchors' plane), and of the sets that
  // pass the test at the smallest such k the best ranked is kept: fewest left-out ranges shorter than predicted
  // (with prefer_positive_outliers), then inside the anchors' bounding box before outside it
  // (two sets that both pass, as the minima on both sides of a nearly planar subset, are told
  // apart only by where tags are usually placed; a site whose tags are all outside the box,
  // below ceiling anchors, ranks both alike), then the smaller cost. A greedy one-at-a-time
  // search below serves when the sets are too many (more than kMaxSubsets for some k).
  bool decided = false;
  if (usable(sol.status) && max_rej > 0 &&
      !consistent(chi2_at(active, p), n_active(active) - kDim, ro.exclusion_probability)) {
    const Vec3 start_all = s.to_world(p);
    std::vector<int> out;  // the left-out measurements, increasing
    for (int k = 1; k <= max_rej; ++k) {
      if (binomial(n, k) > kMaxSubsets) {
        decided = false;
        break;
      }
      bool found = false;
      std::tuple<int, int, double> best_rank{};
      VecN best_set = active;
      VecD best_p = p;
      out.resize(static_cast<std::size_t>(k));
      for (int i = 0; i < k; ++i) out[static_cast<std::size_t>(i)] = i;
      for (;;) {
        VecN set = VecN::Ones(n);
        for (int i : out) set(i) = 0;
        subset.clear();
        for (int i = 0; i < n; ++i)
          if (set(i) > 0) subset.push_back(obs[static_cast<std::size_t>(i)]);
        if (sub.load(subset, opts) == SolveStatus::kOk) {
          // Rank of a solution of this set (see above): negative left-out ones, outside, cost.
          const auto rank_of = [&](const auto& c) {
            int negative = 0;
            for (int i : out) negative += ro.prefer_positive_outliers && s.normalised_residual(i, c.p) < 0 ? 1 : 0;
            const bool outside =
                (c.p.array() < box_lo.array()).any() || (c.p.array() > box_hi.array()).any();
            return std::tuple(negative, outside ? 1 : 0, c.cost);
          };
          // Of the starts' solutions, one that passes the test before one that does not.
          const auto better = [&](const auto& a, const auto& b) {
            const bool pa = consistent(a.cost, n - k - kDim, ro.exclusion_probability);
            const bool pb = consistent(b.cost, n - k - kDim, ro.exclusion_probability);
            return pa != pb ? pa : rank_of(a) < rank_of(b);
          };
          auto cand = sub.gauss_newton(nullptr);
          if (usable(cand.status)) {
            const Vec3 mirrored = s.to_world(mirror_through_anchors<kDim>(subset, cand.p));
            const auto other = sub.gauss_newton(&mirrored);
            if (usable(other.status) && better(other, cand)) cand = other;
            const auto from_all = sub.gauss_newton(&start_all);
            if (usable(from_all.status) && better(from_all, cand)) cand = from_all;
            if (consistent(cand.cost, n - k - kDim, ro.exclusion_probability)) {
              const auto rank = rank_of(cand);
              if (!found || rank < best_rank) {
                found = true;
                best_rank = rank;
                best_set = set;
                best_p = cand.p;
              }
            }
          }
        }
        if (!next_combination(out, n)) break;
      }
      if (found) {
        active = best_set;
        n_rejected = k;
        sol = fit(active, best_p);
        p = sol.p;
        decided = true;
        break;
      }
    }
  }

  // The greedy search: while the active set fails the chi-square test, the measurement whose
  // removal leaves the others most consistent is rejected (leave-one-out); a rejected one that
  // the new estimate explains re-enters when the set with it passes the test.
  while (!decided) {
    visited.push_back(active);
    sol = fit(active, p);
    if (!usable(sol.status)) break;
    p = sol.p;
    bool reentered = false;
    for (int j = 0; j < n && !reentered; ++j) {
      if (active(j) > 0 || !(std::abs(s.normalised_residual(j, p)) < ro.reopen_sigma)) continue;
      VecN with = active;
      with(j) = 1;
      if (seen(with)) continue;
      const auto sj = fit(with, p);
      if (usable(sj.status) && consistent(chi2_at(with, sj.p), n_active(with) - kDim, ro.exclusion_probability)) {
        active = with;
        p = sj.p;
        --n_rejected;
        reentered = true;
      }
    }
    if (reentered) continue;
    if (consistent(chi2_at(active, p), n_active(active) - kDim, ro.exclusion_probability)) break;
    if (n_rejected >= max_rej) break;
    // Candidate: the measurement whose removal leaves the others most consistent (leave-one-
    // out least squares); it is rejected if it fails the gate against that estimate.
    // Ranking of a leave-one-out solution: one whose left-out range is longer than predicted
    // (u > 0, what NLoS and multipath do) ranks before one where it is shorter, when
    // RobustOptions::prefer_positive_outliers; then the smaller cost of the others.
    // Then explanations whose others pass the consistency test; then, of those, one inside the
    // anchors' bounding box before one outside it (two explanations that fit the others alike,
    // as the minima on both sides of a nearly planar subset, are told apart only by where tags
    // are usually placed; a site whose tags are all outside the box, below ceiling anchors,
    // ranks both alike); then the smaller cost of the others.
    auto rank = [&](int c, const auto& sol_c) {
      const bool negative = ro.prefer_positive_outliers && s.normalised_residual(c, sol_c.p) < 0;
      const bool fails = !consistent(sol_c.cost, n_active(active) - 1 - kDim, ro.exclusion_probability);
      const bool outside = (sol_c.p.array() < box_lo.array()).any() || (sol_c.p.array() > box_hi.array()).any();
      return std::tuple(negative ? 1 : 0, fails ? 1 : 0, outside ? 1 : 0, sol_c.cost);
    };
    const Vec3 start = s.to_world(p);
    int best = -1;
    std::tuple<int, int, int, double> best_rank{};
    VecD best_p = p;
    for (int c = 0; c < n; ++c) {
      if (active(c) == 0) continue;
      VecN without = active;
      without(c) = 0;
      if (seen(without)) continue;
      for (int i = 0; i < n; ++i) s.weights()(i) = without(i);
      auto loo = s.gauss_newton(&start);
      // The biased estimate can sit in the basin of a wrong (mirror) minimum of the subset,
      // so the subset is also solved from its own linear start; the better ranked one wins.
      subset.clear();
      for (int i = 0; i < n; ++i)
        if (without(i) > 0) subset.push_back(obs[static_cast<std::size_t>(i)]);
      if (sub.load(subset, opts) == SolveStatus::kOk) {
        const auto fresh = sub.gauss_newton(nullptr);
        if (usable(fresh.status) && (!usable(loo.status) || rank(c, fresh) < rank(c, loo))) loo = fresh;
        // A nearly planar array has a second minimum mirrored through its best-fit plane,
        // which may fit the others better than the true one: try it from the reflection.
        if (usable(loo.status)) {
          const Vec3 mirrored = s.to_world(mirror_through_anchors<kDim>(subset, loo.p));
          const auto other = sub.gauss_newton(&mirrored);
          if (usable(other.status) && rank(c, other) < rank(c, loo)) loo = other;
        }
      }
      if (!usable(loo.status)) continue;
      if (std::abs(s.normalised_residual(c, loo.p)) <= ro.gate_sigma) continue;
      if (best < 0 || rank(c, loo) < best_rank) {
        best = c;
        best_rank = rank(c, loo);
        best_p = loo.p;
      }
    }
    if (best < 0) break;  // nothing the others reject: the set stays as it is (tested below)
    active(best) = 0;
    ++n_rejected;
    p = best_p;
  }

  // M-estimation on the accepted set: IRLS with the loss on u / scale, the scale fixed from the
  // residuals at the start (so the objective is fixed and IRLS, a majorise-minimise method for
  // these losses, lowers it every round: it cannot cycle).
  bool converged = false;
  if (usable(sol.status)) {
    double scale = 1.0;
    const int na = n_active(active);
    if (ro.mad_scale && na > kDim) {
      std::array<double, 64> buf{};
      std::vector<double> big;
      double* u = buf.data();
      if (na > static_cast<int>(buf.size())) {
        big.resize(static_cast<std::size_t>(na));
        u = big.data();
      }
      int k = 0;
      for (int i = 0; i < n; ++i)
        if (active(i) > 0) u[k++] = std::abs(s.normalised_residual(i, p));
      std::nth_element(u, u + na / 2, u + na);
      double med = u[na / 2];
      if (na % 2 == 0) med = 0.5 * (med + *std::max_element(u, u + na / 2));
      // LS residuals have na - Dim degrees of freedom in na values: rescale to the noise's.
      scale = std::max(1.0, kMadToSigma * med * std::sqrt(static_cast<double>(na) / (na - kDim)));
    }
    const double step_tol = std::max(opts.step_tolerance_m, kIrlsStepFraction * min_sigma);
    const auto robust_cost = [&](const VecD& x) {
      double c = 0;
      for (int i = 0; i < n; ++i)
        if (active(i) > 0) c += loss_rho(ro.loss, s.normalised_residual(i, x) / scale, ro.k);
      return c;
    };
    // The Gauss-Newton form of Newton's step for sum rho(u_i / scale): gradient
    // sum psi(u_i / scale) / scale grad u_i, curvature sum psi'(u_i / scale) / scale^2
    // grad u_i grad u_i^T (psi' floored at kMinIrlsWeight so that it stays positive definite;
    // grad u_i by central differences of the normalised residual).
    const auto newton_step = [&](Loss loss, double k, const VecD& x) -> VecD {
      using MatD = Eigen::Matrix<double, kDim, kDim>;
      constexpr double kH = 1e-6;  // [m]: far above rounding at room scale, far below sigma
      MatD h = MatD::Zero();
      VecD g = VecD::Zero();
      for (int i = 0; i < n; ++i) {
        if (active(i) == 0) continue;
        VecD grad;
        for (int j = 0; j < kDim; ++j) {
          VecD a = x, b = x;
          a(j) += kH;
          b(j) -= kH;
          grad(j) = (s.normalised_residual(i, a) - s.normalised_residual(i, b)) / (2 * kH);
        }
        const double v = s.normalised_residual(i, x) / scale;
        g += loss_psi(loss, v, k) / scale * grad;
        h += std::max(loss_psi_derivative(loss, v, k), kMinIrlsWeight) / (scale * scale) * grad *
             grad.transpose();
      }
      return -h.ldlt().solve(g);
    };
    // Redescending losses (Cauchy, Tukey) depend on the start: the Huber estimate first.
    const bool two_phase = ro.loss != Loss::kHuber;
    for (int phase = two_phase ? 0 : 1; phase < 2 && usable(sol.status); ++phase) {
      const Loss loss = phase == 0 ? Loss::kHuber : ro.loss;
      const double k = phase == 0 ? kHuberK : ro.k;
      double cost = robust_cost(p);
      VecD d_prev = VecD::Zero();
      converged = false;
      for (int round = 1; round <= ro.max_irls_iterations; ++round) {
        for (int i = 0; i < n; ++i) {
          const double w = loss_weight(loss, s.normalised_residual(i, p) / scale, k);
          s.weights()(i) = active(i) > 0 ? std::max(w, kMinIrlsWeight) : 0.0;
        }
        const Vec3 start = s.to_world(p);
        ++solves;
        sol = s.gauss_newton(&start);
        if (!usable(sol.status)) break;
        const VecD d = sol.p - p;
        const double moved = d.norm();
        p = sol.p;
        double cost_new = robust_cost(p);
        // IRLS converges linearly, slowly where a down-weighted measurement governs a weak
        // direction (rate 0.96 seen in 3-D). Two successive steps along one line with ratio
        // rho give the geometric remainder d rho / (1 - rho): the point there is taken when it
        // lowers the robust cost (Aitken's extrapolation; the next round starts from it).
        const double along = d.dot(d_prev);
        if (along > 0 && round > 1) {
          const double ratio = moved / d_prev.norm();
          if (ratio < 1 && along > kAitkenCosine * moved * d_prev.norm()) {
            // (The rate drifts as the weights do: shorter jumps are tried when it overshoots.)
            double f = ratio / (1 - ratio);
            for (int h = 0; h < kAitkenHalvings && f > 1; ++h, f *= 0.5) {
              const VecD p_jump = p + f * d;
              const double cost_jump = robust_cost(p_jump);
              if (cost_jump < cost_new) {
                p = p_jump;
                cost_new = cost_jump;
                break;
              }
            }
          }
        }
        // Newton's step on the fixed robust objective, taken when it lowers the cost: where a
        // clipped (down-weighted) residual governs a direction, IRLS's weight psi(u)/u keeps
        // pulling it back by a fraction each round (rates near 1 seen: still moving after 100
        // rounds), while Newton's curvature psi'(u) sees that the objective is linear there.
        // (Halved when it crosses a kink of the loss and raises the cost.)
        const VecD newton = newton_step(loss, k, p);
        double f = 1;
        for (int h = 0; h <= kAitkenHalvings && detail::all_finite(newton); ++h, f *= 0.5) {
          const VecD p_newton = p + f * newton;
          const double cost_newton = robust_cost(p_newton);
          if (cost_newton < cost_new) {
            p = p_newton;
            cost_new = cost_newton;
            break;
          }
        }
        d_prev = d;
        const bool flat = std::abs(cost - cost_new) <= kIrlsCostRelTol * std::max(cost, 1.0);
        cost = cost_new;
        if (moved < step_tol || flat) {
          converged = true;
          break;
        }
      }
    }
  }
  // Report the weights the final solve used (rejected ones at 0).
  for (int i = 0; i < n; ++i)
    if (active(i) == 0) s.weights()(i) = 0.0;
  if (usable(sol.status) && !converged) sol.status = SolveStatus::kMaxIterations;
  const bool passes =
      consistent(chi2_at(active, sol.p), n_active(active) - kDim, ro.consistency_probability);
  if (usable(sol.status) && !passes) sol.status = SolveStatus::kInconsistent;
  sol.iterations = solves;
  Result r = detail::to_result(s, sol);
  for (int i = 0; i < n; ++i)
    if (active(i) == 0) r.rejected.push_back(i);
  return r;
}

}  // namespace

Result solve_robust(std::span<const RangeObs> obs, const Options& opts,
                    const RobustOptions& robust, const Vec3* initial) {
  const std::string err = robust.validate();
  UWB_CHECK(err.empty(), err.c_str());
  return detail::with_range_solver(obs, opts, [&](auto& s) {
    return robust_impl(s, obs, opts, robust, initial);
  });
}

}  // namespace uwb::solve
