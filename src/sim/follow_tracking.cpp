// The table of thesis Fig. 3.10 (follow_tracking.hpp).
#include "uwb/sim/follow_tracking.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uwb/core/stats.hpp"
#include "uwb/follow/calibration.hpp"
#include "uwb/sim/rng.hpp"
#include "uwb/sim/trajectory.hpp"

namespace uwb::sim {

std::string FollowTrackingOptions::validate() const {
  if (!std::isfinite(from_s) || from_s < 0) return "from_s: must be >= 0";
  if (!std::isfinite(duration_s) || !(duration_s > from_s)) return "duration_s: must be > from_s";
  if (fix_cov_trials < 2) return "fix_cov_trials: must be >= 2";
  if (!std::isfinite(retreat_gain_per_s) || retreat_gain_per_s < 0)
    return "retreat_gain_per_s: must be >= 0";
  if (!std::isfinite(hist_half_width_m) || !(hist_half_width_m > 0))
    return "hist_half_width_m: must be > 0";
  if (hist_bins < 1) return "hist_bins: must be >= 1";
  return {};
}

Scenario with_walker(Scenario s, std::uint64_t seed) {
  const int b = s.find_body("leader");
  const int u = s.find_body("uav");
  if (b < 0 || u < 0) throw std::invalid_argument("scenario: needs bodies 'leader' and 'uav'");
  Box area = s.site.bounds;
  area.min += Vec3(3, 3, 0);
  area.max -= Vec3(3, 3, 0);
  WalkerParams wp;
  wp.mean_speed_mps = 1.2;
  wp.turn_sigma_rps = 1.0;
  auto walker = make_walker(area, 0.0, wp, s.duration_s + 1, mix_seed(seed, stream_id("walker")));
  const Pose p0 = walker->at(0);
  const Vec3 behind = p0.p - 2.5 * Vec3(std::cos(p0.yaw_rad), std::sin(p0.yaw_rad), 0);
  auto& uav = s.bodies[static_cast<std::size_t>(u)];
  s.bodies[static_cast<std::size_t>(b)].trajectory = walker;
  uav.trajectory =
      make_static(Vec3(behind.x(), behind.y(), uav.trajectory->at(0).p.z()), p0.yaw_rad);
  for (auto& d : s.devices)
    if (d.body == "leader") d.trajectory = make_offset(walker, d.offset_body);
  return s;
}

FollowLoopResult run_follow_tracking(const Scenario& base, TrackingLeader leader,
                                     const FollowTrackingOptions& o, std::uint64_t seed) {
  if (const std::string e = o.validate(); !e.empty())
    throw std::invalid_argument("options: " + e);
  // The duration first, so that the walker walks the whole run (it stops at its duration).
  Scenario s = base;
  s.duration_s = o.duration_s;
  if (leader != TrackingLeader::kScenarioPath) s = with_walker(std::move(s), seed);
  FollowLoopOptions lo;
  lo.models = follow::thesis_table_3_1().range_models();
  lo.fix_cov_trials = o.fix_cov_trials;
  lo.seed = seed;
  lo.follower.retreat_gain_per_s =
      leader == TrackingLeader::kWalkerRetreat ? o.retreat_gain_per_s : 0.0;
  return run_follow_loop(std::move(s), lo);
}

std::vector<Vec2> tracking_errors(const FollowLoopResult& r, double t_from) {
  std::vector<Vec2> e;
  for (const FollowLoopStep& row : r.steps)
    if (row.step.t >= t_from && row.step.tracking)
      e.push_back(row.true_uav_p_leader - row.step.uav_p_leader);
  return e;
}

FollowTrackingRow follow_tracking_row(std::span<const FollowLoopResult> runs,
                                      const FollowTrackingOptions& o) {
  if (const std::string e = o.validate(); !e.empty())
    throw std::invalid_argument("options: " + e);
  std::vector<double> ex, ey, dist;
  FollowTrackingRow row;
  for (const FollowLoopResult& r : runs) {
    row.runs.push_back(summarize(r, o.from_s));
    for (const FollowLoopStep& s : r.steps) {
      if (s.step.t < o.from_s || !s.step.tracking) continue;
      const Vec2 e = s.true_uav_p_leader - s.step.uav_p_leader;
      ex.push_back(e.x());
      ey.push_back(e.y());
      dist.push_back(s.true_distance_m);
    }
  }
  std::vector<double> norm(ex.size());
  for (std::size_t i = 0; i < norm.size(); ++i) norm[i] = std::hypot(ex[i], ey[i]);
  row.steps = norm.size();
  row.mean_m = Vec2(mean(ex), mean(ey));
  row.sd_m = Vec2(sd(ex), sd(ey));
  row.rmse_m = rms(norm);
  row.p95_m = quantile(norm, 0.95);
  row.distance_mean_m = mean(dist);
  row.distance_p5_m = quantile(dist, 0.05);
  row.distance_p95_m = quantile(dist, 0.95);
  const double w = o.hist_half_width_m;
  row.ex_hist = histogram(ex, -w, w, o.hist_bins);
  row.ey_hist = histogram(ey, -w, w, o.hist_bins);
  return row;
}

}  // namespace uwb::sim
