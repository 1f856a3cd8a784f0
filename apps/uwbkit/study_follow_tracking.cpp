// `uwbkit study follow-tracking`: thesis Fig. 3.10, the histogram of the Kalman filter's
// tracking error x - x_f, y - y_f in the closed loop (sim::run_follow_loop), pooled over seeded
// runs of two leaders: the path of scenarios/leader-follower.yaml (90- and 135-degree turns) and
// the simulator's walking model (sim::make_walker, a random path per seed with sharp turns:
// heading noise 1 rad/s^0.5), the latter also with the retreat extension. The runs and the table
// are uwb::sim::run_follow_tracking and follow_tracking_row (include/uwb/sim/follow_tracking.hpp);
// this file spreads the runs over --threads threads, prints and plots. Each run depends only on
// its seed, and results are pooled in run order, so the output does not depend on the thread
// count.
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
#include "uwb/io/scenario.hpp"
#include "uwb/sim/follow_tracking.hpp"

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

namespace sim = uwb::sim;

// The runs of one leader over the thread pool, in seed order, then the library's table row.
sim::FollowTrackingRow run_all(const sim::Scenario& base, sim::TrackingLeader leader,
                               const sim::FollowTrackingOptions& o, const TrackingArgs& a,
                               const std::function<void()>& one_done) {
  std::vector<sim::FollowLoopResult> results(static_cast<std::size_t>(a.runs));
  std::atomic<int> next{0};
  auto work = [&] {
    for (int k; (k = next.fetch_add(1)) < a.runs;) {
      const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(k);
      results[static_cast<std::size_t>(k)] = sim::run_follow_tracking(base, leader, o, seed);
      one_done();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < a.threads; ++i) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  return sim::follow_tracking_row(results, o);
}

int run_tracking(TrackingArgs a) {
  if (a.runs < 1) throw std::invalid_argument("--runs: must be >= 1");
  if (!(a.duration_s > 5)) throw std::invalid_argument("--duration: must be > 5 s (scored from 5 s)");
  if (a.threads < 0) throw std::invalid_argument("--threads: must be >= 0");
  if (a.threads == 0) a.threads = default_threads();
  const uwb::sim::Scenario base = uwb::io::read_scenario(a.scenario);
  sim::FollowTrackingOptions o;
  o.duration_s = a.duration_s;
  if (const std::string e = o.validate(); !e.empty()) throw std::invalid_argument(e);
  // Fig. 3.10's histogram bins (the library's defaults), for the CSV and the plot.
  const double lo = -o.hist_half_width_m, hi = o.hist_half_width_m;
  const int bins = o.hist_bins;
  const double bin_w = (hi - lo) / bins;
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
  const auto path = run_all(base, sim::TrackingLeader::kScenarioPath, o, a, one_done);
  const auto walk = run_all(base, sim::TrackingLeader::kWalker, o, a, one_done);
  const auto back = run_all(base, sim::TrackingLeader::kWalkerRetreat, o, a, one_done);
  if (!a.quiet) progress.finish();

  std::printf("\nFig. 3.10 layout: tracking error of the KF, true - estimate in <U> [m]\n");
  std::printf("%-26s %7s | %8s %7s | %8s %7s | %7s %7s | %s\n", "leader", "steps", "E ex", "sd ex",
              "E ey", "sd ey", "RMSE", "p95", "UAV-leader distance mean / p5 / p95 [m]");
  auto row = [](const char* name, const sim::FollowTrackingRow& p) {
    std::printf("%-26s %7zu | %+8.3f %7.3f | %+8.3f %7.3f | %7.3f %7.3f | %.2f / %.2f / %.2f\n",
                name, p.steps, p.mean_m.x(), p.sd_m.x(), p.mean_m.y(), p.sd_m.y(), p.rmse_m,
                p.p95_m, p.distance_mean_m, p.distance_p5_m, p.distance_p95_m);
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
    const uwb::Histogram* h[4] = {&path.ex_hist, &path.ey_hist, &walk.ex_hist, &walk.ey_hist};
    const auto cell = [&](const uwb::Histogram& x, int i) {
      return i == 0 ? x.under : i == bins + 1 ? x.over : x.count[static_cast<std::size_t>(i - 1)];
    };
    for (int i = 0; i < bins + 2; ++i) {
      const std::string c = i == 0          ? "below"
                            : i == bins + 1 ? "above"
                                            : std::to_string(lo + (i - 0.5) * bin_w);
      f << c;
      for (const uwb::Histogram* x : h) f << ',' << cell(*x, i);
      f << '\n';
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
      << "set grid\nset xrange [" << lo << ":" << hi << "]\n"
      << "set title 'scenario path (sharp turns)'\n"
      << "plot '" << csv.string() << "' every ::2::" << bins + 1
      << " using 1:2 with boxes lc rgb '#1f77b4' title 'x - x_f', '' every ::2::" << bins + 1
      << " using 1:3 with boxes lc rgb '#d62728' title 'y - y_f'\n"
      << "set title 'walking model (random turns)'\n"
      << "plot '" << csv.string() << "' every ::2::" << bins + 1
      << " using 1:4 with boxes lc rgb '#1f77b4' title 'x - x_f', '' every ::2::" << bins + 1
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
