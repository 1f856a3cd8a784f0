// Scoring a run of many tags (track_score.hpp).
#include "uwb/solve/track_score.hpp"

namespace uwb::solve {

TagScore score_tag(std::span<const TruthRecord> truth, std::span<const PositionRecord> fixes,
                   const TagScoreOptions& opts) {
  TagScore s;
  s.err = track_error(truth, fixes, opts.error);
  s.fixes = fixes.size();
  const auto n = static_cast<double>(s.fixes);
  s.availability = opts.slots > 0 ? n / static_cast<double>(opts.slots) : 0;
  s.update_rate_hz = opts.duration_s > 0 ? n / opts.duration_s : 0;
  for (std::size_t i = 0; i < s.err.index.size(); ++i) {
    const PositionRecord& f = fixes[s.err.index[i]];
    const Vec3 e = Vec3(f.x, f.y, f.z) - s.err.truth[i];
    const Mat3 cov = unpack_cov(f.cov);
    const double q = position_nees(e, cov, 2);
    s.nees_2d.push_back(q);
    if (f.status != "ok") continue;
    s.nees_2d_ok.push_back(q);
    if (opts.nees_3d) s.nees_3d_ok.push_back(position_nees(e, cov, 3));
  }
  return s;
}

RunScore score_run(std::span<const TagScore> tags, const TagScoreOptions& opts) {
  RunScore r;
  r.tags = tags.size();
  std::vector<double> n2, n3, n2_all;
  for (const TagScore& t : tags) {
    r.err_2d_m.insert(r.err_2d_m.end(), t.err.err_2d_m.begin(), t.err.err_2d_m.end());
    r.err_3d_m.insert(r.err_3d_m.end(), t.err.err_3d_m.begin(), t.err.err_3d_m.end());
    n2.insert(n2.end(), t.nees_2d_ok.begin(), t.nees_2d_ok.end());
    n3.insert(n3.end(), t.nees_3d_ok.begin(), t.nees_3d_ok.end());
    n2_all.insert(n2_all.end(), t.nees_2d.begin(), t.nees_2d.end());
    r.fixes += t.fixes;
    r.unscored += t.err.n_dropped;
  }
  r.stats_2d = error_stats(r.err_2d_m);
  r.stats_3d = error_stats(r.err_3d_m);
  r.nees_2d_ok = nees_stats(n2, 2);
  r.nees_3d_ok = nees_stats(n3, 3);
  r.nees_2d_all = nees_stats(n2_all, 2);
  const auto n = static_cast<double>(r.fixes), k = static_cast<double>(r.tags);
  r.availability = opts.slots > 0 && r.tags > 0 ? n / (static_cast<double>(opts.slots) * k) : 0;
  r.update_rate_hz = opts.duration_s > 0 && r.tags > 0 ? n / opts.duration_s / k : 0;
  return r;
}

}  // namespace uwb::solve
