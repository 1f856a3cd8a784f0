// Robust TDoA (robust.hpp): the rules of the range solver (robust_range.cpp), detection and
// exclusion by the chi-square test, then IRLS on the accepted pairs, with every solve one
// solve_tdoa on a subset of the pairs, so no least squares is written twice:
//
//  - normalised residual of pair k: u_k = r_k / sqrt(C_kk), its residual over its own standard
//    deviation. The residuals are not decorrelated first: a Cholesky-whitened component mixes
//    several pairs, so a weight on it would not belong to one measurement (an outlier in pair j
//    would down-weight every component after j). The correlation is kept instead in how the
//    weights act: pair k's variance is inflated by 1 / w_k in the full covariance,
//    C_w = S C S with S = diag(w^-1/2), and the round solves with C_w (whitened by its Cholesky
//    factor). With uncorrelated pairs this is exactly IRLS with weights w_k / C_kk;
//  - the test statistic is the whitened cost r^T C^-1 r of the set (its pairs' covariance), with
//    m_active - dim degrees of freedom; a solve of all pairs that diverges or is degenerate (an
//    outlier of metres can leave no solution near the closed form) counts as failing;
//  - exclusion: every set without k pairs, k = 1 .. the budget, solved from its own closed form;
//    of those that pass at the smallest k the best ranked: fewest left-out pairs measured shorter than predicted (prefer_positive_outliers:
//    NLoS delays the later arrival b of a pair, lengthening d(p, b) - d(p, a)), inside the
//    anchors' box before outside, smaller cost; a greedy search with re-entry and a memory of
//    the sets tried when the sets are too many (kMaxSubsets);
//  - budget: at most max_rejected rejections, and never fewer than dim active pairs (dim + 1
//    when max_rejected == -1, so one redundant pair is kept);
//  - IRLS on the accepted pairs with the scale fixed from the MAD (as the range solver; no
//    Huber phase before a redescending loss), converged on a step of kIrlsStepFraction of the
//    smallest pair sigma or a flat robust cost, kMaxIterations after max_irls_iterations;
//  - the final test on the unweighted whitened residuals of the accepted pairs at
//    consistency_probability: kInconsistent (covariance zero) when it fails.
// Result: iterations = solves on accepted sets, weights = final loss weights (0 for rejected),
// residuals for every pair (input order) at the final estimate, cov and cost from the final
// weighted solve. An outlier on the reference anchor's time of arrival enters every pair that
// uses it and cannot be told from the tag's position by one epoch of reference pairs; it needs
// other pair sets.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/core/chi_square.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/solve/loss.hpp"
#include "uwb/solve/robust.hpp"
#include "subsets.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::solve {
namespace {

/// Smallest IRLS weight of an active pair (keeps the normal matrix full rank under Tukey).
constexpr double kMinIrlsWeight = 1e-6;
/// MAD of normal residuals: sigma = kMadToSigma * median |u| ([Hub81] 5.1).
constexpr double kMadToSigma = 1.4826;
/// IRLS convergence (as robust_range.cpp): a round moves less than this fraction of the smallest
/// pair sigma, or changes the robust cost by less than kIrlsCostRelTol relative.
constexpr double kIrlsStepFraction = 1e-4;
constexpr double kIrlsCostRelTol = 1e-10;

/// Most subsets the exhaustive search solves for one number of rejections.
constexpr long kMaxSubsets = 1000;

using detail::binomial;
using detail::next_combination;

/// Measured - predicted for every pair at p, in the frame the mode measures (planar: no z).
VecX all_residuals(const TdoaProblem& pb, const Options& opts, const Vec3& p) {
  const bool planar = opts.dim == 2 && !opts.known_height_m;
  const auto eff = [&](const Vec3& a) { return planar ? Vec3(a.x(), a.y(), 0.0) : a; };
  VecX r(static_cast<Eigen::Index>(pb.pairs.size()));
  for (size_t k = 0; k < pb.pairs.size(); ++k) {
    const auto& pr = pb.pairs[k];
    r(static_cast<Eigen::Index>(k)) =
        pr.ddiff_m - model::TdoaRange{eff(pb.anchors[pr.a]), eff(pb.anchors[pr.b])}.predict(eff(p));
  }
  return r;
}

}  // namespace

Result solve_tdoa_robust(const TdoaProblem& problem, const Options& opts,
                         const RobustOptions& robust, const Vec3* initial) {
  const std::string err = robust.validate();
  UWB_CHECK(err.empty(), err.c_str());
  Result sol = solve_tdoa(problem, opts, initial);
  // Bad input stops here; a solve of all pairs that diverged or met a degenerate normal matrix
  // (an outlier of metres can leave no solution near the closed form) goes to the search.
  if (sol.status == SolveStatus::kInvalidInput || sol.status == SolveStatus::kTooFewMeasurements)
    return sol;
  const Result first = sol;

  const int m = static_cast<int>(problem.pairs.size());
  const int n = opts.dim;
  const MatX C = tdoa_covariance(problem);
  const VecX sd = C.diagonal().cwiseMax(0.0).cwiseSqrt();
  const int floor_keep = n + (robust.max_rejected == -1 ? 1 : 0);
  int max_rej = std::max(0, m - floor_keep);
  if (robust.max_rejected >= 0) max_rej = std::min(max_rej, robust.max_rejected);
  const double alpha = 1.0 - robust.exclusion_probability;

  // The anchors' bounding box in the solved coordinates (a tie-break of the leave-one-out rank).
  Vec3 box_lo = Vec3::Constant(std::numeric_limits<double>::infinity()), box_hi = -box_lo;
  for (const auto& pr : problem.pairs)
    for (int i : {pr.a, pr.b}) {
      box_lo = box_lo.cwiseMin(problem.anchors[i]);
      box_hi = box_hi.cwiseMax(problem.anchors[i]);
    }
  const auto outside = [&](const Vec3& p) {
    for (int i = 0; i < n; ++i)
      if (p(i) < box_lo(i) || p(i) > box_hi(i)) return true;
    return false;
  };

  std::vector<char> active(m, 1);
  std::vector<std::vector<char>> visited;  // active sets already tried (cycle detection)
  Vec3 p = sol.p_world;
  VecX r = all_residuals(problem, opts, p);
  const auto u = [&](int k) { return sd(k) > 0 ? r(k) / sd(k) : 0.0; };
  const auto count = [](const std::vector<char>& a) {
    return static_cast<int>(std::count(a.begin(), a.end(), 1));
  };
  const auto consistent = [&](double chi2, int dof) {
    return dof <= 0 || chi_square_sf(chi2, dof) >= alpha;
  };
  const auto seen = [&](const std::vector<char>& a) {
    return std::find(visited.begin(), visited.end(), a) != visited.end();
  };

  // Solves the active pairs with pair k's variance inflated by 1 / w_k (C_w = S C S, file doc),
  // from `start` (nullptr: the closed form). Result::cost is then the weighted chi-square.
  TdoaProblem sub;
  sub.anchors = problem.anchors;
  sub.anchor_sigma_m = problem.anchor_sigma_m;
  std::vector<int> idx;
  int solves = 0;
  const auto fit = [&](const std::vector<char>& a, const VecX& w, const Vec3* start) {
    idx.clear();
    for (int k = 0; k < m; ++k)
      if (a[k]) idx.push_back(k);
    const int ma = static_cast<int>(idx.size());
    sub.pairs.resize(ma);
    MatX Cw(ma, ma);
    for (int i = 0; i < ma; ++i) {
      sub.pairs[i] = problem.pairs[idx[i]];
      for (int j = 0; j < ma; ++j) Cw(i, j) = C(idx[i], idx[j]) / std::sqrt(w(idx[i]) * w(idx[j]));
    }
    sub.covariance = std::move(Cw);
    ++solves;
    return solve_tdoa(sub, opts, start);
  };
  const VecX ones = VecX::Ones(m);

  // Detection: the solve of all pairs fails (or fails the chi-square test). Exclusion: every
  // set without k of the pairs is solved from its closed form, k = 1 .. the rejection budget,
  // and of the sets that pass the test at the smallest such k the best ranked is kept: fewest left-out pairs measured
  // shorter than predicted (with prefer_positive_outliers: NLoS delays the later arrival b of a
  // pair, which lengthens d(p, b) - d(p, a)), then inside the anchors' bounding box before
  // outside it, then the smaller cost. A greedy one-at-a-time search below serves when
  // the sets are too many (more than kMaxSubsets for some k).
  Result last = sol;  // the last usable solve on an active set, and that set
  bool have = usable(sol.status);
  std::vector<char> used = active;
  bool decided = false;
  if (max_rej > 0 && (!have || !consistent(sol.cost, m - n))) {
    std::vector<int> out;
    for (int k = 1; k <= max_rej; ++k) {
      if (binomial(m, k) > kMaxSubsets) break;
      bool found = false;
      std::tuple<int, int, double> best_rank{};
      out.resize(static_cast<std::size_t>(k));
      for (int i = 0; i < k; ++i) out[static_cast<std::size_t>(i)] = i;
      for (;;) {
        std::vector<char> set(m, 1);
        for (int i : out) set[i] = 0;
        const Result cand = fit(set, ones, nullptr);
        if (usable(cand.status) && consistent(cand.cost, m - k - n)) {
          const VecX rc = all_residuals(problem, opts, cand.p_world);
          int negative = 0;
          for (int i : out) negative += robust.prefer_positive_outliers && rc(i) < 0 ? 1 : 0;
          const auto rank = std::tuple(negative, outside(cand.p_world) ? 1 : 0, cand.cost);
          if (!found || rank < best_rank) {
            found = true;
            best_rank = rank;
            last = cand;
            used = set;
            active = set;
          }
        }
        if (!next_combination(out, m)) break;
      }
      if (found) {
        have = true;
        decided = true;
        break;
      }
    }
  }
  // The greedy search (as robust_range.cpp): while the active pairs fail the chi-square test,
  // the pair whose removal leaves the others most consistent is rejected; a rejected pair the
  // new estimate explains re-enters when the set with it passes the test.
  int n_rejected = 0;
  while (!decided) {
    visited.push_back(active);
    Result cur = visited.size() == 1 ? sol : fit(active, ones, &p);
    if (usable(cur.status)) {
      last = cur;
      have = true;
      used = active;
      p = cur.p_world;
      r = all_residuals(problem, opts, p);
      bool reentered = false;
      for (int j = 0; j < m && !reentered; ++j) {
        if (active[j] || !(std::abs(u(j)) < robust.reopen_sigma)) continue;
        std::vector<char> with = active;
        with[j] = 1;
        if (seen(with)) continue;
        const Result rj = fit(with, ones, &p);
        if (usable(rj.status) && consistent(rj.cost, count(with) - n)) {
          active = with;
          p = rj.p_world;
          --n_rejected;
          reentered = true;
        }
      }
      if (reentered) continue;
      if (consistent(cur.cost, count(active) - n)) break;
    } else if (n_rejected > 0) {
      break;  // a rejection left too little: keep the set before it
    }
    if (n_rejected >= max_rej) break;
    const bool from_p = usable(cur.status);
    int best = -1;
    std::tuple<int, int, double> best_rank{};
    Vec3 best_p = p;
    for (int c = 0; c < m; ++c) {
      if (!active[c]) continue;
      std::vector<char> without = active;
      without[c] = 0;
      if (seen(without)) continue;
      // From the current estimate and from the subset's own closed form (the estimate biased by
      // the outlier can lie in the basin of another minimum); the lower cost is kept.
      Result loo = from_p ? fit(without, ones, &p) : Result{};
      const Result fresh = fit(without, ones, nullptr);
      if (usable(fresh.status) && (!usable(loo.status) || fresh.cost < loo.cost)) loo = fresh;
      if (!usable(loo.status)) continue;
      const VecX rc = all_residuals(problem, opts, loo.p_world);
      if (!(sd(c) > 0) || std::abs(rc(c) / sd(c)) <= robust.gate_sigma) continue;
      const auto rank = std::tuple(consistent(loo.cost, count(without) - n) ? 0 : 1,
                                   outside(loo.p_world) ? 1 : 0, loo.cost);
      if (best < 0 || rank < best_rank) {
        best = c;
        best_rank = rank;
        best_p = loo.p_world;
      }
    }
    if (best < 0) break;
    active[best] = 0;
    ++n_rejected;
    p = best_p;
  }
  if (!have) return first;
  sol = last;
  p = sol.p_world;
  r = all_residuals(problem, opts, p);

  // M-estimation on the accepted pairs: IRLS on u / scale with the scale fixed from the MAD of
  // the residuals at the start (robust.hpp), converged on a step tied to sigma or a flat
  // robust cost.
  double scale = 1.0;
  const int ma = count(used);
  if (robust.mad_scale && ma > n) {
    std::vector<double> a;
    for (int k = 0; k < m; ++k)
      if (used[k]) a.push_back(std::abs(u(k)));
    std::nth_element(a.begin(), a.begin() + ma / 2, a.end());
    double med = a[static_cast<std::size_t>(ma / 2)];
    if (ma % 2 == 0) med = 0.5 * (med + *std::max_element(a.begin(), a.begin() + ma / 2));
    scale = std::max(1.0, kMadToSigma * med * std::sqrt(static_cast<double>(ma) / (ma - n)));
  }
  const double min_sd = sd.minCoeff();
  const double step_tol = std::max(opts.step_tolerance_m, kIrlsStepFraction * min_sd);
  const auto robust_cost = [&]() {
    double c = 0;
    for (int k = 0; k < m; ++k)
      if (used[k]) c += loss_rho(robust.loss, u(k) / scale, robust.k);
    return c;
  };
  VecX w = VecX::Ones(m);
  bool converged = false;
  double cost = robust_cost();
  for (int round = 1; round <= robust.max_irls_iterations; ++round) {
    for (int k = 0; k < m; ++k)
      w(k) = used[k] ? std::max(loss_weight(robust.loss, u(k) / scale, robust.k), kMinIrlsWeight) : 1.0;
    const Result next = fit(used, w, &p);
    if (!usable(next.status)) {
      sol = next;
      break;
    }
    sol = next;
    const double moved = (sol.p_world - p).norm();
    p = sol.p_world;
    r = all_residuals(problem, opts, p);
    const double cost_new = robust_cost();
    const bool flat = std::abs(cost - cost_new) <= kIrlsCostRelTol * std::max(cost, 1.0);
    cost = cost_new;
    if (moved < step_tol || flat) {
      converged = true;
      break;
    }
  }

  Result out = sol;
  out.residuals_m = all_residuals(problem, opts, out.p_world);
  out.weights = VecX::Zero(m);
  out.rejected.clear();
  out.n_used = 0;
  for (int k = 0; k < m; ++k) {
    if (used[k]) {
      out.weights(k) = std::min(1.0, w(k));
      ++out.n_used;
    } else {
      out.rejected.push_back(k);
    }
  }
  if (usable(out.status)) {
    if (!converged) out.status = SolveStatus::kMaxIterations;
    // The consistency test on the unweighted whitened residuals of the accepted pairs.
    idx.clear();
    for (int k = 0; k < m; ++k)
      if (used[k]) idx.push_back(k);
    MatX Ca(ma, ma);
    VecX ra(ma);
    for (int i = 0; i < ma; ++i) {
      ra(i) = out.residuals_m(idx[i]);
      for (int j = 0; j < ma; ++j) Ca(i, j) = C(idx[i], idx[j]);
    }
    const double chi2 = ra.dot(Ca.ldlt().solve(ra));
    if (!(ma - n <= 0 || chi_square_sf(chi2, ma - n) >= 1.0 - robust.consistency_probability)) {
      out.status = SolveStatus::kInconsistent;
      out.cov.setZero();
    }
  }
  out.iterations = solves;
  return out;
}

}  // namespace uwb::solve
