// Study tables: Table 3.5's two Monte-Carlo simulations (swarm/table35.hpp), the closed
// leader-follower loop of thesis 3.1 (sim/follow_loop.hpp), WAY's Table 2.2
// (sim/way_montecarlo.hpp), the channel-capacity study (sim/scalability.hpp) and the DTDoA
// uncertainty and Delta studies (sim/dtdoa_study.hpp). Each returns arrays or a table of
// columns; the numbers are the library's, as `uwbkit study` prints them.
#include <optional>
#include <string>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/follow/fix_error_study.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/dtdoa_study.hpp"
#include "uwb/sim/follow_loop.hpp"
#include "uwb/sim/follow_tracking.hpp"
#include "uwb/sim/scalability.hpp"
#include "uwb/sim/way_montecarlo.hpp"
#include "uwb/swarm/table35.hpp"

namespace uwbpy {
namespace {

namespace swarm = uwb::swarm;

py::dict infra_error_trials(double mu_eta_m, double sigma_eta_m, std::uint64_t seed, std::int64_t trials) {
  swarm::InfraErrorScenario sc;
  sc.mu_eta_m = mu_eta_m;
  sc.sigma_eta_m = sigma_eta_m;
  if (const std::string e = sc.validate(); !e.empty()) throw py::value_error(e);
  if (trials < 0) throw py::value_error("trials: must be >= 0");
  std::vector<swarm::GroundTrial> t;
  {
    py::gil_scoped_release release;
    t = swarm::run_infra_error_trials(sc, seed, 0, trials);
  }
  auto err = new_f64({trials, 2});
  py::array_t<std::int8_t> status(trials);
  for (std::int64_t k = 0; k < trials; ++k) {
    err.mutable_at(k, 0) = t[static_cast<std::size_t>(k)].error_m.x();
    err.mutable_at(k, 1) = t[static_cast<std::size_t>(k)].error_m.y();
    status.mutable_at(k) = static_cast<std::int8_t>(t[static_cast<std::size_t>(k)].status);
  }
  py::dict d;
  d["ground_error_m"] = err;
  d["status"] = status;
  return d;
}

py::dict ranging_trials(double mu_rho_m, double sigma_rho_m, std::uint64_t seed, std::int64_t trials, int epochs) {
  swarm::RangingScenario sc;
  sc.mission.range_bias_m = mu_rho_m;
  sc.mission.range_sigma_m = sigma_rho_m;
  sc.epochs = epochs;
  if (const std::string e = sc.validate(); !e.empty()) throw py::value_error(e);
  if (trials < 0) throw py::value_error("trials: must be >= 0");
  std::vector<swarm::RangingTrial> t;
  {
    py::gil_scoped_release release;
    t = swarm::run_ranging_trials(sc, seed, 0, trials);
  }
  const py::ssize_t q = t.empty() ? 0 : static_cast<py::ssize_t>(t[0].uav_error_m.size());
  auto uav = new_f64({trials, q, 2});
  auto ground = new_f64({trials, 2});
  py::array_t<std::int8_t> gs(trials), is(trials);
  py::array_t<std::int64_t> swaps(trials);
  for (std::int64_t k = 0; k < trials; ++k) {
    const auto& r = t[static_cast<std::size_t>(k)];
    for (py::ssize_t i = 0; i < q; ++i)
      for (int a = 0; a < 2; ++a) uav.mutable_at(k, i, a) = r.uav_error_m[static_cast<std::size_t>(i)](a);
    ground.mutable_at(k, 0) = r.ground.error_m.x();
    ground.mutable_at(k, 1) = r.ground.error_m.y();
    gs.mutable_at(k) = static_cast<std::int8_t>(r.ground.status);
    is.mutable_at(k) = static_cast<std::int8_t>(r.infra_status);
    swaps.mutable_at(k) = r.swaps;
  }
  py::dict d;
  d["uav_error_m"] = uav;
  d["ground_error_m"] = ground;
  d["ground_status"] = gs;
  d["infra_status"] = is;
  d["swaps"] = swaps;
  return d;
}

py::dict follow_loop(const std::string& scenario_path, std::optional<std::uint64_t> seed, double t_from) {
  uwb::sim::Scenario s = uwb::io::read_scenario(scenario_path, seed);
  uwb::sim::FollowLoopOptions o;
  o.seed = seed;
  if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
  uwb::sim::FollowLoopResult r;
  uwb::sim::FollowLoopSummary sum;
  {
    py::gil_scoped_release release;
    r = uwb::sim::run_follow_loop(std::move(s), o);
    sum = uwb::sim::summarize(r, t_from);
  }
  const py::ssize_t n = static_cast<py::ssize_t>(r.steps.size());
  auto t = new_f64({n}), uav = new_f64({n, 3}), leader = new_f64({n, 3}), est = new_f64({n, 2}),
       truth = new_f64({n, 2}), fix = new_f64({n, 2}), dist = new_f64({n});
  py::array_t<bool> tracking(n);
  py::array_t<std::int8_t> fix_status(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    const auto& st = r.steps[static_cast<std::size_t>(k)];
    t.mutable_at(k) = st.step.t;
    for (int a = 0; a < 3; ++a) {
      uav.mutable_at(k, a) = st.uav_p(a);
      leader.mutable_at(k, a) = st.leader_p(a);
    }
    for (int a = 0; a < 2; ++a) {
      est.mutable_at(k, a) = st.step.uav_p_leader(a);
      truth.mutable_at(k, a) = st.true_uav_p_leader(a);
      fix.mutable_at(k, a) = st.step.fix.uav_p_leader(a);
    }
    dist.mutable_at(k) = st.true_distance_m;
    tracking.mutable_at(k) = st.step.tracking;
    fix_status.mutable_at(k) = static_cast<std::int8_t>(st.step.fix.status);
  }
  py::dict d;
  d["t"] = t;
  d["uav_p"] = uav;
  d["leader_p"] = leader;
  d["uav_p_leader"] = est;
  d["true_uav_p_leader"] = truth;
  d["fix_uav_p_leader"] = fix;
  d["fix_status"] = fix_status;
  d["tracking"] = tracking;
  d["true_distance_m"] = dist;
  py::dict summary;
  summary["n"] = sum.n;
  summary["track_rmse_m"] = sum.track_rmse_m;
  summary["track_p95_m"] = sum.track_p95_m;
  summary["fix_rmse_m"] = sum.fix_rmse_m;
  summary["distance_mean_m"] = sum.distance_mean_m;
  summary["stopped_fraction"] = sum.stopped_fraction;
  d["summary"] = summary;
  return d;
}


// A table of rows as a dict of columns: column(name, fn) gathers fn(row) over the rows.
template <class Row>
struct Columns {
  const std::vector<Row>& rows;
  py::dict out;
  template <class F>
  void f64(const char* name, F fn) {
    auto a = new_f64({static_cast<py::ssize_t>(rows.size())});
    for (std::size_t i = 0; i < rows.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = fn(rows[i]);
    out[name] = a;
  }
  template <class F>
  void i64(const char* name, F fn) {
    py::array_t<std::int64_t> a(static_cast<py::ssize_t>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i)
      a.mutable_at(static_cast<py::ssize_t>(i)) = static_cast<std::int64_t>(fn(rows[i]));
    out[name] = a;
  }
  template <class F>
  void str(const char* name, F fn) {
    py::list a;
    for (const Row& r : rows) a.append(py::str(std::string(fn(r))));
    out[name] = a;
  }
};

py::dict way_table22(std::uint64_t seed, std::int64_t trials, std::optional<std::vector<double>> sigma_rho_m) {
  uwb::relative::WayMonteCarloOptions o;
  if (sigma_rho_m) o.sigma_rho_m = *sigma_rho_m;
  if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
  if (trials < 0) throw py::value_error("trials: must be >= 0");
  std::vector<uwb::relative::WayTableRow> rows;
  {
    py::gil_scoped_release release;
    rows = uwb::sim::way_table22(o, seed, trials);
  }
  Columns<uwb::relative::WayTableRow> c{rows, {}};
  c.f64("sigma_rho_m", [](const auto& r) { return r.sigma_rho_m; });
  c.i64("trials", [](const auto& r) { return r.trials; });
  c.i64("usable", [](const auto& r) { return r.usable; });
  c.i64("wrong_flip", [](const auto& r) { return r.wrong_flip; });
  c.i64("degenerate", [](const auto& r) { return r.degenerate; });
  c.i64("no_turn", [](const auto& r) { return r.no_turn; });
  const auto n = static_cast<py::ssize_t>(rows.size());
  constexpr auto k = static_cast<py::ssize_t>(uwb::relative::kWayTableStatic);
  auto mu = new_f64({n, k, 2}), sd = new_f64({n, k, 2}), frame = new_f64({n, k});
  for (py::ssize_t i = 0; i < n; ++i)
    for (py::ssize_t j = 0; j < k; ++j) {
      const auto& r = rows[static_cast<std::size_t>(i)];
      for (int a = 0; a < 2; ++a) {
        mu.mutable_at(i, j, a) = r.mu_m[static_cast<std::size_t>(j)](a);
        sd.mutable_at(i, j, a) = r.sd_m[static_cast<std::size_t>(j)](a);
      }
      frame.mutable_at(i, j) = r.frame_rms_m[static_cast<std::size_t>(j)];
    }
  c.out["mu_m"] = mu;
  c.out["sd_m"] = sd;
  c.out["frame_rms_m"] = frame;
  return c.out;
}

py::dict scalability(std::uint64_t seed, int max_sim_tags, double max_tags, double blink_rate_hz) {
  uwb::sim::ScalabilityOptions o;
  o.seed = seed;
  o.max_sim_tags = max_sim_tags;
  o.max_tags = max_tags;
  o.blink_rate_hz = blink_rate_hz;
  uwb::sim::validate(o);  // std::invalid_argument naming the field -> ValueError
  uwb::sim::ScalabilityTable t;
  {
    py::gil_scoped_release release;
    t = uwb::sim::scalability_study(o);
  }
  Columns<uwb::sim::ScalabilityRow> c{t.rows, {}};
  c.f64("n_tags", [](const auto& r) { return r.n_tags; });
  c.str("scheme", [](const auto& r) { return uwb::sim::to_string(r.scheme); });
  c.i64("simulated", [](const auto& r) { return r.simulated ? 1 : 0; });
  c.f64("rate_hz", [](const auto& r) { return r.rate_hz; });
  c.f64("min_tag_rate_hz", [](const auto& r) { return r.min_tag_rate_hz; });
  c.f64("occupancy", [](const auto& r) { return r.occupancy; });
  c.f64("analytic_rate_hz", [](const auto& r) { return r.analytic_rate_hz; });
  c.f64("analytic_occupancy", [](const auto& r) { return r.analytic_occupancy; });
  c.i64("frames", [](const auto& r) { return r.frames; });
  c.i64("collisions", [](const auto& r) { return r.collisions; });
  return c.out;
}

uwb::sim::DtdoaStudyOptions dtdoa_study_options(std::uint64_t seed, int cycles, double tolerance) {
  uwb::sim::DtdoaStudyOptions o;
  o.seed = seed;
  o.cycles = cycles;
  o.tolerance = tolerance;
  uwb::sim::validate(o);
  return o;
}

py::dict dtdoa_uncertainty(const std::string& scenario_path, std::uint64_t seed, int cycles, double tolerance) {
  const uwb::sim::Scenario lab = uwb::io::read_scenario(scenario_path);
  const uwb::sim::DtdoaStudyOptions o = dtdoa_study_options(seed, cycles, tolerance);
  uwb::sim::DtdoaUncertaintyTable t;
  {
    py::gil_scoped_release release;
    t = uwb::sim::dtdoa_uncertainty_study(lab, o);
  }
  Columns<uwb::sim::DtdoaUncertaintyRow> c{t.rows, {}};
  c.str("anchor", [](const auto& r) { return r.anchor; });
  c.f64("sim_clean_sd_m", [](const auto& r) { return r.sim_clean_sd_m; });
  c.f64("propagation_sd_m", [](const auto& r) { return r.propagation_sd_m; });
  c.f64("deviation", [](const auto& r) { return r.deviation; });
  c.f64("thesis_247_sd_m", [](const auto& r) { return r.thesis_247_sd_m; });
  c.f64("sim_hanyang_sd_m", [](const auto& r) { return r.sim_hanyang_sd_m; });
  c.f64("hanyang_bias_m", [](const auto& r) { return r.hanyang_bias_m; });
  c.f64("crlb_m2", [](const auto& r) { return r.crlb_m2; });
  c.i64("n_clean", [](const auto& r) { return r.n_clean; });
  c.out["pass"] = t.pass;
  return c.out;
}

py::dict dtdoa_delta(const std::string& scenario_path, std::uint64_t seed, int cycles) {
  const uwb::sim::Scenario lab = uwb::io::read_scenario(scenario_path);
  const uwb::sim::DtdoaStudyOptions o = dtdoa_study_options(seed, cycles, 0.25);
  std::vector<uwb::sim::DtdoaDeltaRow> rows;
  {
    py::gil_scoped_release release;
    rows = uwb::sim::dtdoa_delta_study(lab, o);
  }
  Columns<uwb::sim::DtdoaDeltaRow> c{rows, {}};
  c.str("case", [](const auto& r) { return r.case_name; });
  c.f64("slot_s", [](const auto& r) { return r.slot_s; });
  c.f64("skew_walk_ppm", [](const auto& r) { return r.skew_walk_ppm; });
  c.i64("fixes", [](const auto& r) { return r.fixes; });
  c.f64("sd_x_m", [](const auto& r) { return r.sd_x_m; });
  c.f64("sd_y_m", [](const auto& r) { return r.sd_y_m; });
  c.f64("p50_m", [](const auto& r) { return r.p50_m; });
  c.f64("p99_m", [](const auto& r) { return r.p99_m; });
  return c.out;
}


// ---- the follow studies (Figs 3.6-3.8) and Table 3.5 as a whole, dtdoa-moving ---------------

uwb::follow::FixErrorScenario follow_base(double baseline_m, double height_m, double min_distance_m,
                                          double max_distance_m) {
  uwb::follow::FixErrorScenario s;
  s.baseline_m = baseline_m;
  s.height_m = height_m;
  s.min_distance_m = min_distance_m;
  s.max_distance_m = max_distance_m;
  if (const std::string e = s.validate(); !e.empty()) throw py::value_error(e);
  return s;
}

// One estimator's summary as columns "<prefix>_mean_error_m", ... over rows.
template <class Row, class Get>
void summary_columns(Columns<Row>& c, const std::string& prefix, Get get) {
  const auto name = [&](const char* s) { return prefix + "_" + s; };
  const auto put = [&](const std::string& n, auto fn) {
    auto a = new_f64({static_cast<py::ssize_t>(c.rows.size())});
    for (std::size_t i = 0; i < c.rows.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = fn(get(c.rows[i]));
    c.out[py::str(n)] = a;
  };
  using S = uwb::follow::FixErrorSummary;
  put(name("trials"), [](const S& s) { return static_cast<double>(s.st.trials); });
  put(name("usable"), [](const S& s) { return static_cast<double>(s.st.usable); });
  put(name("mean_error_m"), [](const S& s) { return s.st.mean_error_m; });
  put(name("rms_error_m"), [](const S& s) { return s.st.rms_error_m; });
  put(name("p50_m"), [](const S& s) { return s.p50_m; });
  put(name("p95_m"), [](const S& s) { return s.p95_m; });
  put(name("r_xx_m2"), [](const S& s) { return s.st.cov_m2(0, 0); });
  put(name("r_xy_m2"), [](const S& s) { return s.st.cov_m2(0, 1); });
  put(name("r_yy_m2"), [](const S& s) { return s.st.cov_m2(1, 1); });
}

py::dict follow_baseline(std::uint64_t seed, std::int64_t trials, double height_m, double min_d, double max_d) {
  const auto base = follow_base(uwb::follow::kThesisBaseline_m, height_m, min_d, max_d);
  uwb::follow::BaselineTable t;
  {
    py::gil_scoped_release release;
    t = uwb::follow::baseline_study(base, trials, uwb::follow::serial_fix_error_runner(seed));
  }
  Columns<uwb::follow::BaselineRow> c{t.rows, {}};
  c.f64("baseline_m", [](const auto& r) { return r.baseline_m; });
  summary_columns(c, "lls", [](const auto& r) -> const auto& { return r.s.lls; });
  summary_columns(c, "nlls", [](const auto& r) -> const auto& { return r.s.nlls; });
  c.out["mean_decreases"] = t.mean_decreases;
  c.out["nlls_below_lls"] = t.nlls_below_lls;
  return c.out;
}

py::dict follow_bias(std::uint64_t seed, std::int64_t trials, double baseline_m, double height_m, double min_d,
                     double max_d) {
  const auto base = follow_base(baseline_m, height_m, min_d, max_d);
  uwb::follow::BiasTable t;
  {
    py::gil_scoped_release release;
    t = uwb::follow::bias_study(base, trials, uwb::follow::serial_fix_error_runner(seed));
  }
  Columns<uwb::follow::BiasRow> c{t.rows, {}};
  c.f64("bias_m", [](const auto& r) { return r.bias_m; });
  summary_columns(c, "lls", [](const auto& r) -> const auto& { return r.s.lls; });
  summary_columns(c, "nlls", [](const auto& r) -> const auto& { return r.s.nlls; });
  return c.out;
}

py::dict follow_repeats(std::uint64_t seed, std::int64_t trials, double baseline_m, double height_m, double min_d,
                        double max_d) {
  const auto base = follow_base(baseline_m, height_m, min_d, max_d);
  uwb::follow::RepeatsTable t;
  {
    py::gil_scoped_release release;
    t = uwb::follow::repeats_study(base, trials, uwb::follow::serial_fix_error_runner(seed));
  }
  const std::vector<uwb::follow::RepeatsRow> fig38(t.fig38.begin(), t.fig38.end());
  Columns<uwb::follow::RepeatsRow> f{fig38, {}};
  f.i64("n_rep", [](const auto& r) { return r.n_rep; });
  summary_columns(f, "lls", [](const auto& r) -> const auto& { return r.s.lls; });
  summary_columns(f, "nlls", [](const auto& r) -> const auto& { return r.s.nlls; });
  Columns<uwb::follow::VariantRow> v{t.variants, {}};
  v.str("name", [](const auto& r) { return r.name; });
  v.i64("n_rep", [](const auto& r) { return r.n_rep; });
  summary_columns(v, "nlls", [](const auto& r) -> const auto& { return r.s; });
  py::dict d;
  d["fig38"] = f.out;
  d["variants"] = v.out;
  d["trace_ratio"] = t.trace_ratio;
  d["thesis_distance_m"] = t.thesis_distance_m;
  return d;
}

py::dict table35_whole(std::uint64_t seed, std::int64_t trials, int epochs) {
  uwb::swarm::Table35Options o;
  o.seed = seed;
  o.trials = trials;
  o.epochs = epochs;
  if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
  uwb::swarm::Table35 t;
  {
    py::gil_scoped_release release;
    t = uwb::swarm::table35(o);
  }
  Columns<uwb::swarm::Table35Row> c{t.rows, {}};
  c.str("part", [](const auto& r) { return r.part; });
  c.str("entity", [](const auto& r) { return r.entity; });
  c.f64("mu_mm", [](const auto& r) { return r.mu_mm; });
  c.f64("sigma_mm", [](const auto& r) { return r.sigma_mm; });
  c.i64("usable", [](const auto& r) { return r.error_mm.n; });
  c.i64("trials", [](const auto& r) { return r.trials; });
  c.f64("mean_x_mm", [](const auto& r) { return r.error_mm.mean_m.x(); });
  c.f64("mean_y_mm", [](const auto& r) { return r.error_mm.mean_m.y(); });
  c.f64("sd_x_mm", [](const auto& r) { return r.error_mm.sd_m.x(); });
  c.f64("sd_y_mm", [](const auto& r) { return r.error_mm.sd_m.y(); });
  c.out["bias_moves_fix"] = t.bias_moves_fix;
  c.out["precision_unchanged"] = t.precision_unchanged;
  c.out["wider_with_sigma_rho"] = t.wider_with_sigma_rho;
  return c.out;
}

py::dict dtdoa_moving(const std::string& scenario_path, std::uint64_t seed, int cycles) {
  const uwb::sim::Scenario lab = uwb::io::read_scenario(scenario_path);
  const uwb::sim::DtdoaStudyOptions o = dtdoa_study_options(seed, cycles, 0.25);
  std::vector<uwb::sim::DtdoaMovingRow> rows;
  {
    py::gil_scoped_release release;
    rows = uwb::sim::dtdoa_moving_study(lab, o);
  }
  Columns<uwb::sim::DtdoaMovingRow> c{rows, {}};
  c.str("channel", [](const auto& r) { return r.channel; });
  c.str("direction", [](const auto& r) { return r.direction; });
  c.i64("fixes", [](const auto& r) { return r.fixes; });
  c.f64("first_mu_x_m", [](const auto& r) { return r.first_mu_x_m; });
  c.f64("mean_mu_x_m", [](const auto& r) { return r.mean_mu_x_m; });
  c.f64("last_mu_x_m", [](const auto& r) { return r.last_mu_x_m; });
  c.f64("sd_x_m", [](const auto& r) { return r.sd_x_m; });
  c.f64("sd_y_m", [](const auto& r) { return r.sd_y_m; });
  return c.out;
}

py::dict follow_tracking(const std::string& scenario_path, const std::string& leader, std::uint64_t seed, int runs,
                         double duration_s) {
  uwb::sim::TrackingLeader l;
  if (leader == "path") l = uwb::sim::TrackingLeader::kScenarioPath;
  else if (leader == "walker") l = uwb::sim::TrackingLeader::kWalker;
  else if (leader == "walker-retreat") l = uwb::sim::TrackingLeader::kWalkerRetreat;
  else throw py::value_error("leader: must be path, walker or walker-retreat (got '" + leader + "')");
  if (runs < 1) throw py::value_error("runs: must be >= 1");
  uwb::sim::FollowTrackingOptions o;
  o.duration_s = duration_s;
  if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
  const uwb::sim::Scenario base = uwb::io::read_scenario(scenario_path);
  uwb::sim::FollowTrackingRow row;
  {
    py::gil_scoped_release release;
    std::vector<uwb::sim::FollowLoopResult> results;
    for (int k = 0; k < runs; ++k)
      results.push_back(uwb::sim::run_follow_tracking(base, l, o, seed + static_cast<std::uint64_t>(k)));
    row = uwb::sim::follow_tracking_row(results, o);
  }
  py::dict d;
  d["steps"] = row.steps;
  d["mean_m"] = py::make_tuple(row.mean_m.x(), row.mean_m.y());
  d["sd_m"] = py::make_tuple(row.sd_m.x(), row.sd_m.y());
  d["rmse_m"] = row.rmse_m;
  d["p95_m"] = row.p95_m;
  d["distance_mean_m"] = row.distance_mean_m;
  d["distance_p5_m"] = row.distance_p5_m;
  d["distance_p95_m"] = row.distance_p95_m;
  auto per_run = new_f64({static_cast<py::ssize_t>(row.runs.size())});
  for (std::size_t k = 0; k < row.runs.size(); ++k) per_run.mutable_at(static_cast<py::ssize_t>(k)) = row.runs[k].track_rmse_m;
  d["run_rmse_m"] = per_run;
  return d;
}

}  // namespace

void bind_studies(py::module_& m) {
  m.def("table35_infra_error", &infra_error_trials, doc("table35_infra_error"), py::arg("mu_eta_m") = 0.0, py::arg("sigma_eta_m") = 0.1,
        py::arg("seed") = 1, py::arg("trials") = 1000);
  m.def("table35_ranging", &ranging_trials, doc("table35_ranging"), py::arg("mu_rho_m") = 0.0, py::arg("sigma_rho_m") = 0.1,
        py::arg("seed") = 1, py::arg("trials") = 100, py::arg("epochs") = 60);
  m.def("follow_loop", &follow_loop, doc("follow_loop"), py::arg("scenario"), py::arg("seed") = py::none(), py::arg("t_from") = 0.0);
  m.def("way_table22", &way_table22, doc("way_table22"), py::arg("seed") = 1, py::arg("trials") = 1000,
        py::arg("sigma_rho_m") = py::none());
  m.def("scalability_study", &scalability, doc("scalability_study"), py::arg("seed") = 1,
        py::arg("max_sim_tags") = 10000, py::arg("max_tags") = 1e6, py::arg("blink_rate_hz") = 10.0);
  m.def("dtdoa_uncertainty_study", &dtdoa_uncertainty, doc("dtdoa_uncertainty_study"), py::arg("scenario"),
        py::arg("seed") = 1, py::arg("cycles") = 5000, py::arg("tolerance") = 0.25);
  m.def("dtdoa_delta_study", &dtdoa_delta, doc("dtdoa_delta_study"), py::arg("scenario"), py::arg("seed") = 1,
        py::arg("cycles") = 5000);
  m.def("follow_baseline_study", &follow_baseline, doc("follow_baseline_study"), py::arg("seed") = 1,
        py::arg("trials") = 52000, py::arg("height_m") = 1.5, py::arg("min_distance_m") = 2.0,
        py::arg("max_distance_m") = 4.0);
  m.def("follow_bias_study", &follow_bias, doc("follow_bias_study"), py::arg("seed") = 1, py::arg("trials") = 4000,
        py::arg("baseline_m") = uwb::follow::kThesisBaseline_m, py::arg("height_m") = 1.5,
        py::arg("min_distance_m") = 2.0, py::arg("max_distance_m") = 4.0);
  m.def("follow_repeats_study", &follow_repeats, doc("follow_repeats_study"), py::arg("seed") = 1,
        py::arg("trials") = 4000, py::arg("baseline_m") = uwb::follow::kThesisBaseline_m, py::arg("height_m") = 1.5,
        py::arg("min_distance_m") = 2.0, py::arg("max_distance_m") = 4.0);
  m.def("table35", &table35_whole, doc("table35"), py::arg("seed") = 1, py::arg("trials") = 5000,
        py::arg("epochs") = 60);
  m.def("dtdoa_moving_study", &dtdoa_moving, doc("dtdoa_moving_study"), py::arg("scenario"), py::arg("seed") = 1,
        py::arg("cycles") = 5000);
  m.def("follow_tracking_study", &follow_tracking, doc("follow_tracking_study"), py::arg("scenario"),
        py::arg("leader") = "path", py::arg("seed") = 1, py::arg("runs") = 8, py::arg("duration_s") = 120.0);
}

}  // namespace uwbpy
