// Study tables that live in the library today: Table 3.5's two Monte-Carlo simulations
// (swarm/table35.hpp) and the closed leader-follower loop of thesis 3.1 (sim/follow_loop.hpp).
// Each returns its per-trial / per-step arrays; the summaries are the library's.
#include <optional>
#include <string>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/follow_loop.hpp"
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

}  // namespace

void bind_studies(py::module_& m) {
  m.def("table35_infra_error", &infra_error_trials, doc("table35_infra_error"), py::arg("mu_eta_m") = 0.0, py::arg("sigma_eta_m") = 0.1,
        py::arg("seed") = 1, py::arg("trials") = 1000);
  m.def("table35_ranging", &ranging_trials, doc("table35_ranging"), py::arg("mu_rho_m") = 0.0, py::arg("sigma_rho_m") = 0.1,
        py::arg("seed") = 1, py::arg("trials") = 100, py::arg("epochs") = 60);
  m.def("follow_loop", &follow_loop, doc("follow_loop"), py::arg("scenario"), py::arg("seed") = py::none(), py::arg("t_from") = 0.0);
}

}  // namespace uwbpy
