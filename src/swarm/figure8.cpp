// The figure-8 ground entity of thesis Figs 3.23-3.24 (figure8.hpp).
#include "uwb/swarm/figure8.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "uwb/core/check.hpp"
#include "uwb/core/stats.hpp"

namespace uwb::swarm {

MissionOptions Figure8Options::figure8_mission() {
  MissionOptions m;
  m.range_bias_m = 0.5;
  m.range_sigma_m = 0.5;
  m.estimator.sigma_rho_m = 0.5;
  return m;
}

std::string Figure8Options::validate() const {
  if (std::string e = mission.validate(); !e.empty()) return "mission." + e;
  if (epochs < 0) return "epochs: must be >= 0";
  if (runs < 1) return "runs: must be >= 1";
  if (!centre_offset_m.allFinite()) return "centre_offset_m: must be finite";
  if (!std::isfinite(amplitude_x_m) || amplitude_x_m < 0) return "amplitude_x_m: must be >= 0";
  if (!std::isfinite(amplitude_y_m) || amplitude_y_m < 0) return "amplitude_y_m: must be >= 0";
  if (!std::isfinite(period_s) || !(period_s > 0)) return "period_s: must be > 0";
  if (std::string e = fix.validate(); !e.empty()) return "fix." + e;
  if (fix.reference >= mission.start_p.cols()) return "fix.reference: must be < q";
  return {};
}

Vec2 figure8_position(const Figure8Options& o, double t_s) {
  const Vec2 c0 = Vec2(o.mission.start_p.rowwise().mean()) + o.centre_offset_m;
  // One group moves at a time: the swarm's centroid advances at half the group's velocity.
  const Vec2 c = c0 + 0.5 * o.mission.velocity_mps * t_s;
  const double w = 2 * std::numbers::pi / o.period_s;
  const double s = std::sin(w * t_s);
  return c + Vec2(o.amplitude_x_m * s, o.amplitude_y_m * s * std::cos(w * t_s));
}

std::vector<Figure8Epoch> run_figure8(const Figure8Options& o, std::uint64_t seed, int run) {
  UWB_CHECK(o.validate().empty(), "run_figure8: invalid Figure8Options");
  UWB_CHECK(run >= 0, "run_figure8: run must be >= 0");
  Mission m(o.mission, mix_seed(seed, static_cast<std::uint64_t>(run)));
  std::vector<Figure8Epoch> out;
  out.reserve(static_cast<std::size_t>(o.epochs) + 1);
  for (int l = 0; l <= o.epochs; ++l) {
    if (l > 0) m.step();
    const MissionEpoch& e = m.current();
    Figure8Epoch f;
    f.run = run;
    f.epoch = e.epoch;
    f.t_s = e.t_s;
    f.truth = figure8_position(o, e.t_s);
    const Vec3 p_t(f.truth.x(), f.truth.y(), o.fix.ground_height_m);
    const VecX dd =
        simulate_ground_ddiff(m.truth_3d(), p_t, o.fix.reference, o.fix.toa_sigma_m, m.rng());
    const GroundFix g = locate_ground(m.broadcast_3d(), dd, o.fix);
    f.estimate = g.p;
    f.status = g.status;
    f.swaps = e.roles.swaps + (e.swapped ? 1 : 0);
    f.hovering_group = e.swapped ? 1 - e.roles.hovering_group : e.roles.hovering_group;
    f.uav_truth = e.truth;
    f.uav_estimate = e.estimate;
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace uwb::swarm

namespace uwb::swarm {

Figure8Summary summarize_figure8(std::span<const std::vector<Figure8Epoch>> runs, int bins) {
  UWB_CHECK(bins >= 1, "summarize_figure8: bins must be >= 1");
  Figure8Summary s;
  std::int64_t swaps = 0;
  for (const std::vector<Figure8Epoch>& run : runs) {
    UWB_CHECK(!run.empty(), "summarize_figure8: a run without epochs");
    for (const Figure8Epoch& e : run) {
      if (e.epoch == 0) continue;
      ++s.fixes;
      if (usable(e.status))
        s.errors_m.push_back(e.error());
      else
        ++s.failed;
    }
    swaps += run.back().swaps;
  }
  s.swaps_per_run =
      runs.empty() ? 0.0 : static_cast<double>(swaps) / static_cast<double>(runs.size());
  s.error_m = axis_stats(s.errors_m);
  std::vector<double> norm, comp, ex, ey;
  for (const Vec2& e : s.errors_m) {
    norm.push_back(e.norm());
    comp.push_back(std::abs(e.x()));
    comp.push_back(std::abs(e.y()));
    ex.push_back(e.x());
    ey.push_back(e.y());
  }
  s.median_m = quantile(norm, 0.5);
  s.p95_m = quantile(norm, 0.95);
  if (!comp.empty()) s.hist_hi_m = std::max(0.1, std::ceil(quantile(comp, 0.995) * 10) / 10);
  s.ex_hist = histogram(ex, -s.hist_hi_m, s.hist_hi_m, bins);
  s.ey_hist = histogram(ey, -s.hist_hi_m, s.hist_hi_m, bins);
  return s;
}

}  // namespace uwb::swarm
