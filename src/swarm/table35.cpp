// The Monte Carlo simulations of thesis Table 3.5 (table35.hpp).
#include "uwb/swarm/table35.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

// ---- the table (Table 3.5, both halves) -----------------------------------------------------

namespace uwb::swarm {

std::string Table35Options::validate() const {
  if (trials < 2) return "trials: must be >= 2";
  if (epochs < 1) return "epochs: must be >= 1";
  if (!std::isfinite(toa_sigma_m) || !(toa_sigma_m > 0)) return "toa_sigma_m: must be > 0";
  return {};
}

const Table35Row* Table35::find(const std::string& part, const std::string& entity, double mu_mm,
                                double sigma_mm) const {
  for (const Table35Row& r : rows)
    if (r.part == part && r.entity == entity && r.mu_mm == mu_mm && r.sigma_mm == sigma_mm)
      return &r;
  return nullptr;
}

Table35 table35(const Table35Options& o, const Table35Runners& run) {
  if (const std::string e = o.validate(); !e.empty()) throw std::invalid_argument(e);
  const auto infra = [&](const InfraErrorScenario& sc) {
    if (const std::string e = sc.validate(); !e.empty()) throw std::invalid_argument(e);
    auto t = run.infra ? run.infra(sc, o.trials) : run_infra_error_trials(sc, o.seed, 0, o.trials);
    UWB_CHECK(static_cast<std::int64_t>(t.size()) == o.trials, "table35: runner gave != n trials");
    return t;
  };
  const auto ranging = [&](const RangingScenario& sc) {
    if (const std::string e = sc.validate(); !e.empty()) throw std::invalid_argument(e);
    auto t = run.ranging ? run.ranging(sc, o.trials) : run_ranging_trials(sc, o.seed, 0, o.trials);
    UWB_CHECK(static_cast<std::int64_t>(t.size()) == o.trials, "table35: runner gave != n trials");
    return t;
  };
  Table35 tab;
  // (a)
  InfraErrorScenario base;
  base.fix.toa_sigma_m = o.toa_sigma_m;
  for (std::size_t g = 0; g < kTable35MuEta_mm.size(); ++g)
    for (std::size_t s = 0; s < kTable35SigmaEta_mm.size(); ++s) {
      InfraErrorScenario sc = base;
      sc.mu_eta_m = kTable35MuEta_mm[g] / 1000;
      sc.sigma_eta_m = kTable35SigmaEta_mm[s] / 1000;
      std::vector<Vec2> e;
      for (const GroundTrial& x : infra(sc))
        if (x.usable()) e.push_back(x.error_m * 1000);
      tab.rows.push_back({"a", "T", kTable35MuEta_mm[g], kTable35SigmaEta_mm[s],
                          static_cast<int>(g), static_cast<int>(s), axis_stats(e), o.trials});
    }
  // (b)
  for (std::size_t c = 0; c < kTable35Rho_mm.size(); ++c) {
    RangingScenario sc;
    sc.mission.range_bias_m = kTable35Rho_mm[c][0] / 1000;
    sc.mission.range_sigma_m = kTable35Rho_mm[c][1] / 1000;
    sc.epochs = o.epochs;
    sc.fix.toa_sigma_m = o.toa_sigma_m;
    const std::vector<RangingTrial> t = ranging(sc);
    for (int i = 0; i < 7; ++i) {
      std::vector<Vec2> e;
      for (const RangingTrial& x : t) {
        if (!x.usable()) continue;
        e.push_back(1000 * (i < 6 ? x.uav_error_m[static_cast<std::size_t>(i)] : x.ground.error_m));
      }
      std::string entity = "T";
      if (i < 6) entity.assign(1, 'p').append(std::to_string(i + 1));  // p1..p6
      tab.rows.push_back({"b", entity, kTable35Rho_mm[c][0],
                          kTable35Rho_mm[c][1], static_cast<int>(c), i, axis_stats(e), o.trials});
    }
  }
  // The thesis's qualitative findings, checked on ours.
  for (double sg : kTable35SigmaEta_mm) {
    const Table35Row& r0 = *tab.find("a", "T", 0, sg);
    for (double mu : {500.0, 1000.0}) {
      const Table35Row& r = *tab.find("a", "T", mu, sg);
      const Vec2 shift = r.error_mm.mean_m - r0.error_mm.mean_m;
      tab.bias_moves_fix = tab.bias_moves_fix && std::abs(shift.x() - mu) < 0.1 * mu &&
                           std::abs(shift.y() - mu) < 0.1 * mu;
      const double sd_ratio = r.error_mm.sd_m.norm() / r0.error_mm.sd_m.norm();
      tab.precision_unchanged = tab.precision_unchanged && std::abs(sd_ratio - 1) < 0.1;
    }
  }
  tab.wider_with_sigma_rho = tab.find("b", "T", 0, 500)->error_mm.sd_m.norm() >
                             tab.find("b", "T", 0, 100)->error_mm.sd_m.norm();
  return tab;
}

}  // namespace uwb::swarm
