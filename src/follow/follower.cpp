// The follower's on-board loop of thesis 3.1.1 (follower.hpp).
#include "uwb/follow/follower.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "uwb/core/check.hpp"
#include "uwb/filter/position_measurement.hpp"
#include "uwb/model/relative_motion.hpp"

namespace uwb::follow {

namespace {

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0; }
bool finite_pos(double v) { return std::isfinite(v) && v > 0; }

Mat2 rot(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Mat2() << c, -s, s, c).finished();
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

std::string FollowerOptions::validate() const {
  if (repeats < 1) return "repeats: must be >= 1";
  if (!finite_pos(desired_distance_m)) return "desired_distance_m: must be > 0 and finite";
  if (!finite_pos(speed_bound_mps)) return "speed_bound_mps: must be > 0 and finite";
  if (!finite_pos(max_speed_mps)) return "max_speed_mps: must be > 0 and finite";
  if (!fix_cov_m2.allFinite() || std::abs(fix_cov_m2(0, 1) - fix_cov_m2(1, 0)) > 1e-12 ||
      !(fix_cov_m2(0, 0) > 0) ||
      !(fix_cov_m2(0, 0) * fix_cov_m2(1, 1) - fix_cov_m2(0, 1) * fix_cov_m2(1, 0) > 0))
    return "fix_cov_m2: must be symmetric positive definite";
  if (!finite_nonneg(gain_per_s)) return "gain_per_s: must be >= 0 and finite";
  if (!finite_nonneg(yaw_gain_per_s)) return "yaw_gain_per_s: must be >= 0 and finite";
  if (!finite_pos(max_yaw_rate_rps)) return "max_yaw_rate_rps: must be > 0 and finite";
  if (!finite_nonneg(min_leader_speed_mps)) return "min_leader_speed_mps: must be >= 0 and finite";
  if (!finite_nonneg(retreat_gain_per_s)) return "retreat_gain_per_s: must be >= 0 and finite";
  if (!finite_nonneg(velocity_smoothing_s)) return "velocity_smoothing_s: must be >= 0 and finite";
  if (!finite_pos(max_gap_s)) return "max_gap_s: must be > 0 and finite";
  if (std::string e = kalman.validate(); !e.empty()) return std::string("kalman.").append(e);
  return {};
}

Follower::Follower(std::vector<Vec3> uav_p_anchor, std::vector<model::RangeModel> models,
                   FollowerOptions opts)
    : anchors_(std::move(uav_p_anchor)),
      models_(std::move(models)),
      opts_(std::move(opts)),
      ranges_(anchors_.size()),
      kf_(Vec2::Zero(), Mat2::Identity(), opts_.kalman) {
  UWB_CHECK(opts_.validate().empty(), "Follower: invalid options");
  UWB_CHECK(anchors_.size() >= 3, "Follower: needs at least three anchors");
  UWB_CHECK(models_.size() == 1 || models_.size() == anchors_.size(),
            "Follower: one range model, or one per anchor");
  for (auto& r : ranges_) r.reserve(static_cast<std::size_t>(opts_.repeats) * 2);
}

void Follower::add_range(int anchor, double range_m) {
  if (anchor < 0 || static_cast<std::size_t>(anchor) >= ranges_.size() ||
      !std::isfinite(range_m)) {
    ++counters_.dropped_ranges;
    return;
  }
  ranges_[static_cast<std::size_t>(anchor)].push_back(range_m);
}

bool Follower::ready() const noexcept {
  return std::all_of(ranges_.begin(), ranges_.end(), [this](const std::vector<double>& r) {
    return static_cast<int>(r.size()) >= opts_.repeats;
  });
}

FollowerStep Follower::step(double t, const UavPose& pose, double height_m) {
  UWB_CHECK(std::isfinite(t) && (!initialised_ || t >= t_last_),
            "Follower::step: t must be finite and not before the previous step");
  UWB_CHECK(finite_nonneg(height_m), "Follower::step: height_m must be finite and >= 0");
  ++counters_.steps;
  FollowerStep out;
  out.t = t;

  LeaderFixOptions fo;
  fo.method = opts_.method;
  fo.height_m = height_m;
  out.fix = locate_leader(anchors_, ranges_, models_, fo);
  for (auto& r : ranges_) r.clear();
  const bool good = usable(out.fix.status);
  if (!good) ++counters_.bad_fixes;
  const Vec2 z = out.fix.uav_p_leader_r();
  const Mat2 R = opts_.use_solver_cov && good ? out.fix.cov_m2 : opts_.fix_cov_m2;

  const bool gap = initialised_ && t - t_last_ > opts_.max_gap_s;
  if (!initialised_ || gap) {
    if (!good) {
      // Nothing to start from: no estimate, no command.
      if (gap) initialised_ = false;
      out.update = filter::UpdateStatus::kInvalidInput;
      return out;
    }
    kf_.reset(z, R);  // P_0 = R (thesis)
    initialised_ = true;
    leader_v_.setZero();
    out.restarted = true;
    out.update = filter::UpdateStatus::kAccepted;
    ++counters_.restarts;
  } else {
    // (3.6): C_k with the yaw increment, Q = (v_m dt)^2 I; with predict_motion the input is
    // the UAV's own displacement s_k (odometry) less the leader's estimated displacement, both
    // in <U> at the start of the step: p_{k+1} = C_k (p_k - s_k + v_leader dt).
    model::RelativeMotion2D f;
    f.dt_s = t - t_last_;
    f.dyaw_rad = wrap_pi(pose.yaw_rad - pose_last_.yaw_rad);
    f.v_max_mps = opts_.speed_bound_mps;
    const Vec2 s_k = rot(pose_last_.yaw_rad).transpose() * (pose.p_m - pose_last_.p_m);
    if (opts_.predict_motion) f.uav_step_m = s_k - leader_v_ * f.dt_s;
    kf_.predict(f);
    const Vec2 predicted = kf_.state();
    bool applied = false;
    if (good) {
      filter::PositionMeasurement<2, 2> h;
      h.cov_m2 = R;
      const auto u = kf_.update(h, z);
      out.update = u.status;
      if (u.status == filter::UpdateStatus::kGated) ++counters_.gated;
      if (u.status == filter::UpdateStatus::kReopened) ++counters_.reopened;
      applied = filter::applied(u.status);
    }
    // Fig. 3.4: the leader's own displacement over the step is the new estimate minus the
    // last one carried into the current frame, p_{f,k+1} - C_k (p_{f,k} - s_k), i.e. the
    // innovation's share (state - predicted) plus what the prediction already moved: C_k
    // v_leader dt with predict_motion, C_k s_k without. The previous velocity estimate turns
    // with the frame; a step without an applied fix keeps it.
    const Vec2 v_prev = f.transition() * leader_v_;
    leader_v_ = v_prev;
    if (applied && f.dt_s > 0) {
      const Vec2 moved = opts_.predict_motion ? Vec2(v_prev) : Vec2(f.transition() * s_k / f.dt_s);
      const Vec2 v = (kf_.state() - predicted) / f.dt_s + moved;
      const double a = opts_.velocity_smoothing_s > 0
                           ? 1.0 - std::exp(-f.dt_s / opts_.velocity_smoothing_s)
                           : 1.0;
      leader_v_ = v_prev + a * (v - v_prev);
    }
  }
  t_last_ = t;
  pose_last_ = pose;
  out.tracking = true;
  out.uav_p_leader = kf_.state();
  out.cov_m2 = kf_.covariance();
  out.leader_v_mps = leader_v_;
  control(out);
  if (out.stopped) ++counters_.stops;
  return out;
}

void Follower::control(FollowerStep& out) const {
  const Vec2 p = out.uav_p_leader;
  const Vec2 v = out.leader_v_mps;
  const double dist = p.norm();
  const double speed = v.norm();
  const double d = opts_.desired_distance_m;
  // Fig. 3.4: p_d behind the leader along its direction of motion; a standing leader has no
  // direction, so the UAV keeps d* along the line of sight.
  Vec2 u = Vec2::UnitX();
  if (speed >= opts_.min_leader_speed_mps && speed > 0)
    u = v / speed;
  else if (dist > 0)
    u = p / dist;
  out.uav_p_desired = p - d * u;
  out.yaw_rate_cmd_rps = std::clamp(opts_.yaw_gain_per_s * std::atan2(p.y(), p.x()),
                                    -opts_.max_yaw_rate_rps, opts_.max_yaw_rate_rps);
  Vec2 cmd = opts_.gain_per_s * out.uav_p_desired + v;
  if (dist < d) {
    out.stopped = true;
    cmd = dist > 0 ? Vec2(-opts_.retreat_gain_per_s * (d - dist) * (p / dist)) : Vec2::Zero();
  }
  const double n = cmd.norm();
  if (n > opts_.max_speed_mps) cmd *= opts_.max_speed_mps / n;
  out.v_cmd_mps = cmd;
}

}  // namespace uwb::follow
