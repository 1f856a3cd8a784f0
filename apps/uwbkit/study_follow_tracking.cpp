// `uwbkit study follow-tracking`: thesis Fig. 3.10, the histogram of the Kalman filter's
// tracking error x - x_f, y - y_f in the closed loop (sim::run_follow_loop), pooled over seeded
// runs of two leaders: the path of scenarios/leader-follower.yaml (90- and 135-degree turns) and
// the simulator's walking model (sim::make_walker, a random path per seed with sharp turns:
// heading noise 1 rad/s^0.5), the latter also with the retreat extension. Runs go over
// --threads threads; each run depends only on its seed, and results are pooled in run order,
// so the output does not depend on the thread count.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "share.hpp"
#include "study.hpp"
#include "uwb/follow/calibration.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/follow_loop.hpp"
#include "uwb/sim/rng.hpp"

namespace uwbkit {
namespace {

namespace fs = std::filesystem;

struct TrackingArgs {
  std::string scenario = shipped_file("scenarios/leader-follower.yaml").string();
  int runs = 8;
  double duration_s = 120;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string out = "follow-tracking";
  bool quiet = false;
};

// The scenario with the leader on the simulator's walking model and the UAV 2.5 m behind it.
uwb::sim::Scenario with_walker(uwb::sim::Scenario s, std::uint64_t seed) {
  const int b = s.find_body("leader");
  const int u = s.find_body("uav");
  if (b < 0 || u < 0) throw std::invalid_argument("scenario: needs bodies 'leader' and 'uav'");
  uwb::sim::Box area = s.site.bounds;
  area.min += uwb::Vec3(3, 3, 0);
  area.max -= uwb::Vec3(3, 3, 0);
  uwb::sim::WalkerParams wp;
  wp.mean_speed_mps = 1.2;
  wp.turn_sigma_rps = 1.0;
  auto walker = uwb::sim::make_walker(area, 0.0, wp, s.duration_s + 1,
                                      uwb::sim::mix_seed(seed, uwb::sim::stream_id("walker")));
  const uwb::sim::Pose p0 = walker->at(0);
  const uwb::Vec3 behind = p0.p - 2.5 * uwb::Vec3(std::cos(p0.yaw_rad), std::sin(p0.yaw_rad), 0);
  s.bodies[static_cast<std::size_t>(b)].trajectory = walker;
  s.bodies[static_cast<std::size_t>(u)].trajectory = uwb::sim::make_static(
      uwb::Vec3(behind.x(), behind.y(), s.bodies[static_cast<std::size_t>(u)].trajectory->at(0).p.z()),
      p0.yaw_rad);
  for (auto& d : s.devices)
    if (d.body == "leader") d.trajectory = uwb::sim::make_offset(walker, d.offset_body);
  return s;
}

struct Pool {
  std::vector<double> ex, ey, dist;
  std::vector<uwb::sim::FollowLoopSummary> runs;
};

Pool run_all(const uwb::sim::Scenario& base, bool walker, double retreat, const TrackingArgs& a,
             const std::function<void()>& one_done) {
  std::vector<uwb::sim::FollowLoopResult> results(static_cast<std::size_t>(a.runs));
  std::atomic<int> next{0};
  auto work = [&] {
    for (int k; (k = next.fetch_add(1)) < a.runs;) {
      const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(k);
      uwb::sim::Scenario s = walker ? with_walker(base, seed) : base;
      s.duration_s = a.duration_s;
      uwb::sim::FollowLoopOptions o;
      o.models = uwb::follow::thesis_table_3_1().range_models();
      o.fix_cov_trials = 4000;
      o.seed = seed;
      o.follower.retreat_gain_per_s = retreat;
      results[static_cast<std::size_t>(k)] = uwb::sim::run_follow_loop(s, o);
      one_done();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < a.threads; ++i) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  Pool p;
  for (const auto& r : results) {
    p.runs.push_back(uwb::sim::summarize(r, 5.0));
    for (const auto& row : r.steps) {
      if (row.step.t < 5.0 || !row.step.tracking) continue;
      const uwb::Vec2 e = row.true_uav_p_leader - row.step.uav_p_leader;
      p.ex.push_back(e.x());
      p.ey.push_back(e.y());
      p.dist.push_back(row.true_distance_m);
    }
  }
  return p;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double sd(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() > 1 ? std::sqrt(s / static_cast<double>(v.size() - 1)) : 0;
}
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

constexpr double kBin = 0.02, kLo = -0.6, kHi = 0.6;
constexpr int kBins = 60;

std::vector<std::size_t> histogram(const std::vector<double>& v) {
  std::vector<std::size_t> h(kBins + 2, 0);  // [0]: below, [kBins + 1]: above
  for (double x : v) {
    const double f = (x - kLo) / kBin;
    const int i = f < 0 ? 0 : f >= kBins ? kBins + 1 : 1 + static_cast<int>(f);
    ++h[static_cast<std::size_t>(i)];
  }
  return h;
}

int run_tracking(TrackingArgs a) {
  if (a.runs < 1) throw std::invalid_argument("--runs: must be >= 1");
  if (!(a.duration_s > 5)) throw std::invalid_argument("--duration: must be > 5 s (scored from 5 s)");
  if (a.threads < 0) throw std::invalid_argument("--threads: must be >= 0");
  if (a.threads == 0) a.threads = default_threads();
  const uwb::sim::Scenario base = uwb::io::read_scenario(a.scenario);
  std::printf("follow-tracking: seeds %llu..%llu, %d runs x %.0f s per leader, %d threads, scored "
              "from 5 s; Table 3.1 radios and calibration, R by Monte Carlo (4000 trials), "
              "d* = 2 m, m_i = 5, NLLS\n",
              static_cast<unsigned long long>(a.seed),
              static_cast<unsigned long long>(a.seed + static_cast<std::uint64_t>(a.runs) - 1),
              a.runs, a.duration_s, a.threads);
  Progress progress("follow-tracking", 3 * static_cast<std::size_t>(a.runs));
  std::mutex m;
  std::size_t done = 0;
  const std::function<void()> one_done = [&] {
    const std::lock_guard<std::mutex> lock(m);
    ++done;
    if (!a.quiet) progress.update(done);
  };
  const Pool path = run_all(base, false, 0, a, one_done);
  const Pool walk = run_all(base, true, 0, a, one_done);
  const Pool back = run_all(base, true, 2.0, a, one_done);
  if (!a.quiet) progress.finish();

  std::printf("\nFig. 3.10 layout: tracking error of the KF, true - estimate in <U> [m]\n");
  std::printf("%-26s %7s | %8s %7s | %8s %7s | %7s %7s | %s\n", "leader", "steps", "E ex", "sd ex",
              "E ey", "sd ey", "RMSE", "p95", "UAV-leader distance mean / p5 / p95 [m]");
  auto row = [](const char* name, const Pool& p) {
    std::vector<double> n(p.ex.size());
    for (std::size_t i = 0; i < n.size(); ++i) n[i] = std::hypot(p.ex[i], p.ey[i]);
    double e2 = 0;
    for (double x : n) e2 += x * x;
    std::printf("%-26s %7zu | %+8.3f %7.3f | %+8.3f %7.3f | %7.3f %7.3f | %.2f / %.2f / %.2f\n",
                name, n.size(), mean(p.ex), sd(p.ex), mean(p.ey), sd(p.ey),
                std::sqrt(e2 / std::max<std::size_t>(1, n.size())), quantile(n, 0.95),
                mean(p.dist), quantile(p.dist, 0.05), quantile(p.dist, 0.95));
  };
  row("scenario path (turns)", path);
  row("walker (turn 1 rad/s^.5)", walk);
  row("walker, --retreat 2", back);
  std::printf("thesis Fig. 3.10: a histogram without numbers; outdoors \"minor errors (in the order "
              "of some tens of centimetres) even along sharp turns\"\n");
  std::printf("per run RMSE [m], path:");
  for (const auto& r : path.runs) std::printf(" %.3f", r.track_rmse_m);
  std::printf("\nper run RMSE [m], walker:");
  for (const auto& r : walk.runs) std::printf(" %.3f", r.track_rmse_m);
  std::printf("\nper run min distance [m], walker / with --retreat 2:");
  for (std::size_t k = 0; k < walk.runs.size(); ++k)
    std::printf(" %.2f/%.2f", walk.runs[k].distance_min_m, back.runs[k].distance_min_m);
  std::printf("\n");

  fs::create_directories(a.out);
  const fs::path dir(a.out);
  const fs::path csv = dir / "follow_tracking_hist.csv";
  {
    std::ofstream f(csv);
    f << "bin_center_m,path_ex,path_ey,walker_ex,walker_ey\n";
    const auto hx = histogram(path.ex), hy = histogram(path.ey);
    const auto wx = histogram(walk.ex), wy = histogram(walk.ey);
    for (int i = 0; i < kBins + 2; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const std::string c = i == 0 ? "below" : i == kBins + 1 ? "above"
                                                               : std::to_string(kLo + (i - 0.5) * kBin);
      f << c << ',' << hx[k] << ',' << hy[k] << ',' << wx[k] << ',' << wy[k] << '\n';
    }
    if (!f) throw std::runtime_error(csv.string() + ": cannot write");
  }
  const fs::path png = dir / "follow_tracking.png";
  const fs::path gp = dir / "follow_tracking.gp";
  {
    std::ofstream g(gp);
    g << "set terminal pngcairo size 1200,480\nset output '" << png.string() << "'\n"
      << "set datafile separator ','\nset multiplot layout 1,2 title 'uwbkit study follow-tracking "
         "(thesis Fig. 3.10): KF tracking error, "
      << a.runs << " runs x " << a.duration_s << " s'\n"
      << "set style fill transparent solid 0.5\nset xlabel 'error [m]'\nset ylabel 'steps'\n"
      << "set grid\nset xrange [" << kLo << ":" << kHi << "]\n"
      << "set title 'scenario path (sharp turns)'\n"
      << "plot '" << csv.string() << "' every ::2::" << kBins + 1
      << " using 1:2 with boxes lc rgb '#1f77b4' title 'x - x_f', '' every ::2::" << kBins + 1
      << " using 1:3 with boxes lc rgb '#d62728' title 'y - y_f'\n"
      << "set title 'walking model (random turns)'\n"
      << "plot '" << csv.string() << "' every ::2::" << kBins + 1
      << " using 1:4 with boxes lc rgb '#1f77b4' title 'x - x_f', '' every ::2::" << kBins + 1
      << " using 1:5 with boxes lc rgb '#d62728' title 'y - y_f'\nunset multiplot\n";
  }
  run_gnuplot(gp.string(), png.string());
  fs::remove(gp);
  std::printf("wrote %s and %s\n", csv.string().c_str(), png.string().c_str());
  return kExitOk;
}

const Study kFollowTracking{
    "follow-tracking",
    "Closed-loop KF tracking-error histogram of the leader-follower (thesis Fig. 3.10)",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<TrackingArgs>();
      sub.add_option("--scenario", a->scenario, "Leader-follower scenario")
          ->check(CLI::ExistingFile)->capture_default_str();
      sub.add_option("--runs", a->runs, "Runs (seeds) per leader")->capture_default_str();
      sub.add_option("--duration", a->duration_s, "Seconds per run")->capture_default_str();
      sub.add_option("--seed", a->seed, "First seed")->capture_default_str();
      sub.add_option("--threads", a->threads, "Threads (0: every core)")->capture_default_str();
      sub.add_option("-o,--out", a->out, "Output folder (created)")->capture_default_str();
      sub.add_flag("-q,--quiet", a->quiet, "No progress line");
      sub.callback([a, &exit_code] { exit_code = run_tracking(*a); });
    }};

}  // namespace
}  // namespace uwbkit
