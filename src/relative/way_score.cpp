// Scoring WAY's maps against the truth (relative/way_score.hpp).
#include "uwb/relative/way_score.hpp"

#include <algorithm>
#include <cmath>

#include "uwb/core/check.hpp"

namespace uwb::relative {
namespace {

// Sums of one node's errors; turned into a WayNodeError at the end.
struct ErrorSum {
  double sum2 = 0, sum = 0, max = 0, def_sum2 = 0;
  int n = 0, def_n = 0;
  void add(double e) {
    sum2 += e * e;
    sum += e;
    max = std::max(max, e);
    ++n;
  }
  WayNodeError result() const {
    WayNodeError r;
    r.epochs = n;
    r.rms_m = n ? std::sqrt(sum2 / n) : 0.0;
    r.mean_m = n ? sum / n : 0.0;
    r.max_m = max;
    r.frame_as_defined_rms_m = def_n ? std::sqrt(def_sum2 / def_n) : 0.0;
    return r;
  }
};

}  // namespace

Turn turn_indicator(const Vec2& p0, const Vec2& p1, const Vec2& p2, double min_turn_rad) {
  const double beta_rad = turn_angle_rad(p0, p1, p2);
  if (!(std::abs(beta_rad) >= min_turn_rad)) return Turn::kUnknown;
  return beta_rad > 0 ? Turn::kCounterClockwise : Turn::kClockwise;
}

void WayTruthTrack::add(int epoch, const Vec2& p_site) {
  UWB_CHECK(epoch >= 0, "WayTruthTrack: epoch must be >= 0");
  const auto e = static_cast<std::size_t>(epoch);
  if (sum_.size() <= e) {
    sum_.resize(e + 1, Vec2::Zero());
    n_.resize(e + 1, 0);
  }
  sum_[e] += p_site;
  ++n_[e];
}

std::optional<Vec2> WayTruthTrack::at(int epoch) const {
  const auto e = static_cast<std::size_t>(epoch);
  if (epoch < 0 || e >= n_.size() || n_[e] == 0) return std::nullopt;
  return Vec2(sum_[e] / n_[e]);
}

std::vector<std::optional<Vec2>> WayTruthTrack::means(int n_epochs) const {
  std::vector<std::optional<Vec2>> out;
  out.reserve(static_cast<std::size_t>(std::max(n_epochs, 0)));
  for (int e = 0; e < n_epochs; ++e) out.push_back(at(e));
  return out;
}

WayScore score_way(const std::vector<WayEpoch>& outs,
                   const std::vector<std::optional<Vec2>>& p0_site,
                   const std::vector<Vec2>& p_static_site) {
  UWB_CHECK(p0_site.size() == outs.size(), "score_way: one node-0 truth per epoch");
  const int n = static_cast<int>(p_static_site.size());
  UWB_CHECK(n >= 2, "score_way: needs the truth of n >= 2 nodes");
  const int n_epochs = static_cast<int>(outs.size());
  const auto truth0 = [&](int e) -> Vec2 {
    const auto& p = p0_site[static_cast<std::size_t>(e)];
    return p ? *p : Vec2::Zero();
  };
  WayScore s;
  s.epochs.total = n_epochs;
  for (int e = 0; e < n_epochs; ++e) {
    const WayEpoch& o = outs[static_cast<std::size_t>(e)];
    if (s.origin_epoch < 0 && !o.located.empty() && o.located[0]) s.origin_epoch = e;
    if (s.heading_epoch < 0 && o.heading_fixed) s.heading_epoch = e;
    if (s.flip_epoch < 0 && o.flip_resolved) s.flip_epoch = e;
    switch (o.status) {
      case SolveStatus::kOk:
      case SolveStatus::kMaxIterations: ++s.epochs.ok; break;
      case SolveStatus::kDegenerateGeometry: ++s.epochs.degenerate; break;
      case SolveStatus::kTooFewMeasurements: ++s.epochs.too_few; break;
      case SolveStatus::kNotRigid: ++s.epochs.not_rigid; break;
      case SolveStatus::kAmbiguousFlip: ++s.epochs.ambiguous_flip; break;
      default: ++s.epochs.other;
    }
  }

  // The evaluation fit: static nodes' truth onto the mean of their estimates over the usable
  // epochs (all in the final frame once the flip is fixed).
  Points<2> est_mean = Points<2>::Zero(2, n - 1), tru(2, n - 1);
  VecX wts = VecX::Zero(n - 1);
  for (const WayEpoch& o : outs)
    if (usable(o.status))
      for (int i = 1; i < n; ++i)
        if (o.located[static_cast<std::size_t>(i)]) {
          est_mean.col(i - 1) += o.p_node0.col(i);
          wts(i - 1) += 1;
        }
  for (int i = 1; i < n; ++i) {
    if (wts(i - 1) > 0) est_mean.col(i - 1) /= wts(i - 1);
    tru.col(i - 1) = p_static_site[static_cast<std::size_t>(i)];
  }
  if (s.epochs.ok > 0) {
    const auto al = align_procrustes<2>(tru, est_mean, wts);
    ProcrustesOptions refl;
    refl.allow_reflection = true;
    const auto any = align_procrustes<2>(tru, est_mean, wts, refl);
    s.have_fit = al.status == SolveStatus::kOk;
    if (s.have_fit) {
      s.frame_T_site = al.dst_T_src;
      s.fit_rms_m = al.rms_m;
    }
    s.flip_correct = any.status == SolveStatus::kOk && !any.dst_T_src.reflection();
  }

  // The frame exactly as Way defines it: origin at node 0's truth at its first located epoch,
  // x-axis along its first true step.
  bool have_def = s.origin_epoch >= 0 && s.heading_epoch >= 0;
  Mat2 def_R = Mat2::Identity();
  Vec2 def_o = Vec2::Zero();
  if (have_def) {
    def_o = truth0(s.origin_epoch);
    const Vec2 step = truth0(s.heading_epoch) - def_o;
    have_def = step.norm() > 0;
    const Vec2 x = step.normalized();
    def_R << x.x(), x.y(), -x.y(), x.x();
  }

  std::vector<ErrorSum> err(static_cast<std::size_t>(n));
  s.truth_frame.reserve(outs.size());
  s.error_m.reserve(outs.size());
  for (int e = 0; e < n_epochs; ++e) {
    const WayEpoch& o = outs[static_cast<std::size_t>(e)];
    Points<2> tf(2, n);
    std::vector<double> er_row(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      const bool loc = o.located.size() == static_cast<std::size_t>(n) &&
                       o.located[static_cast<std::size_t>(i)];
      const Vec2 tr_site = i == 0 ? truth0(e) : p_static_site[static_cast<std::size_t>(i)];
      const Vec2 tr = s.frame_T_site.apply(tr_site);
      tf.col(i) = tr;
      const Vec2 p = o.p_node0.cols() == n ? Vec2(o.p_node0.col(i)) : Vec2::Zero();
      const double er = (p - tr).norm();
      if (usable(o.status) && loc && s.have_fit) {
        ErrorSum& es = err[static_cast<std::size_t>(i)];
        es.add(er);
        if (have_def) {
          const double d = (p - def_R * (tr_site - def_o)).norm();
          es.def_sum2 += d * d;
          ++es.def_n;
        }
      }
      er_row[static_cast<std::size_t>(i)] = loc && s.have_fit ? er : 0.0;
    }
    s.truth_frame.push_back(std::move(tf));
    s.error_m.push_back(std::move(er_row));
  }
  s.node.reserve(static_cast<std::size_t>(n));
  double static_sum2 = 0;
  int static_n = 0;
  for (int i = 0; i < n; ++i) {
    s.node.push_back(err[static_cast<std::size_t>(i)].result());
    if (i > 0) {
      static_sum2 += err[static_cast<std::size_t>(i)].sum2;
      static_n += err[static_cast<std::size_t>(i)].n;
    }
  }
  s.static_rms_m = static_n ? std::sqrt(static_sum2 / static_n) : 0.0;

  // Node 0's path as the last epoch gives it (re-expressed in the final frame).
  ErrorSum path_err;
  if (!outs.empty() && outs.back().flip_resolved) {
    const WayEpoch& last = outs.back();
    for (std::size_t k = 0; k < last.path.size(); ++k) {
      const int e = last.path_epoch[k];
      const Vec2 tr = s.frame_T_site.apply(truth0(e));
      s.path_epoch.push_back(e);
      s.path.push_back(last.path[k]);
      s.path_truth.push_back(tr);
      s.path_error_m.push_back((last.path[k] - tr).norm());
      path_err.add(s.path_error_m.back());
    }
  }
  s.path_error = path_err.result();
  return s;
}

}  // namespace uwb::relative
