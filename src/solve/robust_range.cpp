// Robust range multilateration: M-estimation by IRLS on normalised residuals, then residual
// gating with re-opening (robust.hpp). Each IRLS round is one weighted Gauss-Newton solve of
// eq. (3.5) on the shared FixedMultilateration (weights w_i / sigma_i^2), so no least squares
// is written twice.
//
// Rules (where robust.hpp leaves room):
//  - start: the unweighted Gauss-Newton solution (from `initial` or the linear / lifted start);
//  - Cauchy and Tukey are redescending (their minima depend on the start): they run after the
//    Huber IRLS has settled, from its estimate;
//  - each round: weights from the loss at the current estimate, floored at kMinIrlsWeight for
//    active measurements so that Tukey cannot zero the rank; rejected measurements weigh 0;
//  - once a round has settled (moved < 10 % of the smallest sigma) every measurement is
//    re-tested against the new estimate: a rejected one whose |u| < reopen_sigma re-enters; if
//    any active one has |u| > gate_sigma, one is rejected (one per round, since one outlier
//    inflates the others' residuals: with 6 ranges in 3-D a +3 m range can leave a good range
//    with the largest residual). The one rejected is chosen by leave-one-out least squares: the
//    measurement whose removal gives the smallest cost of the others, among those whose
//    residual against that leave-one-out estimate fails the gate. Each subset is solved from
//    the current estimate and from its own linear start, and the lower cost is kept: the
//    outlier-biased estimate can lie in the basin of the subset's mirror minimum. With
//    prefer_positive_outliers, solutions in which the left-out range is longer than predicted
//    rank first: UWB NLoS and multipath lengthen ranges, so of two minima that fit the others
//    equally well, the one that explains the outlier physically is kept. A third start is the
//    reflection of the subset's solution through the anchors' best-fit plane (line in 2-D),
//    where the other minimum of a nearly planar array lies. When the rejection budget is
//    spent, the worst active one is swapped with the rejected one of smallest |u| if that is
//    smaller (undoes an early wrong rejection);
//  - never more rejections than max_rejected, nor so many that fewer than Dim + 1 measurements
//    stay (Dim + 2 when max_rejected == -1: one redundant is kept so gating stays testable);
//  - stops when a round moves the estimate less than step_tolerance_m and changes no gate;
//    kMaxIterations after max_irls_iterations rounds otherwise;
//  - Result::iterations counts IRLS rounds, weights are the final loss weights (0 for rejected),
//    cov = (J^T W J)^-1 with those weights, cost = sum w_i u_i^2 over the used measurements.
// The MAD scale mentioned in robust.hpp is not implemented (RobustOptions has no switch for
// it): residuals are normalised by the given sigma.
#include <algorithm>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <utility>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/solve/detail/range_dispatch.hpp"
#include "uwb/solve/loss.hpp"
#include "uwb/solve/robust.hpp"

namespace uwb::solve {
namespace {

/// Smallest IRLS weight of an active measurement (keeps J^T W J full rank under Tukey).
constexpr double kMinIrlsWeight = 1e-6;

/// Gating waits until an IRLS round moves the estimate less than this fraction of the smallest
/// sigma (or step_tolerance_m if larger): residuals against a moving estimate are not evidence.
constexpr double kGateSettleFraction = 0.1;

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

  typename S::VecN active = S::VecN::Ones(n);
  S sub;                         // leave-one-out subsets, solved from their own start
  std::vector<RangeObs> subset;  // (allocates only when a rejection is considered)
  typename S::VecD p = sol.p;
  double min_sigma = s.sigma(0);
  for (int i = 1; i < n; ++i) min_sigma = std::min(min_sigma, s.sigma(i));
  const double settle_m = std::max(opts.step_tolerance_m, kGateSettleFraction * min_sigma);
  bool huber_done = ro.loss == Loss::kHuber;
  int n_rejected = 0;
  int rounds = 0;
  bool converged = false;
  for (int round = 1; round <= ro.max_irls_iterations; ++round) {
    rounds = round;
    const Loss loss = huber_done ? ro.loss : Loss::kHuber;
    const double k = huber_done ? ro.k : kHuberK;
    for (int i = 0; i < n; ++i) {
      const double w = loss_weight(loss, s.normalised_residual(i, p), k);
      s.weights()(i) = active(i) > 0 ? std::max(w, kMinIrlsWeight) : 0.0;
    }
    const Vec3 start = s.to_world(p);
    sol = s.gauss_newton(&start);
    if (!usable(sol.status)) break;
    const double moved = (sol.p - p).norm();
    p = sol.p;
    if (moved >= settle_m) continue;  // gate only against a settled estimate
    if (!huber_done) {  // redescending losses start from the settled Huber estimate
      huber_done = true;
      continue;
    }
    bool changed = false;
    for (int i = 0; i < n; ++i)
      if (active(i) == 0 && std::abs(s.normalised_residual(i, p)) < ro.reopen_sigma) {
        active(i) = 1;
        --n_rejected;
        changed = true;
      }
    bool over_gate = false;
    for (int i = 0; i < n; ++i)
      over_gate |= active(i) > 0 && std::abs(s.normalised_residual(i, p)) > ro.gate_sigma;
    if (over_gate && n_rejected < max_rej) {
      // Candidate: the measurement whose removal leaves the others most consistent (leave-one-
      // out least squares); it is rejected if it fails the gate against that estimate.
      // Ranking of a leave-one-out solution: one whose left-out range is longer than predicted
      // (u > 0, what NLoS and multipath do) ranks before one where it is shorter, when
      // RobustOptions::prefer_positive_outliers; then the smaller cost of the others.
      auto rank = [&](int c, const auto& sol_c) {
        const bool negative = ro.prefer_positive_outliers && s.normalised_residual(c, sol_c.p) < 0;
        return std::pair(negative ? 1 : 0, sol_c.cost);
      };
      int best = -1;
      std::pair<int, double> best_rank{};
      typename S::VecD best_p = p;
      for (int c = 0; c < n; ++c) {
        if (active(c) == 0) continue;
        for (int i = 0; i < n; ++i) s.weights()(i) = (active(i) > 0 && i != c) ? 1.0 : 0.0;
        auto loo = s.gauss_newton(&start);
        // The biased estimate can sit in the basin of a wrong (mirror) minimum of the subset,
        // so the subset is also solved from its own linear start; the better ranked one wins.
        subset.clear();
        for (int i = 0; i < n; ++i)
          if (active(i) > 0 && i != c) subset.push_back(obs[static_cast<std::size_t>(i)]);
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
      if (best >= 0) {
        active(best) = 0;
        ++n_rejected;
        p = best_p;
        changed = true;
      }
    } else if (over_gate && n_rejected > 0) {
      // Budget spent: swap the worst active with the best rejected one when that is smaller
      // (undoes an early rejection of a good anchor that kept the outlier in).
      int worst = -1, best = -1;
      double worst_u = ro.gate_sigma, best_u = 0;
      for (int i = 0; i < n; ++i) {
        const double u = std::abs(s.normalised_residual(i, p));
        if (active(i) > 0 && u > worst_u) {
          worst_u = u;
          worst = i;
        }
      }
      best_u = worst_u;
      for (int i = 0; i < n; ++i) {
        const double u = std::abs(s.normalised_residual(i, p));
        if (active(i) == 0 && u < best_u) {
          best_u = u;
          best = i;
        }
      }
      if (worst >= 0 && best >= 0) {
        active(best) = 1;
        active(worst) = 0;
        changed = true;
      }
    }
    if (!changed && moved < opts.step_tolerance_m) {
      converged = true;
      break;
    }
  }
  // Report the weights the final solve used (rejected ones at 0).
  for (int i = 0; i < n; ++i)
    if (active(i) == 0) s.weights()(i) = 0.0;
  if (usable(sol.status) && !converged) sol.status = SolveStatus::kMaxIterations;
  sol.iterations = rounds;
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
