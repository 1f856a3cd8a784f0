// `uwbkit follow SCENARIO.yaml -o DIR`: the closed-loop UAV leader-follower of thesis 3.1
// (docs/follow.md). The simulator's DS-TWR ranges between the leader's tag and the UAV's three
// anchors feed the on-board follower (fix, relative Kalman filter (3.6), p_d, set-point, stop
// rule), whose set-points fly the UAV. Writes:
//   DIR/follow.csv      one row per follower step: truth beside estimate, set-point, status
//   DIR/records.jsonl   everything the simulated radios emitted (ranges, twr, truth, imu)
//   DIR/summary.json    tracking error (Fig. 3.10's x - x_f, y - y_f), distances, counters
//   DIR/follow.png      the paths, and the tracking-error histograms of Fig. 3.10 (gnuplot)
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "command.hpp"
#include "common.hpp"
#include "uwb/follow/calibration.hpp"
#include "uwb/io/calibration_file.hpp"
#include "uwb/io/record_dir.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/io/scenario_override.hpp"
#include "uwb/sim/follow_loop.hpp"
#include "uwb/sim/follow_tracking.hpp"

namespace uwbkit {
namespace {

namespace fs = std::filesystem;

struct FollowArgs {
  std::string scenario;
  std::string out;
  std::string calibration;
  std::string uav = "uav";
  std::string leader;
  std::string method = "nlls";
  std::string fix_cov = "mc";
  std::int64_t fix_cov_trials = 4000;
  double distance_m = 2.0;
  int repeats = 5;
  double tag_height_m = 0;
  double latency_s = 0.02;
  double gain = 1.0;
  double max_speed_mps = 2.0;
  double retreat = 0;
  double from_s = 5.0;
  std::optional<double> duration_s;
  std::optional<std::uint64_t> seed;
  std::optional<double> check_rmse_m;
  bool literal = false;
  bool quiet = false;
};

uwb::follow::LeaderMethod parse_method(const std::string& m) {
  if (m == "lls") return uwb::follow::LeaderMethod::kLinear;
  if (m == "nlls") return uwb::follow::LeaderMethod::kGaussNewton;
  if (m == "lm") return uwb::follow::LeaderMethod::kLevenbergMarquardt;
  throw std::invalid_argument("--method: must be lls, nlls or lm (got '" + m + "')");
}

// The calibration the follower compensates with: the file's anchors matched to the UAV's by id,
// or the thesis's Table 3.1 in anchor order.
std::vector<uwb::model::RangeModel> load_models(const FollowArgs& a,
                                                const std::vector<std::string>& anchor_ids,
                                                std::string& source) {
  if (a.calibration.empty()) {
    if (anchor_ids.size() != 3)
      throw std::invalid_argument("--calibration: the scenario's UAV has " +
                                  std::to_string(anchor_ids.size()) +
                                  " anchors; the thesis's Table 3.1 has 3, give a file");
    source = "thesis Table 3.1 (no --calibration)";
    return uwb::follow::thesis_table_3_1().range_models();
  }
  const uwb::io::CalibrationFile cal = uwb::io::read_calibration(a.calibration);
  std::vector<uwb::model::RangeModel> all = cal.calibration.range_models();
  std::vector<uwb::model::RangeModel> out;
  for (const std::string& id : anchor_ids) {
    std::size_t k = 0;
    while (k < cal.ids.size() && cal.ids[k] != id) ++k;
    if (k == cal.ids.size())
      throw uwb::io::InputError(a.calibration, 0, "anchors",
                                "no entry for the UAV's anchor '" + id + "'");
    if (cal.calibration.anchors[k].status != uwb::SolveStatus::kOk)
      throw uwb::io::InputError(a.calibration, 0, "anchors",
                                "anchor '" + id + "' has status " +
                                    std::string(uwb::to_string(cal.calibration.anchors[k].status)));
    out.push_back(all[k]);
  }
  source = a.calibration;
  return out;
}

void write_csv(const fs::path& path, const uwb::sim::FollowLoopResult& r) {
  std::ofstream f(path);
  f << "t,uav_x,uav_y,uav_z,uav_yaw_rad,leader_x,leader_y,leader_z,true_x_u,true_y_u,"
       "fix_x_u,fix_y_u,fix_status,kf_x_u,kf_y_u,kf_var_x,kf_var_y,leader_vx_u,leader_vy_u,"
       "pd_x_u,pd_y_u,vcmd_x_u,vcmd_y_u,yaw_rate_cmd_rps,distance_m,update,stopped,ranges\n";
  char buf[640];
  for (const auto& row : r.steps) {
    const auto& s = row.step;
    std::snprintf(buf, sizeof buf,
                  "%.6f,%.4f,%.4f,%.4f,%.5f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%.4f,%.4f,%.6f,"
                  "%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.4f,%s,%d,%d\n",
                  s.t, row.uav_p.x(), row.uav_p.y(), row.uav_p.z(), row.uav_yaw_rad,
                  row.leader_p.x(), row.leader_p.y(), row.leader_p.z(), row.true_uav_p_leader.x(),
                  row.true_uav_p_leader.y(), s.fix.uav_p_leader.x(), s.fix.uav_p_leader.y(),
                  std::string(uwb::to_string(s.fix.status)).c_str(), s.uav_p_leader.x(),
                  s.uav_p_leader.y(), s.cov_m2(0, 0), s.cov_m2(1, 1), s.leader_v_mps.x(),
                  s.leader_v_mps.y(), s.uav_p_desired.x(), s.uav_p_desired.y(), s.v_cmd_mps.x(),
                  s.v_cmd_mps.y(), s.yaw_rate_cmd_rps, row.true_distance_m,
                  s.tracking ? std::string(uwb::filter::to_string(s.update)).c_str() : "none",
                  s.stopped ? 1 : 0, row.ranges_used);
    f << buf;
  }
  if (!f) throw uwb::io::InputError(path.string(), 0, "", "cannot write").with_kind("io");
}

// Two panels: the paths in the site (leader, UAV), and Fig. 3.10's histograms of the tracking
// error x - x_f and y - y_f (after `from_s`).
void plot(const fs::path& png, const uwb::sim::FollowLoopResult& r, double from_s,
          const std::string& title) {
  const fs::path script = png.string() + ".gp";
  std::ofstream gp(script);
  gp << "set terminal pngcairo size 1400,620\nset output '" << png.string() << "'\n"
     << "set multiplot layout 1,2 title '" << title << "'\n$paths << EOD\n";
  for (const auto& row : r.steps)
    gp << row.leader_p.x() << ' ' << row.leader_p.y() << ' ' << row.uav_p.x() << ' '
       << row.uav_p.y() << '\n';
  gp << "EOD\n$err << EOD\n";
  for (const uwb::Vec2& e : uwb::sim::tracking_errors(r, from_s))
    gp << e.x() << ' ' << e.y() << '\n';
  gp << "EOD\n"
     << "set title 'paths (site frame)'\nset size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
     << "set grid\nset key outside bottom center horizontal\n"
     << "plot $paths using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'leader (truth)', \\\n"
     << "  $paths using 3:4 with lines lw 2 lc rgb '#d62728' title 'UAV'\n"
     << "set title 'tracking error of the KF (Fig. 3.10)'\nset size noratio\n"
     << "set xlabel 'error [m]'\nset ylabel 'steps'\nset style fill transparent solid 0.5\n"
     << "bw = 0.02\nbin(x) = bw * floor(x / bw + 0.5)\nset xrange [-0.6:0.6]\n"
     << "plot $err using (bin($1)):(1) smooth frequency with boxes lc rgb '#1f77b4' "
        "title 'x - x_f', \\\n"
     << "  $err using (bin($2)):(1) smooth frequency with boxes lc rgb '#d62728' "
        "title 'y - y_f'\n"
     << "unset multiplot\n";
  gp.close();
  run_gnuplot(script.string(), png.string());
  fs::remove(script);
}

int run_follow(const FollowArgs& a) {
  if (a.repeats < 1) throw std::invalid_argument("--repeats: must be >= 1");
  const std::string text = read_text(a.scenario);
  uwb::sim::Scenario s = uwb::io::parse_scenario(text, a.scenario, a.seed);
  if (a.duration_s) {
    const std::string changed =
        uwb::io::apply_overrides(text, a.scenario, {.duration_s = a.duration_s, .group_count = {}});
    s = uwb::io::parse_scenario(changed, a.scenario, a.seed);
  }

  uwb::sim::FollowLoopOptions o;
  o.uav = a.uav;
  o.leader_tag = a.leader;
  o.seed = a.seed;
  o.command_latency_s = a.latency_s;
  o.assumed_tag_height_m = a.tag_height_m;
  o.follower.method = parse_method(a.method);
  o.follower.repeats = a.repeats;
  o.follower.desired_distance_m = a.distance_m;
  o.follower.gain_per_s = a.gain;
  o.follower.max_speed_mps = a.max_speed_mps;
  o.follower.retreat_gain_per_s = a.retreat;
  o.follower.predict_motion = !a.literal;
  if (a.fix_cov == "mc")
    o.fix_cov_trials = a.fix_cov_trials;
  else if (a.fix_cov == "solver")
    o.follower.use_solver_cov = true;
  else if (a.fix_cov != "thesis")
    throw std::invalid_argument("--fix-cov: must be mc, thesis or solver (got '" + a.fix_cov + "')");

  // The UAV's anchors, in scenario order: needed first to match the calibration by id.
  uwb::sim::FollowRig rig;
  try {
    rig = uwb::sim::follow_rig(s, a.uav, a.leader);
  } catch (const std::invalid_argument& e) {
    throw uwb::io::InputError(a.scenario, 0, "", e.what()).with_kind("inconsistent");
  }
  std::string cal_source;
  o.models = load_models(a, rig.anchor_ids, cal_source);

  fs::create_directories(a.out);
  const fs::path dir(a.out);
  uwb::io::RecordDirWriter writer(dir, false, uwb::sim::payload_keys(s));
  o.on_record = [&](const uwb::Record& r) { writer.write(r); };
  Progress progress("follow", static_cast<std::size_t>(s.duration_s * 1000));
  if (!a.quiet) o.progress = [&](double t) { progress.update(static_cast<std::size_t>(t * 1000)); };

  uwb::sim::FollowLoopResult r;
  try {
    r = uwb::sim::run_follow_loop(s, o);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind("options: ", 0) == 0) throw;
    throw uwb::io::InputError(a.scenario, 0, "", what).with_kind("inconsistent");
  }
  writer.close();
  progress.finish();
  const uwb::sim::FollowLoopSummary sum = uwb::sim::summarize(r, a.from_s);

  write_csv(dir / "follow.csv", r);
  const std::uint64_t seed = a.seed.value_or(s.seed);
  const auto& c = r.counters;
  nlohmann::json j = {
      {"scenario", s.name},
      {"seed", seed},
      {"duration_s", s.duration_s},
      {"calibration", cal_source},
      {"method", a.method},
      {"repeats", a.repeats},
      {"desired_distance_m", a.distance_m},
      {"retreat_gain_per_s", a.retreat},
      {"assumed_tag_height_m", a.tag_height_m},
      {"command_latency_s", a.latency_s},
      {"fix_cov", a.fix_cov},
      {"fix_cov_m2", {r.fix_cov_m2(0, 0), r.fix_cov_m2(0, 1), r.fix_cov_m2(1, 1)}},
      {"scored_from_s", a.from_s},
      {"steps", r.steps.size()},
      {"ranges", r.ranges},
      {"tracking_error",
       {{"n", sum.n},
        {"mean_x_m", sum.track_mean_m.x()},
        {"mean_y_m", sum.track_mean_m.y()},
        {"sigma_x_m", sum.track_sigma_m.x()},
        {"sigma_y_m", sum.track_sigma_m.y()},
        {"rmse_m", sum.track_rmse_m},
        {"p95_m", sum.track_p95_m}}},
      {"fix_rmse_m", sum.fix_rmse_m},
      {"distance_m",
       {{"mean", sum.distance_mean_m}, {"min", sum.distance_min_m}, {"max", sum.distance_max_m}}},
      {"stopped_fraction", sum.stopped_fraction},
      {"counters",
       {{"steps", c.steps},
        {"bad_fixes", c.bad_fixes},
        {"gated", c.gated},
        {"reopened", c.reopened},
        {"restarts", c.restarts},
        {"stops", c.stops},
        {"dropped_ranges", c.dropped_ranges}}},
      {"twr_exchanges", r.stats.twr_exchanges},
      {"twr_failed", r.stats.twr_failed}};
  std::ofstream(dir / "summary.json") << j.dump(2) << "\n";
  char title[256];
  std::snprintf(title, sizeof title, "%s (seed %llu): tracking RMSE %.3f m, distance %.2f m mean",
                s.name.c_str(), static_cast<unsigned long long>(seed), sum.track_rmse_m,
                sum.distance_mean_m);
  plot(dir / "follow.png", r, a.from_s, title);

  std::printf("follow %s (seed %llu, %.3g s): %zu steps from %llu ranges; calibration: %s\n",
              s.name.c_str(), static_cast<unsigned long long>(seed), s.duration_s, r.steps.size(),
              static_cast<unsigned long long>(r.ranges), cal_source.c_str());
  if (!o.follower.use_solver_cov)
    std::printf("  R of the KF (%s): [%.4f %.4f; %.4f %.4f] m^2\n",
                a.fix_cov == "mc" ? "Monte Carlo of this rig's fix error" : "thesis 3.1.2",
                r.fix_cov_m2(0, 0), r.fix_cov_m2(0, 1), r.fix_cov_m2(1, 0), r.fix_cov_m2(1, 1));
  std::printf("  tracking error (t >= %.3g s, %zu steps): x %+.3f +- %.3f m, y %+.3f +- %.3f m, "
              "RMSE %.3f m, p95 %.3f m; raw fixes RMSE %.3f m\n",
              a.from_s, sum.n, sum.track_mean_m.x(), sum.track_sigma_m.x(), sum.track_mean_m.y(),
              sum.track_sigma_m.y(), sum.track_rmse_m, sum.track_p95_m, sum.fix_rmse_m);
  std::printf("  UAV-leader distance: mean %.2f m, min %.2f, max %.2f (d* = %.2f m); stopped "
              "%.1f %% of steps; gated %llu, bad fixes %llu, restarts %llu\n",
              sum.distance_mean_m, sum.distance_min_m, sum.distance_max_m, a.distance_m,
              100 * sum.stopped_fraction, static_cast<unsigned long long>(c.gated),
              static_cast<unsigned long long>(c.bad_fixes),
              static_cast<unsigned long long>(c.restarts));
  std::printf("  wrote %s, %s, %s, %s\n", (dir / "follow.csv").string().c_str(),
              (dir / "records.jsonl").string().c_str(), (dir / "summary.json").string().c_str(),
              (dir / "follow.png").string().c_str());
  if (sum.n == 0) {
    std::fprintf(stderr, "follow: the follower never had an estimate\n");
    return kExitFailure;
  }
  if (a.check_rmse_m && !(sum.track_rmse_m <= *a.check_rmse_m)) {
    std::fprintf(stderr, "follow: tracking RMSE %.3f m above --check-rmse %.3f m\n",
                 sum.track_rmse_m, *a.check_rmse_m);
    return kExitFailure;
  }
  return kExitOk;
}

const Command kFollow{
    "follow",
    "Closed-loop UAV leader-follower (thesis 3.1): simulated DS-TWR -> fix -> KF -> set-point",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<FollowArgs>();
      sub.add_option("scenario", a->scenario, "Scenario (YAML, e.g. scenarios/leader-follower.yaml)")
          ->required()->check(CLI::ExistingFile);
      sub.add_option("-o,--out", a->out, "Output folder (created)")->required();
      sub.add_option("--calibration", a->calibration,
                     "Anchor calibration file (`uwbkit calibrate`; default: thesis Table 3.1)")
          ->check(CLI::ExistingFile);
      sub.add_option("--uav", a->uav, "Body that carries the anchors")->capture_default_str();
      sub.add_option("--leader", a->leader, "The leader's tag (default: the scenario's only tag)");
      sub.add_option("--method", a->method, "Fix: lls (3.4), nlls (3.5, Gauss-Newton) or lm")
          ->capture_default_str();
      sub.add_option("--distance", a->distance_m, "d*: following distance [m]")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--repeats", a->repeats, "m_i: ranges per anchor per fix")
          ->capture_default_str();
      sub.add_option("--tag-height", a->tag_height_m,
                     "Tag height above the floor the follower assumes (z = h projection; thesis 0)")
          ->capture_default_str();
      sub.add_option("--latency", a->latency_s, "Set-point to motion latency [s]")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--gain", a->gain, "k_p of the velocity set-point [1/s]")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--max-speed", a->max_speed_mps, "Set-point speed limit [m/s]")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--retreat", a->retreat,
                     "Closer than d*: back away at this gain [1/s] (0: stop only, as the thesis)")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--fix-cov", a->fix_cov,
                     "R of the KF: mc (Monte Carlo of this rig's fix error), thesis (3.1.2's R) "
                     "or solver (each fix's own covariance)")
          ->capture_default_str();
      sub.add_option("--fix-cov-trials", a->fix_cov_trials, "Trials of the mc estimate of R")
          ->check(CLI::Range(std::int64_t{2}, std::int64_t{10000000}))->capture_default_str();
      sub.add_flag("--literal", a->literal,
                   "Eq. (3.6) as printed: no UAV-displacement input to the KF prediction");
      sub.add_option("--from", a->from_s, "Score the tracking error from this time [s]")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--duration", a->duration_s, "Simulated seconds (overrides duration_s)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--seed", a->seed, "Seed (overrides the scenario's)");
      sub.add_option("--check-rmse", a->check_rmse_m,
                     "Exit 1 when the tracking RMSE is above this [m] (for scripts and CI)")
          ->check(CLI::PositiveNumber);
      sub.add_flag("-q,--quiet", a->quiet, "No progress line");
      sub.callback([a, &exit_code] { exit_code = run_follow(*a); });
    }};

}  // namespace
}  // namespace uwbkit
