// Robust TDoA: M-estimation by IRLS on normalised range-difference residuals, then residual gating
// with re-opening (robust.hpp). Each IRLS round is one solve_tdoa on the active pairs, so no least
// squares is written twice, and the rules mirror the range solver's (robust_range.cpp):
//
//  - normalised residual of pair k: u_k = r_k / sqrt(C_kk), its residual over its own standard
//    deviation. The residuals are not decorrelated first: a Cholesky-whitened component mixes
//    several pairs, so a weight on it would not belong to one measurement (an outlier in pair j
//    would down-weight every component after j). The correlation is kept instead in how the
//    weights act: pair k's variance is inflated by 1 / w_k in the full covariance,
//    C_w = S C S with S = diag(w^-1/2), and the round solves with C_w (whitened by its Cholesky
//    factor). With uncorrelated pairs this is exactly IRLS with weights w_k / C_kk;
//  - start: solve_tdoa (from `initial` or the closed form). When that start fails the gate, the
//    leave-one-out solutions are tried too; the one with the lowest truncated-quadratic cost
//    becomes the start and its dropped pair starts rejected if it fails the gate there;
//  - weights from the loss (loss.hpp) at the current estimate, floored at kMinIrlsWeight so that
//    Tukey cannot zero the rank;
//  - after each round a rejected pair whose |u| < reopen_sigma re-enters, then the active pair
//    with the largest |u| > gate_sigma is rejected (one per round);
//  - at most max_rejected rejections, and never fewer than dim active pairs (dim + 1 when
//    max_rejected == -1, so one redundant pair is kept); a rejection that leaves the pair set
//    without enough independent differences is undone;
//  - stops when a round moves the estimate less than step_tolerance_m and changes no gate;
//    kMaxIterations after max_irls_iterations rounds otherwise.
// Result: iterations = IRLS rounds, weights = final loss weights (0 for rejected), residuals for
// every pair (input order) at the final estimate, cov and cost from the final weighted solve.
// An outlier on the reference anchor's time of arrival enters every pair that uses it and cannot
// be told from the tag's position by one epoch of reference pairs; it needs other pair sets.
#include <algorithm>
#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/solve/loss.hpp"
#include "uwb/solve/robust.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::solve {
namespace {

/// Smallest IRLS weight of an active pair (keeps the normal matrix full rank under Tukey).
constexpr double kMinIrlsWeight = 1e-6;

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
  if (!usable(sol.status)) return sol;

  const int m = static_cast<int>(problem.pairs.size());
  const int n = opts.dim;
  const MatX C = tdoa_covariance(problem);
  const VecX sd = C.diagonal().cwiseMax(0.0).cwiseSqrt();
  const int floor_keep = n + (robust.max_rejected == -1 ? 1 : 0);
  int max_rej = std::max(0, m - floor_keep);
  if (robust.max_rejected >= 0) max_rej = std::min(max_rej, robust.max_rejected);

  std::vector<char> active(m, 1);
  VecX w = VecX::Ones(m);
  Vec3 p = sol.p_world;
  VecX r = all_residuals(problem, opts, p);
  const auto u = [&](int k) { return sd(k) > 0 ? r(k) / sd(k) : 0.0; };
  // Start selection scores with a truncated quadratic, sum min(u^2, gate^2), whatever the loss:
  // it counts an outlier once, where a convex loss can prefer spreading one outlier over several
  // pairs when the geometry is weak in one direction (z above a nearly flat anchor set).
  const auto robust_cost = [&]() {
    double c = 0;
    for (int k = 0; k < m; ++k) c += std::min(u(k) * u(k), robust.gate_sigma * robust.gate_sigma);
    return c;
  };

  TdoaProblem sub;
  sub.anchors = problem.anchors;
  sub.anchor_sigma_m = problem.anchor_sigma_m;
  std::vector<int> idx;

  // Least squares absorbs a large outlier (here the leverage of one pair can move the estimate by
  // more than the outlier's own residual), and IRLS from there may keep it. When the LS start has
  // a residual beyond the gate, the leave-one-out solutions are also tried as starts and the one
  // with the lowest truncated cost over all pairs is kept (m extra solves, only on suspect epochs).
  int n_rejected = 0;
  double max_u = 0;
  for (int k = 0; k < m; ++k) max_u = std::max(max_u, std::abs(u(k)));
  if (max_u > robust.gate_sigma && m - 1 >= floor_keep && max_rej > 0) {
    double best = robust_cost();
    Vec3 best_p = p;
    int best_drop = -1;
    for (int drop = 0; drop < m; ++drop) {
      sub.pairs.clear();
      idx.clear();
      for (int k = 0; k < m; ++k)
        if (k != drop) {
          sub.pairs.push_back(problem.pairs[k]);
          idx.push_back(k);
        }
      MatX Cs(m - 1, m - 1);
      for (int i = 0; i < m - 1; ++i)
        for (int j = 0; j < m - 1; ++j) Cs(i, j) = C(idx[i], idx[j]);
      sub.covariance = std::move(Cs);
      // Each from its own closed form: started from the LS point it could stay in the LS basin.
      const Result loo = solve_tdoa(sub, opts);
      if (!usable(loo.status)) continue;
      r = all_residuals(problem, opts, loo.p_world);
      const double c = robust_cost();
      if (c < best) {
        best = c;
        best_p = loo.p_world;
        best_drop = drop;
      }
    }
    p = best_p;
    r = all_residuals(problem, opts, p);
    // A convex loss (Huber) would pull back towards the outlier of a high-leverage pair, so the
    // dropped pair starts rejected when it fails the gate against that start; re-opening below
    // lets it back in if the estimate later explains it.
    if (best_drop >= 0 && std::abs(u(best_drop)) > robust.gate_sigma) {
      active[best_drop] = 0;
      ++n_rejected;
    }
  }
  Result last = sol;  // the last usable weighted solve
  std::vector<char> last_active = active;
  VecX last_w = w;
  int rounds = 0;
  bool converged = false;
  for (int round = 1; round <= robust.max_irls_iterations; ++round) {
    rounds = round;
    for (int k = 0; k < m; ++k)
      w(k) = active[k] ? std::max(loss_weight(robust.loss, u(k), robust.k), kMinIrlsWeight) : 0.0;
    idx.clear();
    for (int k = 0; k < m; ++k)
      if (active[k]) idx.push_back(k);
    const int ma = static_cast<int>(idx.size());
    sub.pairs.resize(ma);
    MatX Cw(ma, ma);
    for (int i = 0; i < ma; ++i) {
      sub.pairs[i] = problem.pairs[idx[i]];
      for (int j = 0; j < ma; ++j)
        Cw(i, j) = C(idx[i], idx[j]) / std::sqrt(w(idx[i]) * w(idx[j]));
    }
    sub.covariance = std::move(Cw);
    sol = solve_tdoa(sub, opts, &p);
    if (!usable(sol.status)) {
      // The last rejection left too little: undo it and stop with the previous solve.
      sol = last;
      active = last_active;
      w = last_w;
      break;
    }
    last = sol;
    last_active = active;
    last_w = w;
    const double moved = (sol.p_world - p).norm();
    p = sol.p_world;
    r = all_residuals(problem, opts, p);
    bool changed = false;
    for (int k = 0; k < m; ++k)
      if (!active[k] && std::abs(u(k)) < robust.reopen_sigma) {
        active[k] = 1;
        --n_rejected;
        changed = true;
      }
    if (n_rejected < max_rej) {
      int worst = -1;
      double worst_u = robust.gate_sigma;
      for (int k = 0; k < m; ++k)
        if (active[k] && std::abs(u(k)) > worst_u) {
          worst_u = std::abs(u(k));
          worst = k;
        }
      if (worst >= 0) {
        active[worst] = 0;
        ++n_rejected;
        changed = true;
      }
    }
    if (!changed && moved < opts.step_tolerance_m) {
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
    if (last_active[k]) {
      out.weights(k) = std::min(1.0, last_w(k));
      ++out.n_used;
    } else {
      out.rejected.push_back(k);
    }
  }
  if (!converged && usable(out.status)) out.status = SolveStatus::kMaxIterations;
  out.iterations = rounds;
  return out;
}

}  // namespace uwb::solve
