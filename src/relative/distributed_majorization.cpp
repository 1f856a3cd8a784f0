// The swarm's distributed majorization, thesis eqs. (3.28)-(3.31), and its centralised
// reference (distributed_majorization.hpp).
#include "uwb/relative/distributed_majorization.hpp"

#include <cmath>

#include <Eigen/Cholesky>

#include "uwb/core/check.hpp"

namespace uwb::relative {

std::string SwarmOptions::validate() const {
  if (!(delta >= 0)) return "delta: must be >= 0";
  if (max_iterations < 1) return "max_iterations: must be >= 1";
  return {};
}

namespace {

template <int D>
void check_shapes(const SwarmProblem<D>& pb) {
  const Eigen::Index q = pb.prior.cols();
  UWB_CHECK(pb.range_m.rows() == q && pb.range_m.cols() == q, "swarm: range_m must be q x q");
  UWB_CHECK(pb.weight.rows() == q && pb.weight.cols() == q, "swarm: weight must be q x q");
  UWB_CHECK(static_cast<Eigen::Index>(pb.moving.size()) == q, "swarm: moving must have q flags");
  UWB_CHECK(pb.gamma.size() == q, "swarm: gamma must have q entries");
}

// The link factor of (3.28): w_ij towards a moving agent, 2 w_ij towards a hovering one.
template <int D>
double link_factor(const SwarmProblem<D>& pb, int i, int j) {
  if (j == i) return 0;
  const double w = pb.weight(i, j);
  if (!(w > 0)) return 0;
  return pb.moving[static_cast<std::size_t>(j)] ? w : 2 * w;
}

// The measured range r_ij; a negative one (noise on a short link) counts as 0.
template <int D>
double range(const SwarmProblem<D>& pb, int i, int j) {
  return std::max(0.0, pb.range_m(i, j));
}

// kInvalidInput / kTooFewMeasurements checks; kOk when the problem can be solved.
template <int D>
SolveStatus check_values(const SwarmProblem<D>& pb) {
  const int q = static_cast<int>(pb.prior.cols());
  if (!pb.prior.allFinite() || !pb.gamma.allFinite() || (pb.gamma.array() < 0).any())
    return SolveStatus::kInvalidInput;
  for (int i = 0; i < q; ++i) {
    double links = 0;
    for (int j = 0; j < q; ++j) {
      if (j == i) continue;
      const double w = pb.weight(i, j);
      if (!std::isfinite(w) || w < 0) return SolveStatus::kInvalidInput;
      if (w > 0 && !std::isfinite(pb.range_m(i, j))) return SolveStatus::kInvalidInput;
      links += w;
    }
    if (pb.moving[static_cast<std::size_t>(i)] && !(links > 0) && !(pb.gamma(i) > 0))
      return SolveStatus::kTooFewMeasurements;
  }
  return SolveStatus::kOk;
}

template <int D>
SwarmResult<D> empty_result(const SwarmProblem<D>& pb, SolveStatus s) {
  const int q = static_cast<int>(pb.prior.cols());
  SwarmResult<D> out;
  out.points = pb.prior.allFinite() ? pb.prior : Points<D>::Zero(D, q);
  out.cost = VecX::Zero(q);
  out.accumulated_cost = VecX::Zero(q);
  out.iterations.assign(static_cast<std::size_t>(q), 0);
  out.status = s;
  return out;
}

}  // namespace

template <int D>
double agent_cost(int i, const SwarmProblem<D>& pb, const Points<D>& x) {
  check_shapes(pb);
  const int q = static_cast<int>(x.cols());
  double s = pb.gamma(i) * (x.col(i) - pb.prior.col(i)).squaredNorm();
  for (int j = 0; j < q; ++j) {
    const double c = link_factor(pb, i, j);
    if (c == 0) continue;
    const double e = range(pb, i, j) - (x.col(i) - x.col(j)).norm();
    s += c * e * e;
  }
  return s;
}

template <int D>
VecD<D> agent_update(int i, const SwarmProblem<D>& pb, const Points<D>& x) {
  check_shapes(pb);
  const int q = static_cast<int>(x.cols());
  double a = pb.gamma(i);                           // (3.30)
  VecD<D> num = pb.gamma(i) * pb.prior.col(i);      // gamma_i p_i^(0)
  const VecD<D> xi = x.col(i);
  for (int j = 0; j < q; ++j) {
    const double c = link_factor(pb, i, j);
    if (c == 0) continue;
    const VecD<D> xj = x.col(j);
    const double d = (xi - xj).norm();
    const double ratio = d > 0 ? range(pb, i, j) / d : 0.0;
    // (3.31) column by column: X b_i = sum_j c_ij (x_j + r_ij / d_ij (x_i - x_j)).
    num += c * (xj + ratio * (xi - xj));
    a += c;
  }
  if (!(a > 0)) return xi;
  return num / a;  // (3.29)
}

template <int D>
SwarmResult<D> swarm_distributed(const SwarmProblem<D>& pb, const SwarmOptions& opts) {
  UWB_CHECK(opts.validate().empty(), "swarm_distributed: invalid SwarmOptions");
  check_shapes(pb);
  if (SolveStatus s = check_values(pb); s != SolveStatus::kOk) return empty_result(pb, s);
  const int q = static_cast<int>(pb.prior.cols());
  SwarmResult<D> out = empty_result(pb, SolveStatus::kOk);
  Points<D> x = pb.prior;      // the estimates every agent holds (exchanged each round)
  Points<D> next = x;
  std::vector<char> active(static_cast<std::size_t>(q), 0);
  int n_active = 0;
  for (int i = 0; i < q; ++i)
    if (pb.moving[static_cast<std::size_t>(i)]) {
      active[static_cast<std::size_t>(i)] = 1;
      ++n_active;
    }
  VecX prev = VecX::Zero(q);
  bool hit_limit = false;
  for (int k = 0; n_active > 0; ++k) {
    // Each active agent: its cost at the exchanged estimates, the stopping rule, its update.
    for (int i = 0; i < q; ++i) {
      if (!active[static_cast<std::size_t>(i)]) continue;
      const double s = agent_cost<D>(i, pb, x);
      out.cost(i) = s;
      out.accumulated_cost(i) += s;  // S_a,i^(k) = sum_{j <= k} S_i^(j)
      const bool steady = opts.rule == StopRule::kCostSteady
                              ? (k > 0 && std::abs(s - prev(i)) <= opts.delta)
                              : (k > 0 && s <= opts.delta);  // |S_a^(k) - S_a^(k-1)| = S^(k)
      prev(i) = s;
      int& its = out.iterations[static_cast<std::size_t>(i)];
      if (steady || its >= opts.max_iterations) {
        if (!steady) hit_limit = true;
        active[static_cast<std::size_t>(i)] = 0;
        --n_active;
        continue;
      }
      next.col(i) = agent_update<D>(i, pb, x);
      ++its;
    }
    x = next;  // exchange
    ++out.rounds;
  }
  out.points = x;
  if (!x.allFinite()) return empty_result(pb, SolveStatus::kDiverged);
  out.status = hit_limit ? SolveStatus::kMaxIterations : SolveStatus::kOk;
  return out;
}

template <int D>
double swarm_cost(const SwarmProblem<D>& pb, const Points<D>& x) {
  check_shapes(pb);
  const int q = static_cast<int>(x.cols());
  double f = 0;
  for (int i = 0; i < q; ++i) {
    if (!pb.moving[static_cast<std::size_t>(i)]) continue;
    f += pb.gamma(i) * (x.col(i) - pb.prior.col(i)).squaredNorm();
    for (int j = 0; j < q; ++j) {
      const double c = link_factor(pb, i, j);
      if (c == 0) continue;
      // Moving-moving links appear twice in this double loop: count each once.
      const bool both = pb.moving[static_cast<std::size_t>(j)];
      if (both && j < i) continue;
      const double e = range(pb, i, j) - (x.col(i) - x.col(j)).norm();
      f += c * e * e;
    }
  }
  return f;
}

template <int D>
SwarmResult<D> swarm_centralised(const SwarmProblem<D>& pb, int max_iterations, double rel_tol) {
  check_shapes(pb);
  UWB_CHECK(max_iterations >= 1 && rel_tol >= 0, "swarm_centralised: bad iteration settings");
  if (SolveStatus s = check_values(pb); s != SolveStatus::kOk) return empty_result(pb, s);
  const int q = static_cast<int>(pb.prior.cols());
  std::vector<int> mv;  // moving agents, in order
  for (int i = 0; i < q; ++i)
    if (pb.moving[static_cast<std::size_t>(i)]) mv.push_back(i);
  const int nm = static_cast<int>(mv.size());
  SwarmResult<D> out = empty_result(pb, SolveStatus::kOk);
  if (nm == 0) return out;
  // (V_MM + Gamma) X_M = (B(Z) Z)_M - V_MH X_H + Gamma P0_M, with c_ij the factors of F.
  MatX a = MatX::Zero(nm, nm);
  Eigen::Matrix<double, Eigen::Dynamic, D> fixed_rhs =
      Eigen::Matrix<double, Eigen::Dynamic, D>::Zero(nm, D);
  for (int u = 0; u < nm; ++u) {
    const int i = mv[static_cast<std::size_t>(u)];
    a(u, u) += pb.gamma(i);
    fixed_rhs.row(u) += pb.gamma(i) * pb.prior.col(i).transpose();
    for (int j = 0; j < q; ++j) {
      const double c = link_factor(pb, i, j);
      if (c == 0) continue;
      a(u, u) += c;
      if (pb.moving[static_cast<std::size_t>(j)]) {
        int v = 0;
        while (mv[static_cast<std::size_t>(v)] != j) ++v;
        a(u, v) -= c;
      } else {
        fixed_rhs.row(u) += c * pb.prior.col(j).transpose();  // -V_MH X_H
      }
    }
  }
  Eigen::LLT<MatX> llt(a);
  if (llt.info() != Eigen::Success) return empty_result(pb, SolveStatus::kTooFewMeasurements);
  Points<D> x = pb.prior;
  Eigen::Matrix<double, Eigen::Dynamic, D> rhs(nm, D);
  double prev = swarm_cost<D>(pb, x);
  int it = 0;
  bool converged = false;
  for (; it < max_iterations; ++it) {
    rhs = fixed_rhs;
    for (int u = 0; u < nm; ++u) {
      const int i = mv[static_cast<std::size_t>(u)];
      for (int j = 0; j < q; ++j) {
        const double c = link_factor(pb, i, j);
        if (c == 0) continue;
        const double d = (x.col(i) - x.col(j)).norm();
        if (d > 0) rhs.row(u) += (c * range(pb, i, j) / d) * (x.col(i) - x.col(j)).transpose();
      }
    }
    const Eigen::Matrix<double, Eigen::Dynamic, D> xm = llt.solve(rhs);
    for (int u = 0; u < nm; ++u) x.col(mv[static_cast<std::size_t>(u)]) = xm.row(u).transpose();
    const double f = swarm_cost<D>(pb, x);
    if (prev - f <= rel_tol * prev) {
      converged = true;
      ++it;
      break;
    }
    prev = f;
  }
  out.points = x;
  out.rounds = it;
  for (int u = 0; u < nm; ++u) {
    const int i = mv[static_cast<std::size_t>(u)];
    out.cost(i) = agent_cost<D>(i, pb, x);
    out.iterations[static_cast<std::size_t>(i)] = it;
  }
  if (!x.allFinite()) return empty_result(pb, SolveStatus::kDiverged);
  out.status = converged ? SolveStatus::kOk : SolveStatus::kMaxIterations;
  return out;
}

#define UWB_RELATIVE_SWARM(D)                                                           \
  template double agent_cost<D>(int, const SwarmProblem<D>&, const Points<D>&);         \
  template VecD<D> agent_update<D>(int, const SwarmProblem<D>&, const Points<D>&);      \
  template SwarmResult<D> swarm_distributed<D>(const SwarmProblem<D>&,                  \
                                               const SwarmOptions&);                    \
  template SwarmResult<D> swarm_centralised<D>(const SwarmProblem<D>&, int, double);    \
  template double swarm_cost<D>(const SwarmProblem<D>&, const Points<D>&);
UWB_RELATIVE_SWARM(2)
UWB_RELATIVE_SWARM(3)
#undef UWB_RELATIVE_SWARM

}  // namespace uwb::relative
