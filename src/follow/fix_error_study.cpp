// The tables of thesis 3.1.2's leader-fix studies (fix_error_study.hpp).
#include "uwb/follow/fix_error_study.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "uwb/core/check.hpp"
#include "uwb/core/stats.hpp"

namespace uwb::follow {

FixErrorRunner serial_fix_error_runner(std::uint64_t seed) {
  return [seed](const FixErrorScenario& s, std::int64_t n) {
    return run_fix_error_trials(s, seed, 0, n);
  };
}

FixErrorSummary summarize_fix_error_trials(std::span<const FixErrorTrial> trials) {
  FixErrorSummary s;
  s.st = summarize_fix_error(trials);
  for (const FixErrorTrial& x : trials) {
    if (!x.usable()) continue;
    const Vec2 e = x.error_r();
    s.norm_m.push_back(e.norm());
    s.ex_m.push_back(e.x());
    s.ey_m.push_back(e.y());
  }
  std::vector<double> sorted = s.norm_m;
  std::sort(sorted.begin(), sorted.end());
  s.p50_m = quantile_sorted(sorted, 0.5);
  s.p95_m = quantile_sorted(sorted, 0.95);
  s.p995_m = quantile_sorted(sorted, 0.995);
  return s;
}

FixErrorScenario with_method(FixErrorScenario base, LeaderMethod m) {
  base.fix.method = m;
  return base;
}

double round_up(double x, double step) { return std::max(step, std::ceil(x / step) * step); }

namespace {

void require_valid(const FixErrorScenario& s) {
  if (const std::string e = s.validate(); !e.empty()) throw std::invalid_argument(e);
}

std::vector<FixErrorTrial> run_checked(const FixErrorRunner& run, const FixErrorScenario& s,
                                       std::int64_t n) {
  require_valid(s);
  std::vector<FixErrorTrial> t = run(s, n);
  UWB_CHECK(static_cast<std::int64_t>(t.size()) == n, "FixErrorRunner: must return n trials");
  return t;
}

MethodPair run_pair(const FixErrorRunner& run, const FixErrorScenario& s, std::int64_t n) {
  MethodPair p;
  p.lls = summarize_fix_error_trials(run_checked(run, with_method(s, LeaderMethod::kLinear), n));
  p.nlls =
      summarize_fix_error_trials(run_checked(run, with_method(s, LeaderMethod::kGaussNewton), n));
  return p;
}

std::vector<double> abs_components(const FixErrorSummary& s) {
  std::vector<double> v;
  v.reserve(s.ex_m.size() + s.ey_m.size());
  for (double e : s.ex_m) v.push_back(std::abs(e));
  for (double e : s.ey_m) v.push_back(std::abs(e));
  return v;
}

}  // namespace

// ---- Fig. 3.6 -----------------------------------------------------------------------------------

double fig36_baseline_m(int k) { return 0.1 + 0.4 * k / (kFig36Baselines - 1); }

std::int64_t fig36_trials(std::int64_t trials, int k) {
  return trials / kFig36Baselines + (k < trials % kFig36Baselines ? 1 : 0);
}

BaselineTable baseline_study(const FixErrorScenario& base, std::int64_t trials,
                             const FixErrorRunner& run) {
  if (trials < kFig36Baselines)
    throw std::invalid_argument("trials: must be >= 13 (one per baseline)");
  BaselineTable t;
  for (int k = 0; k < kFig36Baselines; ++k) {
    FixErrorScenario s = base;
    s.baseline_m = fig36_baseline_m(k);
    t.rows.push_back({s.baseline_m, run_pair(run, s, fig36_trials(trials, k))});
  }
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const MethodPair& p = t.rows[i].s;
    t.nlls_below_lls = t.nlls_below_lls && p.nlls.st.mean_error_m < p.lls.st.mean_error_m;
    if (i == 0) continue;
    const MethodPair& q = t.rows[i - 1].s;
    t.mean_decreases = t.mean_decreases && p.lls.st.mean_error_m < q.lls.st.mean_error_m &&
                       p.nlls.st.mean_error_m < q.nlls.st.mean_error_m;
  }
  return t;
}

// ---- Fig. 3.7 -----------------------------------------------------------------------------------

BiasTable bias_study(const FixErrorScenario& base, std::int64_t trials, const FixErrorRunner& run,
                     int bins) {
  if (trials < 1) throw std::invalid_argument("trials: must be >= 1 (per bias value)");
  if (bins < 1) throw std::invalid_argument("bins: must be >= 1");
  BiasTable t;
  for (double beta : kFig37Biases_m) {
    FixErrorScenario s = base;
    // The radios carry Table 3.1's bias plus beta; the estimator compensates Table 3.1 only.
    for (auto& r : s.radios) r.bias.b0_m += beta;
    t.rows.push_back({beta, run_pair(run, s, trials), {}, {}});
  }
  for (const BiasRow& r : t.rows)
    t.hist_hi_m = std::max({t.hist_hi_m, r.s.lls.p995_m, r.s.nlls.p995_m});
  t.hist_hi_m = round_up(t.hist_hi_m, 0.1);
  for (BiasRow& r : t.rows) {
    r.lls_hist = histogram(r.s.lls.norm_m, 0, t.hist_hi_m, bins);
    r.nlls_hist = histogram(r.s.nlls.norm_m, 0, t.hist_hi_m, bins);
  }
  return t;
}

// ---- Fig. 3.8 and R -----------------------------------------------------------------------------

namespace {

void set_distance(FixErrorScenario& s, double min_m, double max_m) {
  s.min_distance_m = min_m;
  s.max_distance_m = max_m;
}

void table_bias_left_in(FixErrorScenario& s) {
  for (auto& c : s.compensation) c.bias = model::RangeBias{};
}

}  // namespace

std::vector<RepeatsVariant> fig38_variants(const FixErrorScenario& base) {
  std::vector<RepeatsVariant> v;
  const auto add = [&](const char* name, auto change) {
    FixErrorScenario s = base;
    change(s);
    v.push_back({name, s});
  };
  add("base: NLLS, N_rep 1", [](FixErrorScenario&) {});
  add("LLS", [](FixErrorScenario& s) { s.fix.method = LeaderMethod::kLinear; });
  add("m_i = 1", [](FixErrorScenario& s) { s.repeats = 1; });
  add("b = 0.1 m", [](FixErrorScenario& s) { s.baseline_m = 0.1; });
  add("leader 4-6 m", [](FixErrorScenario& s) { set_distance(s, 4, 6); });
  add("leader 9-11 m", [](FixErrorScenario& s) { set_distance(s, 9, 11); });
  add("leader 14-16 m", [](FixErrorScenario& s) { set_distance(s, 14, 16); });
  add("m_i = 1, b = 0.1 m", [](FixErrorScenario& s) {
    s.repeats = 1;
    s.baseline_m = 0.1;
  });
  add("m_i = 1, leader 5-7 m", [](FixErrorScenario& s) {
    s.repeats = 1;
    set_distance(s, 5, 7);
  });
  add("leader ahead (+-30 deg)", [](FixErrorScenario& s) {
    s.min_bearing_rad = -std::numbers::pi / 6;
    s.max_bearing_rad = std::numbers::pi / 6;
  });
  add("tag 1 m above ground", [](FixErrorScenario& s) { s.tag_elevation_m = 1.0; });
  add("20 cm bias left in (equal)", [](FixErrorScenario& s) {
    for (auto& r : s.radios) r.bias.b0_m += 0.2;
  });
  add("Table 3.1 bias left in", table_bias_left_in);
  add("Table 3.1 bias left in, LLS", [](FixErrorScenario& s) {
    table_bias_left_in(s);
    s.fix.method = LeaderMethod::kLinear;
  });
  add("Table 3.1 bias left in, N_rep 25", [](FixErrorScenario& s) {
    table_bias_left_in(s);
    s.n_rep = 25;
  });
  return v;
}

RepeatsTable repeats_study(const FixErrorScenario& base, std::int64_t trials,
                           const FixErrorRunner& run, int bins) {
  if (trials < 2) throw std::invalid_argument("trials: must be >= 2 (per case)");
  if (bins < 1) throw std::invalid_argument("bins: must be >= 1");
  RepeatsTable t;
  for (std::size_t r = 0; r < kFig38Nrep.size(); ++r) {
    FixErrorScenario s = base;
    s.n_rep = kFig38Nrep[r];
    t.fig38[r].n_rep = s.n_rep;
    t.fig38[r].s = run_pair(run, s, trials);
  }
  for (const RepeatsVariant& v : fig38_variants(base))
    t.variants.push_back({v.name, v.scenario.n_rep, v.scenario.fix.method,
                          summarize_fix_error_trials(run_checked(run, v.scenario, trials))});

  t.trace_ratio = t.fig38[0].s.nlls.st.cov_m2.trace() / t.fig38[1].s.nlls.st.cov_m2.trace();
  t.base_axis_m2 = t.variants[0].s.st.cov_m2.trace() / 2;
  t.mid_distance_m = (base.min_distance_m + base.max_distance_m) / 2;
  const double thesis_axis_m2 = (kThesisR_m2[0] + kThesisR_m2[2]) / 2;
  t.thesis_distance_m = t.mid_distance_m * std::sqrt(thesis_axis_m2 / t.base_axis_m2);

  for (const RepeatsRow& r : t.fig38)
    for (const FixErrorSummary* s : {&r.s.lls, &r.s.nlls})
      t.hist_hi_m = std::max(t.hist_hi_m, quantile(abs_components(*s), 0.995));
  t.hist_hi_m = round_up(t.hist_hi_m, 0.1);
  for (RepeatsRow& r : t.fig38) {
    int m = 0;
    for (const FixErrorSummary* s : {&r.s.lls, &r.s.nlls}) {
      r.ex_hist[static_cast<std::size_t>(m)] = histogram(s->ex_m, -t.hist_hi_m, t.hist_hi_m, bins);
      r.ey_hist[static_cast<std::size_t>(m)] = histogram(s->ey_m, -t.hist_hi_m, t.hist_hi_m, bins);
      ++m;
    }
  }
  return t;
}

}  // namespace uwb::follow
