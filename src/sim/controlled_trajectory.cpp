// A body moved by velocity set-points (controlled_trajectory.hpp).
#include "uwb/sim/controlled_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace uwb::sim {

namespace {

void positive(double v, const char* name) {
  if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(std::string(name) + ": must be > 0");
}

Vec3 clamp_norm(const Vec3& v, double max) {
  const double n = v.norm();
  return n > max ? Vec3(v * (max / n)) : v;
}

}  // namespace

void validate(const PointMassParams& p) {
  positive(p.v_max_mps, "v_max_mps");
  positive(p.a_max_mps2, "a_max_mps2");
  positive(p.tau_s, "tau_s");
  positive(p.yaw_rate_max_rps, "yaw_rate_max_rps");
  positive(p.step_s, "step_s");
  if (p.step_s > 0.1) throw std::invalid_argument("step_s: must be <= 0.1");
}

ControlledTrajectory::ControlledTrajectory(const Pose& start, const PointMassParams& params)
    : params_(params) {
  validate(params_);
  if (!start.p.allFinite() || !start.v.allFinite() || !std::isfinite(start.yaw_rad) ||
      !std::isfinite(start.yaw_rate_rps))
    throw std::invalid_argument("start: must be finite");
  Sample s;
  s.pose.p = start.p;
  s.pose.v = start.v;
  s.pose.yaw_rad = start.yaw_rad;
  samples_.reserve(1 << 16);
  samples_.push_back(s);
  current_ = Command{0, start.v, start.yaw_rate_rps};
}

double ControlledTrajectory::horizon() const noexcept {
  return static_cast<double>(samples_.size() - 1) * params_.step_s;
}

void ControlledTrajectory::command(double t_apply, const Vec3& v_cmd_mps,
                                   double yaw_rate_cmd_rps) {
  if (!std::isfinite(t_apply) || !v_cmd_mps.allFinite() || !std::isfinite(yaw_rate_cmd_rps))
    throw std::invalid_argument("ControlledTrajectory::command: non-finite set-point");
  if (t_apply < horizon() - 1e-12)
    throw std::logic_error("ControlledTrajectory::command: set-point for t = " +
                           std::to_string(t_apply) + " s but the motion is already fixed up to " +
                           std::to_string(horizon()) + " s (controller latency too short)");
  if (!commands_.empty() && t_apply < commands_.back().t)
    throw std::logic_error("ControlledTrajectory::command: set-points must come in time order");
  commands_.push_back(Command{t_apply, v_cmd_mps, yaw_rate_cmd_rps});
}

void ControlledTrajectory::integrate_to(double t) const {
  const double h = params_.step_s;
  // Step k (from t_k = k h) is fixed once sample k + 1 exists; t needs step floor(t / h).
  const auto need = static_cast<std::size_t>(std::floor(t / h)) + 1;
  while (samples_.size() <= need) {
    const std::size_t k = samples_.size() - 1;
    const double t_k = static_cast<double>(k) * h;
    while (next_command_ < commands_.size() && commands_[next_command_].t <= t_k + 1e-12)
      current_ = commands_[next_command_++];
    Pose& p = samples_[k].pose;
    const Vec3 a_cmd = clamp_norm((current_.v - p.v) / params_.tau_s, params_.a_max_mps2);
    Vec3 v1 = p.v + a_cmd * h;
    const Vec2 vxy = clamp_norm(Vec3(v1.x(), v1.y(), 0), params_.v_max_mps).head<2>();
    v1.head<2>() = vxy;
    v1.z() = std::clamp(v1.z(), -params_.v_max_mps, params_.v_max_mps);
    p.a = (v1 - p.v) / h;  // the acceleration actually applied over the step
    p.yaw_rate_rps =
        std::clamp(current_.yaw_rate, -params_.yaw_rate_max_rps, params_.yaw_rate_max_rps);
    Sample next;
    next.pose.p = p.p + p.v * h + 0.5 * p.a * h * h;
    next.pose.v = v1;
    next.pose.yaw_rad = std::remainder(p.yaw_rad + p.yaw_rate_rps * h, 2.0 * std::numbers::pi);
    samples_.push_back(next);
  }
}

Pose ControlledTrajectory::at(double t) const {
  t = std::max(t, 0.0);
  integrate_to(t);
  const double h = params_.step_s;
  const auto k = std::min(static_cast<std::size_t>(std::floor(t / h)), samples_.size() - 2);
  const Pose& s = samples_[k].pose;
  const double tau = t - static_cast<double>(k) * h;
  Pose out;
  out.p = s.p + s.v * tau + 0.5 * s.a * tau * tau;
  out.v = s.v + s.a * tau;
  out.a = s.a;
  out.yaw_rad = std::remainder(s.yaw_rad + s.yaw_rate_rps * tau, 2.0 * std::numbers::pi);
  out.yaw_rate_rps = s.yaw_rate_rps;
  return out;
}

}  // namespace uwb::sim
