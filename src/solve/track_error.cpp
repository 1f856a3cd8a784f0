// Track error against interpolated truth (track_error.hpp).
#include "uwb/solve/track_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "uwb/core/check.hpp"
#include "uwb/core/chi_square.hpp"
#include "uwb/core/stats.hpp"

namespace uwb::solve {

bool interpolate_truth(std::span<const TruthRecord> truth, double t, Vec3& p_out, TruthEdge edge,
                       double max_gap_s) {
  if (truth.empty()) return false;
  // after = first sample with t_i > t; before = the one preceding it (t_i <= t).
  const auto after = std::upper_bound(truth.begin(), truth.end(), t,
                                      [](double v, const TruthRecord& r) { return v < r.t; });
  const auto as_vec = [](const TruthRecord& r) { return Vec3(r.x, r.y, r.z); };
  if (after == truth.begin() || after == truth.end()) {
    if (edge == TruthEdge::kDrop) return false;
    p_out = as_vec(after == truth.begin() ? truth.front() : truth.back());
    return true;
  }
  const TruthRecord& a = *(after - 1);
  const TruthRecord& b = *after;
  if (b.t - a.t > max_gap_s) return false;
  const double ratio = (t - a.t) / (b.t - a.t);
  p_out = as_vec(a) + ratio * (as_vec(b) - as_vec(a));
  return true;
}

double percentile(std::vector<double> v, double q) {
  UWB_CHECK(q >= 0 && q <= 100, "percentile: q must be in [0, 100]");
  return quantile(std::move(v), q / 100.0);
}

ErrorStats error_stats(const std::vector<double>& err) {
  ErrorStats s;
  s.n = err.size();
  if (err.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double e : err) {
    sum += e;
    sum2 += e * e;
    s.max = std::max(s.max, e);
  }
  const double n = static_cast<double>(err.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum2 / n);
  s.median = percentile(err, 50);
  s.p90 = percentile(err, 90);
  s.p95 = percentile(err, 95);
  return s;
}

TrackError track_error(std::span<const TruthRecord> truth, std::span<const PositionRecord> est,
                       const TrackErrorOptions& opts) {
  for (std::size_t i = 1; i < truth.size(); ++i)
    UWB_CHECK(truth[i].t >= truth[i - 1].t, "track_error: truth must be sorted by time");
  TrackError out;
  for (std::size_t i = 0; i < est.size(); ++i) {
    Vec3 p;
    if (!interpolate_truth(truth, est[i].t, p, opts.edge, opts.max_truth_gap_s)) {
      ++out.n_dropped;
      continue;
    }
    p.z() += opts.truth_z_offset_m;
    const Vec3 e(est[i].x - p.x(), est[i].y - p.y(), est[i].z - p.z());
    out.t.push_back(est[i].t);
    out.index.push_back(i);
    out.truth.push_back(p);
    out.err_2d_m.push_back(e.head<2>().norm());
    out.err_3d_m.push_back(e.norm());
  }
  out.stats_2d = error_stats(out.err_2d_m);
  out.stats_3d = error_stats(out.err_3d_m);
  return out;
}

HeldTrackError held_track_error(std::span<const TruthRecord> truth,
                                std::span<const PositionRecord> est, std::span<const double> instants,
                                const TrackErrorOptions& opts, double long_hold_s) {
  for (std::size_t i = 1; i < truth.size(); ++i)
    UWB_CHECK(truth[i].t >= truth[i - 1].t, "held_track_error: truth must be sorted by time");
  for (std::size_t i = 1; i < est.size(); ++i)
    UWB_CHECK(est[i].t >= est[i - 1].t, "held_track_error: estimates must be sorted by time");
  UWB_CHECK(long_hold_s >= 0, "held_track_error: long_hold_s must be >= 0");
  HeldTrackError out;
  out.n_instants = instants.size();
  out.long_hold_s = long_hold_s;
  TrackError& e = out.err;
  for (const double t : instants) {
    // Latest estimate with est.t <= t: the one before the first with est.t > t.
    const auto after = std::upper_bound(est.begin(), est.end(), t,
                                        [](double v, const PositionRecord& r) { return v < r.t; });
    if (after == est.begin()) {
      ++out.n_missing;
      continue;
    }
    const auto k = static_cast<std::size_t>(after - est.begin()) - 1;
    Vec3 p;
    if (!interpolate_truth(truth, t, p, opts.edge, opts.max_truth_gap_s)) {
      ++e.n_dropped;
      continue;
    }
    p.z() += opts.truth_z_offset_m;
    const PositionRecord& r = est[k];
    const Vec3 d(r.x - p.x(), r.y - p.y(), r.z - p.z());
    e.t.push_back(t);
    e.index.push_back(k);
    e.truth.push_back(p);
    e.err_2d_m.push_back(d.head<2>().norm());
    e.err_3d_m.push_back(d.norm());
    out.hold_s.push_back(t - r.t);
    if (t - r.t > long_hold_s) ++out.n_held_long;
  }
  e.stats_2d = error_stats(e.err_2d_m);
  e.stats_3d = error_stats(e.err_3d_m);
  return out;
}

namespace {
template <int D>
double nees_of(const Vec3& err_m, const Mat3& cov) {
  const Eigen::Matrix<double, D, D> p = cov.topLeftCorner<D, D>();
  const Eigen::Matrix<double, D, 1> e = err_m.head<D>();
  const Eigen::LLT<Eigen::Matrix<double, D, D>> llt(p);
  if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().minCoeff() > 0))
    return std::numeric_limits<double>::infinity();
  const double v = e.dot(llt.solve(e));
  return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
}
}  // namespace

double position_nees(const Vec3& err_m, const Mat3& cov, int dim) {
  UWB_CHECK(dim >= 1 && dim <= 3, "position_nees: dim must be 1, 2 or 3");
  if (dim == 1) return nees_of<1>(err_m, cov);
  return dim == 2 ? nees_of<2>(err_m, cov) : nees_of<3>(err_m, cov);
}


NeesStats nees_stats(std::span<const double> nees, int dim, double prob) {
  UWB_CHECK(dim >= 1 && dim <= 3, "nees_stats: dim must be 1, 2 or 3");
  UWB_CHECK(prob > 0 && prob < 1, "nees_stats: prob must be in (0, 1)");
  NeesStats s;
  s.threshold = chi_square_quantile(prob, dim);
  s.n = nees.size();
  if (nees.empty()) return s;
  double sum = 0;
  std::size_t above = 0;
  for (double v : nees) {
    sum += v;
    above += v > s.threshold;
  }
  s.mean = sum / static_cast<double>(s.n);
  s.outside = static_cast<double>(above) / static_cast<double>(s.n);
  s.median = percentile(std::vector<double>(nees.begin(), nees.end()), 50);
  return s;
}

NeesStats nees_2d_stats(std::span<const TruthRecord> truth, std::span<const PositionRecord> est,
                        const TrackErrorOptions& opts, std::vector<double>* per_estimate) {
  const TrackError te = track_error(truth, est, opts);
  std::vector<double> v;
  v.reserve(te.index.size());
  for (std::size_t k = 0; k < te.index.size(); ++k) {
    const PositionRecord& r = est[te.index[k]];
    v.push_back(position_nees(Vec3(r.x, r.y, r.z) - te.truth[k], unpack_cov(r.cov), 2));
  }
  if (per_estimate) per_estimate->insert(per_estimate->end(), v.begin(), v.end());
  return nees_stats(v, 2);
}

}  // namespace uwb::solve
