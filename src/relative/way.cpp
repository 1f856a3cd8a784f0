// WAY pipeline, thesis section 2.2.2 (way.hpp): per-epoch map (classical MDS or SMACOF), centred
// on node 0, aligned on the static nodes with the reflection allowed (2.11), node 0's frame
// fixed by its first step and, through Corollary 2, by its first observable turn.
#include "uwb/relative/way.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "uwb/core/check.hpp"
#include "uwb/relative/procrustes.hpp"

namespace uwb::relative {

std::string WayOptions::validate() const {
  if (std::string e = smacof.validate(); !e.empty()) {
    std::string out = "smacof.";
    out += e;
    return out;
  }
  if (!(flip.min_step_m > 0)) return "flip.min_step_m: must be > 0";
  if (!(flip.min_turn_rad >= 0 && flip.min_turn_rad < 3.14159))
    return "flip.min_turn_rad: must be in [0, pi)";
  if (!(min_spread_ratio >= 0 && min_spread_ratio < 1))
    return "min_spread_ratio: must be in [0, 1)";
  return {};
}

namespace {

// sqrt of the ratio of the smaller to the larger eigenvalue of the centred scatter: the width
// of the point set relative to its length (0 for collinear points).
double spread_ratio(const Points<2>& p) {
  if (p.cols() < 2) return 0;
  const Points<2> c = p.colwise() - p.rowwise().mean();
  Eigen::SelfAdjointEigenSolver<Mat2> es(c * c.transpose());
  const double top = es.eigenvalues()(1);
  if (!(top > 0)) return 0;
  return std::sqrt(std::max(0.0, es.eigenvalues()(0)) / top);
}

}  // namespace

Way::Way(int n_nodes, const WayOptions& opts) : n_(n_nodes), opts_(opts) {
  UWB_CHECK(n_nodes >= 4, "Way: needs at least 4 nodes");
  UWB_CHECK(opts.validate().empty(), "Way: invalid WayOptions");
  ref_w_ = Points<2>::Zero(2, n_);
  ref_count_.assign(static_cast<std::size_t>(n_), 0);
  last_w_ = Points<2>::Zero(2, n_);
  last_located_.assign(static_cast<std::size_t>(n_), false);
}

WayEpoch Way::output(SolveStatus status) const {
  WayEpoch out;
  out.status = status;
  out.p_node0 = Points<2>::Zero(2, n_);
  out.located = last_located_;
  for (int i = 0; i < n_; ++i)
    if (last_located_[static_cast<std::size_t>(i)]) out.p_node0.col(i) = out_R_w_ * last_w_.col(i);
  out.path.reserve(path_w_.size());
  for (const Vec2& p : path_w_) out.path.push_back(out_R_w_ * p);
  out.path_epoch = path_epoch_;
  out.heading_fixed = heading_fixed_;
  out.flip_resolved = flip_resolved_;
  out.flip_applied = flip_applied_;
  out.stress = last_stress_;
  out.align_rms_m = last_align_rms_;
  out.iterations = last_iterations_;
  return out;
}

WayEpoch Way::push(const WayInput& in) {
  const int e = epoch_++;
  const int n = n_;
  UWB_CHECK(in.range_m.rows() == n && in.range_m.cols() == n, "Way::push: range_m must be n x n");
  UWB_CHECK(in.weight.size() == 0 || (in.weight.rows() == n && in.weight.cols() == n),
            "Way::push: weight must be empty or n x n");
  UWB_CHECK(in.node_ok.empty() || static_cast<int>(in.node_ok.size()) == n,
            "Way::push: node_ok must be empty or of size n");
  last_located_.assign(static_cast<std::size_t>(n), false);
  last_w_.setZero();
  last_stress_ = 0;
  last_align_rms_ = 0;
  last_iterations_ = 0;

  // Links: present when both directions have a positive weight and both nodes are up; the
  // range is the mean of the two directions (a two-way range may be reported by both ends).
  std::vector<bool> active(static_cast<std::size_t>(n), true);
  if (!in.node_ok.empty()) active = in.node_ok;
  MatX w = MatX::Zero(n, n);
  MatX r = MatX::Zero(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) {
      const double wij = in.weight.size() == 0 ? 1.0 : in.weight(i, j);
      const double wji = in.weight.size() == 0 ? 1.0 : in.weight(j, i);
      if (!std::isfinite(wij) || !std::isfinite(wji) || wij < 0 || wji < 0)
        return output(SolveStatus::kInvalidInput);
      if (!(wij > 0 && wji > 0)) continue;
      if (!active[static_cast<std::size_t>(i)] || !active[static_cast<std::size_t>(j)]) continue;
      const double rij = in.range_m(i, j);
      const double rji = in.range_m(j, i);
      if (!std::isfinite(rij) || !std::isfinite(rji)) return output(SolveStatus::kInvalidInput);
      w(i, j) = w(j, i) = 0.5 * (wij + wji);
      r(i, j) = r(j, i) = std::max(0.0, 0.5 * (rij + rji));  // a negative range: 0
    }
  // Prune nodes that a map cannot place uniquely (fewer than 3 links among the active nodes,
  // unless linked to all of them), until none is left.
  for (bool changed = true; changed;) {
    changed = false;
    int n_active = 0;
    for (bool a : active) n_active += a ? 1 : 0;
    for (int i = 0; i < n; ++i) {
      if (!active[static_cast<std::size_t>(i)]) continue;
      int deg = 0;
      for (int j = 0; j < n; ++j)
        if (j != i && active[static_cast<std::size_t>(j)] && w(i, j) > 0) ++deg;
      if (deg < std::min(3, n_active - 1)) {
        active[static_cast<std::size_t>(i)] = false;
        changed = true;
      }
    }
  }
  std::vector<int> idx;
  for (int i = 0; i < n; ++i)
    if (active[static_cast<std::size_t>(i)]) idx.push_back(i);
  const int m = static_cast<int>(idx.size());
  if (!active[0] || m < 4) return output(SolveStatus::kTooFewMeasurements);

  // (1) this epoch's map, eqs. (2.3)-(2.7), or SMACOF on the present links.
  MatX rs(m, m), ws(m, m);
  bool complete = true;
  for (int b = 0; b < m; ++b)
    for (int a = 0; a < m; ++a) {
      rs(a, b) = r(idx[static_cast<std::size_t>(a)], idx[static_cast<std::size_t>(b)]);
      ws(a, b) = w(idx[static_cast<std::size_t>(a)], idx[static_cast<std::size_t>(b)]);
      if (a != b && !(ws(a, b) > 0)) complete = false;
    }
  Embedding<2> map;
  if (complete && !opts_.refine_complete)
    map = classical_mds<2>(rs.cwiseProduct(rs), opts_.smacof.classical);
  else
    map = smacof<2>(rs, complete ? MatX() : ws, opts_.smacof);
  // With missing links, also start from the previous epochs' map (the static nodes' reference
  // and node 0's last position) and keep the lower stress.
  if (!complete && usable(map.status) && started_) {
    Points<2> warm(2, m);
    bool have = true;
    for (int a = 0; a < m && have; ++a) {
      const int i = idx[static_cast<std::size_t>(a)];
      if (i == 0)
        warm.col(a) = path_w_.back();
      else if (ref_count_[static_cast<std::size_t>(i)] > 0)
        warm.col(a) = ref_w_.col(i);
      else
        have = false;
    }
    if (have) {
      const Embedding<2> w2 = smacof<2>(rs, ws, opts_.smacof, &warm);
      if (usable(w2.status) && w2.stress < map.stress) {
        const int total = map.iterations + w2.iterations;
        map = w2;
        map.iterations = total;
      }
    }
  }
  last_stress_ = map.stress;
  last_iterations_ = map.iterations;
  if (!usable(map.status)) return output(map.status);
  if (spread_ratio(map.points) < opts_.min_spread_ratio)
    return output(SolveStatus::kDegenerateGeometry);

  // (2) centred on node 0: P_k = P^k - p_{0,k}.
  Points<2> p = map.points.colwise() - map.points.col(0);

  // (3) aligned on the static nodes (2.11), reflection allowed.
  if (started_) {
    std::vector<int> common;
    for (int a = 1; a < m; ++a)
      if (ref_count_[static_cast<std::size_t>(idx[static_cast<std::size_t>(a)])] > 0)
        common.push_back(a);
    const int c = static_cast<int>(common.size());
    if (c < 3) return output(SolveStatus::kTooFewMeasurements);
    Points<2> src(2, c), dst(2, c);
    for (int k = 0; k < c; ++k) {
      const int a = common[static_cast<std::size_t>(k)];
      src.col(k) = p.col(a);
      dst.col(k) = ref_w_.col(idx[static_cast<std::size_t>(a)]);
    }
    if (spread_ratio(dst) < opts_.min_spread_ratio || spread_ratio(src) < opts_.min_spread_ratio)
      return output(SolveStatus::kDegenerateGeometry);
    ProcrustesOptions po;
    po.allow_reflection = true;
    const Alignment<2> al = align_procrustes<2>(src, dst, VecX(), po);
    if (al.status != SolveStatus::kOk) return output(al.status);
    p = al.dst_T_src.apply(p);
    last_align_rms_ = al.rms_m;
  }
  started_ = true;
  for (int a = 0; a < m; ++a) {
    const int i = idx[static_cast<std::size_t>(a)];
    last_w_.col(i) = p.col(a);
    last_located_[static_cast<std::size_t>(i)] = true;
    if (i == 0) continue;
    int& cnt = ref_count_[static_cast<std::size_t>(i)];  // running mean of a static node
    ++cnt;
    ref_w_.col(i) += (p.col(a) - ref_w_.col(i)) / cnt;
  }
  path_w_.push_back(p.col(0));
  path_epoch_.push_back(e);

  // (4a) the frame's x-axis: node 0's first step of at least min_step_m.
  if (!heading_fixed_) {
    const Vec2 step = path_w_.back() - path_w_.front();
    if (step.norm() >= opts_.flip.min_step_m) {
      const double phi = std::atan2(step.y(), step.x());
      out_R_w_ << std::cos(phi), std::sin(phi), -std::sin(phi), std::cos(phi);
      heading_fixed_ = true;
    }
  }
  // (4b) Corollary 2: the turn at the previous epoch, between its step in and its step out.
  const std::size_t np = path_w_.size();
  if (heading_fixed_ && !flip_resolved_ && in.turn != Turn::kUnknown && np >= 3 &&
      path_epoch_[np - 3] == e - 2 && path_epoch_[np - 2] == e - 1) {
    const FlipDecision d =
        decide_flip(path_w_[np - 3], path_w_[np - 2], path_w_[np - 1], in.turn, opts_.flip);
    if (d.status == SolveStatus::kOk) {
      flip_resolved_ = true;
      flip_applied_ = d.flip;
      if (d.flip) out_R_w_.row(1) = -out_R_w_.row(1);
    }
  }
  return output(flip_resolved_ ? map.status : SolveStatus::kAmbiguousFlip);
}

}  // namespace uwb::relative
