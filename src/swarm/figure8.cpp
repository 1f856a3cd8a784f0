// The figure-8 ground entity of thesis Figs 3.23-3.24 (figure8.hpp).
#include "uwb/swarm/figure8.hpp"

#include <cmath>
#include <numbers>

#include "uwb/core/check.hpp"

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
