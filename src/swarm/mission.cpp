// Seeded measurement-model simulation of the swarm over epochs (mission.hpp).
#include "uwb/swarm/mission.hpp"

#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/relative/way.hpp"

namespace uwb::swarm {

relative::Points<2> default_start_p() {
  relative::Points<2> p(2, 6);
  p << 0, -5, 0, 10, 15, 10,  //
      -10, 0, 10, -5, 5, 15;
  return p;
}

VecX default_height_m() {
  VecX h(6);
  h << 10, 10, 10, 12, 12, 12;
  return h;
}

std::string MissionOptions::validate() const {
  const Eigen::Index q = start_p.cols();
  if (q < 4) return "start_p: needs q >= 4 UAVs";
  if (!start_p.allFinite()) return "start_p: must be finite";
  if (height_m.size() != q) return "height_m: must have one entry per UAV";
  if (!height_m.allFinite()) return "height_m: must be finite";
  if (hovering < 1 || hovering >= q) return "hovering: must be in [1, q - 1]";
  if (!velocity_mps.allFinite()) return "velocity_mps: must be finite";
  if (!std::isfinite(dt_s) || !(dt_s > 0)) return "dt_s: must be finite and > 0";
  if (std::string e = roles.validate(); !e.empty()) return "roles." + e;
  if (std::string e = estimator.validate(); !e.empty()) return "estimator." + e;
  if (!std::isfinite(range_bias_m)) return "range_bias_m: must be finite";
  if (!std::isfinite(range_sigma_m) || range_sigma_m < 0)
    return "range_sigma_m: must be finite and >= 0";
  if (!std::isfinite(way_step_m) || !(way_step_m > 0)) return "way_step_m: must be finite and > 0";
  if (way_rounds < 1) return "way_rounds: must be >= 1";
  return {};
}

Mission::Mission(const MissionOptions& opts, std::uint64_t seed) : opts_(opts), rng_(seed) {
  UWB_CHECK(opts_.validate().empty(), "Mission: invalid MissionOptions");
  const int q = static_cast<int>(opts_.start_p.cols());
  roles_ = split_roles(q, opts_.hovering);
  cur_.truth = opts_.start_p;
  cur_.roles = roles_;
  if (opts_.way_start) {
    way_start();
  } else {
    const InitialEstimate x0 = initial_infrastructure(measure_planar(), cur_.truth);
    cur_.estimate = x0.p;
    cur_.status = x0.status;
  }
  cur_.swapped = usable(cur_.status) && update_roles(roles_, cur_.estimate, opts_.roles);
}

void Mission::way_start() {
  const auto q = cur_.truth.cols();
  const Vec2 s0 = opts_.start_p.col(0);
  const Vec2 leg1(opts_.way_step_m, 0), leg2(0, opts_.way_step_m);  // +x, then +y: a left turn
  const Vec2 p0[3] = {s0 - leg1 - leg2, s0 - leg2, s0};
  relative::Way way(static_cast<int>(q));
  relative::WayEpoch out;
  for (int e = 0; e < 3; ++e) {
    cur_.truth.col(0) = p0[e];
    MatX r = MatX::Zero(q, q);
    for (int k = 0; k < opts_.way_rounds; ++k) r += measure_planar();
    relative::WayInput in;
    in.range_m = r / opts_.way_rounds;
    in.turn = e == 2 ? relative::Turn::kCounterClockwise : relative::Turn::kUnknown;
    out = way.push(in);
  }
  cur_.way_epochs = 3;
  cur_.status = out.status;
  cur_.estimate = relative::Points<2>::Zero(2, q);
  if (!usable(out.status)) return;
  // UAV 0's frame: origin at p0[0], x along leg 1 (here the world's +x), y to its left.
  const double a = std::atan2(leg1.y(), leg1.x());
  Mat2 R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  cur_.estimate = (R * out.p_node0).colwise() + p0[0];
}

MatX Mission::measure_planar() {
  const auto q = cur_.truth.cols();
  MatX r = MatX::Zero(q, q);
  for (Eigen::Index i = 0; i < q; ++i)
    for (Eigen::Index j = i + 1; j < q; ++j) {
      Vec3 d;
      d << cur_.truth.col(i) - cur_.truth.col(j), opts_.height_m(i) - opts_.height_m(j);
      // (3.25): rho~ = rho + eps, eps ~ N(mu_rho, sigma_rho^2), one draw per link.
      r(i, j) = r(j, i) = d.norm() + rng_.normal(opts_.range_bias_m, opts_.range_sigma_m);
    }
  return planar_ranges(r, opts_.height_m);
}

const MissionEpoch& Mission::step() {
  const int q = roles_.size();
  const Vec2 step_m = opts_.velocity_mps * opts_.dt_s;
  ++cur_.epoch;
  cur_.t_s = cur_.epoch * opts_.dt_s;
  cur_.roles = roles_;
  for (int i = 0; i < q; ++i)
    if (roles_.moving(i)) cur_.truth.col(i) += step_m;
  relative::Points<2> prior = cur_.estimate;
  if (opts_.prior_with_motion)
    for (int i = 0; i < q; ++i)
      if (roles_.moving(i)) prior.col(i) += step_m;
  const relative::SwarmResult<2> r =
      update_infrastructure(measure_planar(), prior, roles_, opts_.estimator);
  cur_.status = r.status;
  cur_.rounds = r.rounds;
  if (usable(r.status)) cur_.estimate = r.points;
  else cur_.estimate = prior;  // nothing better: the prior (never NaN)
  cur_.swapped = update_roles(roles_, cur_.estimate, opts_.roles);
  return cur_;
}

std::vector<Vec3> Mission::truth_3d() const {
  std::vector<Vec3> p;
  for (Eigen::Index i = 0; i < cur_.truth.cols(); ++i)
    p.emplace_back(cur_.truth(0, i), cur_.truth(1, i), opts_.height_m(i));
  return p;
}

std::vector<Vec3> Mission::broadcast_3d() const {
  std::vector<Vec3> p;
  for (Eigen::Index i = 0; i < cur_.estimate.cols(); ++i)
    p.emplace_back(cur_.estimate(0, i), cur_.estimate(1, i), opts_.height_m(i));
  return p;
}

}  // namespace uwb::swarm
