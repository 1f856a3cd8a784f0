// The Monte Carlo simulations of thesis Table 3.5 (table35.hpp).
#include "uwb/swarm/table35.hpp"

#include <algorithm>
#include <cmath>

#include "uwb/core/check.hpp"

namespace uwb::swarm {

std::string InfraErrorScenario::validate() const {
  if (std::string e = geometry.validate(); !e.empty()) return "geometry." + e;
  if (!ground_p.allFinite()) return "ground_p: must be finite";
  if (!std::isfinite(mu_eta_m)) return "mu_eta_m: must be finite";
  if (!std::isfinite(sigma_eta_m) || sigma_eta_m < 0)
    return "sigma_eta_m: must be finite and >= 0";
  if (std::string e = fix.validate(); !e.empty()) return "fix." + e;
  if (fix.reference >= geometry.start_p.cols()) return "fix.reference: must be < q";
  return {};
}

std::vector<GroundTrial> run_infra_error_trials(const InfraErrorScenario& sc, std::uint64_t seed,
                                                std::int64_t first, std::int64_t count) {
  UWB_CHECK(sc.validate().empty(), "run_infra_error_trials: invalid InfraErrorScenario");
  UWB_CHECK(count >= 0 && first >= 0, "run_infra_error_trials: bad trial range");
  const auto q = sc.geometry.start_p.cols();
  std::vector<Vec3> truth;
  for (Eigen::Index i = 0; i < q; ++i)
    truth.emplace_back(sc.geometry.start_p(0, i), sc.geometry.start_p(1, i),
                       sc.geometry.height_m(i));
  const Vec3 p_t(sc.ground_p.x(), sc.ground_p.y(), sc.fix.ground_height_m);
  std::vector<GroundTrial> out(static_cast<std::size_t>(count));
  std::vector<Vec3> broadcast = truth;
  for (std::int64_t j = 0; j < count; ++j) {
    Rng rng(mix_seed(seed, static_cast<std::uint64_t>(first + j)));
    for (Eigen::Index i = 0; i < q; ++i) {
      const auto k = static_cast<std::size_t>(i);
      broadcast[k] = truth[k];
      broadcast[k].x() += rng.normal(sc.mu_eta_m, sc.sigma_eta_m);  // eta_i ~ N(M, Q)
      broadcast[k].y() += rng.normal(sc.mu_eta_m, sc.sigma_eta_m);
    }
    const VecX dd = simulate_ground_ddiff(truth, p_t, sc.fix.reference, sc.fix.toa_sigma_m, rng);
    const GroundFix f = locate_ground(broadcast, dd, sc.fix);
    GroundTrial& t = out[static_cast<std::size_t>(j)];
    t.status = f.status;
    t.error_m = f.p - sc.ground_p;
  }
  return out;
}

std::string RangingScenario::validate() const {
  if (std::string e = effective_mission().validate(); !e.empty()) return "mission." + e;
  if (epochs < 1) return "epochs: must be >= 1";
  if (!ground_offset_m.allFinite()) return "ground_offset_m: must be finite";
  if (std::string e = fix.validate(); !e.empty()) return "fix." + e;
  if (fix.reference >= mission.start_p.cols()) return "fix.reference: must be < q";
  return {};
}

MissionOptions RangingScenario::effective_mission() const {
  MissionOptions m = mission;
  // The estimator's weights w = 1 / sigma_rho^2 from the Type A sigma (thesis 3.3.2); 1 mm
  // floor so noise-free runs stay finite.
  if (!keep_estimator_sigma) m.estimator.sigma_rho_m = std::max(1e-3, m.range_sigma_m);
  return m;
}

namespace {
int severity(SolveStatus s) { return usable(s) ? (s == SolveStatus::kOk ? 0 : 1) : 2; }
}  // namespace

std::vector<RangingTrial> run_ranging_trials(const RangingScenario& sc, std::uint64_t seed,
                                             std::int64_t first, std::int64_t count) {
  UWB_CHECK(sc.validate().empty(), "run_ranging_trials: invalid RangingScenario");
  UWB_CHECK(count >= 0 && first >= 0, "run_ranging_trials: bad trial range");
  const MissionOptions mo = sc.effective_mission();
  std::vector<RangingTrial> out(static_cast<std::size_t>(count));
  for (std::int64_t j = 0; j < count; ++j) {
    Mission m(mo, mix_seed(seed, static_cast<std::uint64_t>(first + j)));
    SolveStatus worst = m.current().status;
    for (int l = 0; l < sc.epochs; ++l) {
      const SolveStatus s = m.step().status;
      if (severity(s) > severity(worst)) worst = s;
    }
    const MissionEpoch& e = m.current();
    RangingTrial& t = out[static_cast<std::size_t>(j)];
    t.infra_status = worst;
    t.swaps = e.roles.swaps + (e.swapped ? 1 : 0);
    for (Eigen::Index i = 0; i < e.truth.cols(); ++i)
      t.uav_error_m.push_back(e.estimate.col(i) - e.truth.col(i));
    const Vec2 p_t2 = e.truth.rowwise().mean() + sc.ground_offset_m;
    const Vec3 p_t(p_t2.x(), p_t2.y(), sc.fix.ground_height_m);
    const VecX dd =
        simulate_ground_ddiff(m.truth_3d(), p_t, sc.fix.reference, sc.fix.toa_sigma_m, m.rng());
    const GroundFix f = locate_ground(m.broadcast_3d(), dd, sc.fix);
    t.ground.status = f.status;
    t.ground.error_m = f.p - p_t2;
  }
  return out;
}

AxisStats axis_stats(const std::vector<Vec2>& e) {
  AxisStats s;
  s.n = static_cast<std::int64_t>(e.size());
  if (e.empty()) return s;
  for (const Vec2& x : e) s.mean_m += x;
  s.mean_m /= static_cast<double>(s.n);
  if (s.n < 2) return s;
  Vec2 v = Vec2::Zero();
  for (const Vec2& x : e) v += (x - s.mean_m).cwiseAbs2();
  s.sd_m = (v / static_cast<double>(s.n - 1)).cwiseSqrt();
  return s;
}

}  // namespace uwb::swarm
