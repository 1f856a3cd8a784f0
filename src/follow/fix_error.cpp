// Monte Carlo of the leader-fix error of thesis 3.1.2 (Figs 3.6-3.8, the Kalman filter's R).
// See fix_error.hpp for the scenario and the determinism rule (one generator per trial).
#include "uwb/follow/fix_error.hpp"

#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/follow/calibration.hpp"

namespace uwb::follow {

namespace {

std::string check_models(const std::vector<model::RangeModel>& models, const char* field,
                         bool need_positive_sigma) {
  std::string f(field);
  if (models.size() != 1 && models.size() != 3) return f.append(": need 1 or 3 models");
  for (const model::RangeModel& m : models) {
    if (!std::isfinite(m.bias.b0_m) || !std::isfinite(m.bias.b1) || !(m.bias.b1 > -1))
      return f.append(": bias must be finite with slope > -1");
    if (!std::isfinite(m.sigma.s0_m) || !std::isfinite(m.sigma.s1) ||
        !std::isfinite(m.sigma.floor_m) || m.sigma.floor_m < 0)
      return f.append(": sigma must be finite with floor_m >= 0");
    if (need_positive_sigma && !(m.sigma.floor_m > 0))
      return f.append(": sigma floor_m must be > 0 (the estimator weights by 1/sigma^2)");
  }
  return {};
}

}  // namespace

std::vector<model::RangeModel> FixErrorScenario::thesis_radios() {
  return thesis_table_3_1().range_models();
}

std::string FixErrorScenario::validate() const {
  if (!std::isfinite(baseline_m) || !(baseline_m > 0)) return "baseline_m: must be finite and > 0";
  if (!std::isfinite(height_m) || height_m < 0) return "height_m: must be finite and >= 0";
  if (!std::isfinite(tag_elevation_m)) return "tag_elevation_m: must be finite";
  if (!std::isfinite(min_distance_m) || !(min_distance_m > 0))
    return "min_distance_m: must be finite and > 0";
  if (!std::isfinite(max_distance_m) || max_distance_m < min_distance_m)
    return "max_distance_m: must be finite and >= min_distance_m";
  if (!std::isfinite(min_bearing_rad)) return "min_bearing_rad: must be finite";
  if (!std::isfinite(max_bearing_rad) || max_bearing_rad < min_bearing_rad)
    return "max_bearing_rad: must be finite and >= min_bearing_rad";
  if (repeats < 1) return "repeats: must be >= 1 (m_i)";
  if (n_rep < 1) return "n_rep: must be >= 1 (N_rep)";
  if (std::string e = check_models(radios, "radios", false); !e.empty()) return e;
  if (std::string e = check_models(compensation, "compensation", true); !e.empty()) return e;
  LeaderFixOptions o = fix;
  o.height_m = height_m;
  if (std::string e = o.validate(); !e.empty()) return std::string("fix.").append(e);
  return {};
}

std::vector<FixErrorTrial> run_fix_error_trials(const FixErrorScenario& sc, std::uint64_t seed,
                                                std::int64_t first, std::int64_t count) {
  const std::string err = sc.validate();
  UWB_CHECK(err.empty(), err.c_str());
  UWB_CHECK(first >= 0 && count >= 0, "run_fix_error_trials: first and count must be >= 0");

  const auto anchors = anchor_triangle(sc.baseline_m);
  LeaderFixOptions opts = sc.fix;
  opts.height_m = sc.height_m;  // the estimator's h: a perfect sonar/barometer
  const auto m = static_cast<std::size_t>(sc.repeats);
  std::vector<std::vector<double>> ranges_m(3, std::vector<double>(m));

  std::vector<FixErrorTrial> out(static_cast<std::size_t>(count));
  for (std::int64_t j = 0; j < count; ++j) {
    Rng rng(mix_seed(seed, static_cast<std::uint64_t>(first + j)));
    FixErrorTrial& t = out[static_cast<std::size_t>(j)];
    // The leader: horizontal distance and bearing uniform; on the ground, z = +h in <U>
    // (Z_u down), unless the tag is elevated.
    const double d = rng.uniform(sc.min_distance_m, sc.max_distance_m);
    const double az = rng.uniform(sc.min_bearing_rad, sc.max_bearing_rad);
    const Vec3 p(d * std::cos(az), d * std::sin(az), sc.height_m - sc.tag_elevation_m);
    t.uav_p_leader_r = p.head<2>();

    Vec2 sum = Vec2::Zero();
    t.status = SolveStatus::kOk;
    for (int rep = 0; rep < sc.n_rep; ++rep) {
      // eq. (3.2): rho = rho_bar + beta_i(rho_bar) + eta_i, eta_i ~ N(0, sigma_i(rho_bar)^2),
      // drawn anchor by anchor, repeat by repeat, in the same order for every estimator.
      for (std::size_t i = 0; i < 3; ++i) {
        const model::RangeModel& radio = sc.radios[sc.radios.size() == 1 ? 0 : i];
        const double rho_bar = (p - anchors[i]).norm();
        const double beta = radio.bias(rho_bar);
        const double sigma = radio.sigma(rho_bar);
        for (double& rho : ranges_m[i]) rho = rho_bar + beta + sigma * rng.normal();
      }
      const LeaderFix f = locate_leader(anchors, ranges_m, sc.compensation, opts);
      if (usable(f.status)) {
        sum += f.uav_p_leader_r();
        ++t.n_usable;
      } else if (t.status == SolveStatus::kOk) {
        t.status = f.status;
      }
    }
    // Fig. 3.8: the position is the average of the N_rep estimates; with none usable, the
    // anchors' centroid (the origin) as locate_leader's fallback.
    t.estimate_r = t.n_usable > 0 ? Vec2(sum / t.n_usable) : Vec2::Zero();
  }
  return out;
}

FixErrorStats summarize_fix_error(std::span<const FixErrorTrial> trials) {
  FixErrorStats s;
  s.trials = static_cast<std::int64_t>(trials.size());
  Vec2 sum = Vec2::Zero();
  double sum_norm = 0, sum_norm2 = 0;
  for (const FixErrorTrial& t : trials) {
    if (!t.usable()) continue;
    const Vec2 e = t.error_r();
    ++s.usable;
    sum += e;
    sum_norm += e.norm();
    sum_norm2 += e.squaredNorm();
  }
  if (s.usable == 0) return s;
  const double n = static_cast<double>(s.usable);
  s.mean_e_m = sum / n;
  s.mean_error_m = sum_norm / n;
  s.rms_error_m = std::sqrt(sum_norm2 / n);
  if (s.usable < 2) return s;
  // Second pass about the mean (thesis: e = [e_x - E e_x, e_y - E e_y]).
  Mat2 c = Mat2::Zero();
  for (const FixErrorTrial& t : trials) {
    if (!t.usable()) continue;
    const Vec2 e = t.error_r() - s.mean_e_m;
    c += e * e.transpose();
  }
  s.cov_m2 = c / (n - 1);
  return s;
}

FixErrorStats fix_error_stats(const FixErrorScenario& scenario, std::int64_t trials,
                              std::uint64_t seed) {
  UWB_CHECK(trials >= 1, "fix_error_stats: trials must be >= 1");
  const std::vector<FixErrorTrial> t = run_fix_error_trials(scenario, seed, 0, trials);
  return summarize_fix_error(t);
}

}  // namespace uwb::follow
