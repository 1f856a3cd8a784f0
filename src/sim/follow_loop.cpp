// The closed-loop leader-follower simulation of thesis 3.1 (follow_loop.hpp).
#include "uwb/sim/follow_loop.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <unordered_map>
#include <variant>

#include "uwb/core/stats.hpp"
#include "uwb/follow/fix_error.hpp"
#include "uwb/sim/rng.hpp"

namespace uwb::sim {

namespace {

Mat2 rot2(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Mat2() << c, -s, s, c).finished();
}

// Site frame (z up, yaw counter-clockwise) -> the follower's Z-down odometry frame.
follow::UavPose odometry(const Pose& p) {
  follow::UavPose o;
  o.p_m = Vec2(p.p.x(), -p.p.y());
  o.yaw_rad = -p.yaw_rad;
  return o;
}

// The tag's horizontal position in <U> (X forward, Y right).
Vec2 in_uav_frame(const Pose& uav, const Vec3& tag) {
  const Vec2 body = rot2(uav.yaw_rad).transpose() * (tag - uav.p).head<2>();  // y left
  return Vec2(body.x(), -body.y());
}

class LoopSink final : public Sink {
 public:
  LoopSink(const Scenario& s, const FollowLoopOptions& o, follow::Follower& f,
           std::shared_ptr<ControlledTrajectory> uav, TrajectoryPtr leader,
           std::unordered_map<std::string, int> anchor_index, FollowLoopResult& out)
      : s_(s), o_(o), f_(f), uav_(std::move(uav)), leader_(std::move(leader)),
        anchor_index_(std::move(anchor_index)), out_(out) {}

  void on_rx(const RxEvent&) override {}

  void on_record(const Record& r) override {
    if (o_.on_record) o_.on_record(r);
    const auto* rr = std::get_if<RangeRecord>(&r);
    if (!rr || rr->tag != out_.leader_tag) return;
    const auto it = anchor_index_.find(rr->anchor);
    if (it == anchor_index_.end()) return;
    ++out_.ranges;
    ++pending_;
    f_.add_range(it->second, rr->range_m);
    if (f_.ready() || rr->t - t_last_ >= o_.fix_timeout_s) step(rr->t);
  }

 private:
  void step(double t) {
    const Pose uav = uav_->at(t);
    const double h = std::max(0.0, uav.p.z() - s_.site.floor_z - o_.assumed_tag_height_m);
    FollowLoopStep row;
    row.ranges_used = pending_;
    pending_ = 0;
    row.step = f_.step(t, odometry(uav), h);
    t_last_ = t;
    row.uav_p = uav.p;
    row.uav_yaw_rad = uav.yaw_rad;
    row.leader_p = leader_->position(t);
    row.true_uav_p_leader = in_uav_frame(uav, row.leader_p);
    row.true_distance_m = (row.leader_p - uav.p).head<2>().norm();
    // The set-point, from <U> (Y right) to the site frame (y left); yaw rate from clockwise
    // to counter-clockwise. Hover (zero) until the follower has an estimate.
    const Vec2 v_u = row.step.v_cmd_mps;
    const Vec2 v_site = rot2(uav.yaw_rad) * Vec2(v_u.x(), -v_u.y());
    uav_->command(t + o_.command_latency_s, Vec3(v_site.x(), v_site.y(), 0),
                  -row.step.yaw_rate_cmd_rps);
    out_.steps.push_back(row);
  }

  const Scenario& s_;
  const FollowLoopOptions& o_;
  follow::Follower& f_;
  std::shared_ptr<ControlledTrajectory> uav_;
  TrajectoryPtr leader_;
  std::unordered_map<std::string, int> anchor_index_;
  FollowLoopResult& out_;
  double t_last_ = 0;
  int pending_ = 0;
};

}  // namespace

std::string FollowLoopOptions::validate() const {
  if (uav.empty()) return "uav: must name a body";
  if (std::string e = follower.validate(); !e.empty()) return std::string("follower.").append(e);
  try {
    sim::validate(dynamics);
  } catch (const std::invalid_argument& e) {
    return std::string("dynamics.").append(e.what());
  }
  if (!(command_latency_s > 0) || !std::isfinite(command_latency_s))
    return "command_latency_s: must be > 0 and finite";
  if (!std::isfinite(assumed_tag_height_m)) return "assumed_tag_height_m: must be finite";
  if (!(fix_timeout_s > 0)) return "fix_timeout_s: must be > 0";
  if (fix_cov_trials < 0) return "fix_cov_trials: must be >= 0";
  return {};
}

FollowRig follow_rig(const Scenario& s, const std::string& uav, const std::string& leader_tag) {
  if (!std::holds_alternative<TwrProtocol>(s.protocol))
    throw std::invalid_argument("protocol: the follower needs a twr protocol");
  FollowRig rig;
  rig.uav_body = s.find_body(uav);
  if (rig.uav_body < 0) throw std::invalid_argument("bodies: no body '" + uav + "' (the UAV)");
  for (std::size_t i = 0; i < s.devices.size(); ++i) {
    const Device& d = s.devices[i];
    if (d.body == uav) {
      if (d.role == Role::kAnchor) {
        rig.anchor_ids.push_back(d.id);
        rig.uav_p_anchor.emplace_back(d.offset_body.x(), -d.offset_body.y(), -d.offset_body.z());
      }
      continue;
    }
    if (d.role != Role::kTag) continue;
    if (!leader_tag.empty()) {
      if (d.id == leader_tag) rig.leader = static_cast<int>(i);
    } else if (rig.leader >= 0) {
      throw std::invalid_argument("tags: more than one tag; name the leader's");
    } else {
      rig.leader = static_cast<int>(i);
    }
  }
  if (rig.anchor_ids.size() < 3)
    throw std::invalid_argument("devices: the follower needs at least 3 anchors on '" + uav + "'");
  if (rig.leader < 0)
    throw std::invalid_argument(leader_tag.empty() ? std::string("tags: no tag for the leader")
                                                   : "tags: no tag '" + leader_tag + "'");
  return rig;
}

FollowLoopResult run_follow_loop(Scenario scenario, const FollowLoopOptions& opts) {
  if (std::string e = opts.validate(); !e.empty())
    throw std::invalid_argument("options: " + e);
  const FollowRig rig = follow_rig(scenario, opts.uav, opts.leader_tag);
  if (!opts.models.empty() && opts.models.size() != 1 &&
      opts.models.size() != rig.anchor_ids.size())
    throw std::invalid_argument("models: need one, or one per anchor (" +
                                std::to_string(rig.anchor_ids.size()) + ")");
  FollowLoopResult out;
  out.anchor_ids = rig.anchor_ids;
  out.uav_p_anchor = rig.uav_p_anchor;
  Body& body = scenario.bodies[static_cast<std::size_t>(rig.uav_body)];
  // The UAV: its scripted trajectory gives the start pose only; the anchors ride on the
  // controlled flight.
  Pose start = body.trajectory->at(0);
  start.v.setZero();
  start.yaw_rate_rps = 0;
  auto uav = std::make_shared<ControlledTrajectory>(start, opts.dynamics);
  body.trajectory = uav;
  std::unordered_map<std::string, int> anchor_index;
  for (Device& d : scenario.devices)
    if (d.body == opts.uav) d.trajectory = make_offset(uav, d.offset_body);
  for (std::size_t k = 0; k < rig.anchor_ids.size(); ++k)
    anchor_index.emplace(rig.anchor_ids[k], static_cast<int>(k));
  const Device& tag = scenario.devices[static_cast<std::size_t>(rig.leader)];
  out.leader_tag = tag.id;

  std::vector<model::RangeModel> models = opts.models;
  if (models.empty()) models.emplace_back();
  follow::FollowerOptions fo = opts.follower;
  if (opts.fix_cov_trials > 0) {
    follow::FixErrorScenario mc;
    double b = 0;
    for (const Vec3& a : out.uav_p_anchor) b += a.head<2>().norm();
    mc.baseline_m = b / static_cast<double>(out.uav_p_anchor.size());
    mc.height_m = std::max(0.0, start.p.z() - scenario.site.floor_z - opts.assumed_tag_height_m);
    mc.min_distance_m = fo.desired_distance_m;
    mc.max_distance_m = fo.desired_distance_m + 1.0;
    mc.min_bearing_rad = -std::numbers::pi / 6;
    mc.max_bearing_rad = std::numbers::pi / 6;
    mc.repeats = fo.repeats;
    mc.radios = models;
    mc.compensation = models;
    mc.fix.method = fo.method;
    if (std::string e = mc.validate(); !e.empty())
      throw std::invalid_argument("fix_cov_trials: Monte-Carlo set-up: " + e);
    fo.fix_cov_m2 = follow::fix_error_covariance(
        mc, opts.fix_cov_trials, mix_seed(opts.seed.value_or(scenario.seed), stream_id("fix-cov")));
  }
  out.fix_cov_m2 = fo.fix_cov_m2;
  follow::Follower follower(out.uav_p_anchor, models, fo);
  LoopSink sink(scenario, opts, follower, uav, tag.trajectory, std::move(anchor_index), out);
  RunOptions run;
  run.progress = opts.progress;
  run.seed = opts.seed;
  out.steps.reserve(static_cast<std::size_t>(scenario.duration_s * 50) + 16);
  out.stats = simulate(scenario, sink, run);
  out.counters = follower.counters();
  return out;
}

FollowLoopSummary summarize(const FollowLoopResult& r, double t_from) {
  FollowLoopSummary s;
  std::vector<double> err;
  Vec2 sum = Vec2::Zero(), sum2 = Vec2::Zero();
  double fix2 = 0, d_sum = 0;
  std::size_t n_fix = 0, stopped = 0;
  s.distance_min_m = INFINITY;
  s.distance_max_m = 0;
  for (const FollowLoopStep& row : r.steps) {
    if (row.step.t < t_from) continue;
    if (!row.step.tracking) continue;
    const Vec2 e = row.true_uav_p_leader - row.step.uav_p_leader;
    err.push_back(e.norm());
    sum += e;
    sum2 += e.cwiseProduct(e);
    if (usable(row.step.fix.status)) {
      fix2 += (row.true_uav_p_leader - row.step.fix.uav_p_leader_r()).squaredNorm();
      ++n_fix;
    }
    d_sum += row.true_distance_m;
    s.distance_min_m = std::min(s.distance_min_m, row.true_distance_m);
    s.distance_max_m = std::max(s.distance_max_m, row.true_distance_m);
    if (row.step.stopped) ++stopped;
  }
  s.n = err.size();
  if (s.n == 0) {
    s.distance_min_m = 0;
    return s;
  }
  const double n = static_cast<double>(s.n);
  s.track_mean_m = sum / n;
  const Vec2 var = sum2 / n - s.track_mean_m.cwiseProduct(s.track_mean_m);
  s.track_sigma_m = (var.cwiseMax(0.0) * (n / std::max(n - 1, 1.0))).cwiseSqrt();
  double e2 = 0;
  for (double e : err) e2 += e * e;
  s.track_rmse_m = std::sqrt(e2 / n);
  s.track_p95_m = quantile(std::move(err), 0.95);  // type 7 (core/stats.hpp)
  s.fix_rmse_m = n_fix ? std::sqrt(fix2 / static_cast<double>(n_fix)) : 0;
  s.distance_mean_m = d_sum / n;
  s.stopped_fraction = static_cast<double>(stopped) / n;
  return s;
}

}  // namespace uwb::sim
