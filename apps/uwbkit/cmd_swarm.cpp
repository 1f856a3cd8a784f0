// `uwbkit swarm`: the dynamic swarm scenario of thesis Figs 3.23-3.24 through uwb::swarm
// (include/uwb/swarm/figure8.hpp): q = 6 UAVs leapfrogging along straight lines with hover /
// move role swaps, their positions from MDS at start and the distributed majorization after,
// and a ground entity on a figure-8 fixing itself by DTDoA from the UAVs' broadcast estimates.
// A seeded measurement-model simulation (not the radio simulator: docs/swarm.md says which
// parts are modelled). Writes swarm_tracks.csv (every epoch of every run), swarm_hist.csv (the
// X and Y error histograms of Fig. 3.24), summary.txt and swarm.png to --out.
//
// Runs are split over --threads threads here (run_figure8 per run); run r draws from (seed, r)
// only, so the output is identical for any thread count. The pooled numbers and histograms are
// uwb::swarm::summarize_figure8; this file parses, prints and plots.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "uwb/swarm/figure8.hpp"
#include "uwb/swarm/table35.hpp"

namespace uwbkit {
namespace {

namespace sw = uwb::swarm;

struct SwarmCmdArgs {
  std::string out;
  int runs = 50;
  int epochs = 100;
  std::uint64_t seed = 1;
  int threads = 1;
  double range_bias_m = 0.5;
  double range_sigma_m = 0.5;
  double toa_sigma_m = -1;
  double max_separation_m = 20;
  double speed_mps = 1;
  double dt_s = 1;
  bool literal_prior = false;
  bool way_start = false;
  double check_sd_m = -1;
  bool quiet = false;
};

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

sw::Figure8Options options_from(const SwarmCmdArgs& a) {
  if (a.runs < 1) throw std::invalid_argument("--runs: must be >= 1");
  if (a.epochs < 1) throw std::invalid_argument("--epochs: must be >= 1");
  if (a.threads < 1 || a.threads > 256)
    throw std::invalid_argument("--threads: must be in [1, 256]");
  if (!std::isfinite(a.toa_sigma_m) || a.toa_sigma_m == 0)
    throw std::invalid_argument("--toa-sigma: must be > 0 (or < 0 for the DTDoA model)");
  if (!std::isfinite(a.range_sigma_m) || a.range_sigma_m < 0)
    throw std::invalid_argument("--range-sigma: must be >= 0");
  sw::Figure8Options o;
  o.runs = a.runs;
  o.epochs = a.epochs;
  o.mission.range_bias_m = a.range_bias_m;
  o.mission.range_sigma_m = a.range_sigma_m;
  o.mission.estimator.sigma_rho_m = std::max(1e-3, a.range_sigma_m);
  o.mission.roles.max_separation_m = a.max_separation_m;
  o.mission.velocity_mps = uwb::Vec2(a.speed_mps, 0);
  o.mission.dt_s = a.dt_s;
  o.mission.prior_with_motion = !a.literal_prior;
  o.mission.way_start = a.way_start;
  o.fix.toa_sigma_m = a.toa_sigma_m > 0
                          ? a.toa_sigma_m
                          : sw::dtdoa_toa_sigma_m(uwb::sync::DtdoaEstimatorSpec{}, 5);
  if (const std::string e = o.validate(); !e.empty()) {
    // Name the command-line option behind the broken field.
    std::string m = "bad option: ";
    m.append(e);
    if (e.find("max_separation_m") != std::string::npos) m = "--max-separation: must be > 0";
    if (e.find("dt_s") != std::string::npos) m = "--dt: must be > 0";
    if (e.find("velocity") != std::string::npos) m = "--speed: must be finite";
    if (e.find("range_bias") != std::string::npos) m = "--range-bias: must be finite";
    throw std::invalid_argument(m);
  }
  return o;
}

int run_swarm(const SwarmCmdArgs& a) {
  const sw::Figure8Options o = options_from(a);
  std::printf("swarm: seed %llu, %d runs x %d epochs (+ l = 0), %d thread%s; mu_rho %.3g m, "
              "sigma_rho %.3g m, toa sigma %.4f m, swap beyond %.3g m, %.3g m/s\n",
              static_cast<unsigned long long>(a.seed), o.runs, o.epochs, a.threads,
              a.threads == 1 ? "" : "s", o.mission.range_bias_m, o.mission.range_sigma_m,
              o.fix.toa_sigma_m, o.mission.roles.max_separation_m, a.speed_mps);
  Progress progress("swarm", static_cast<std::size_t>(o.runs));
  std::vector<std::vector<sw::Figure8Epoch>> runs(static_cast<std::size_t>(o.runs));
  std::atomic<int> next{0}, done{0};
  const auto work = [&](bool report) {
    for (;;) {
      const int r = next.fetch_add(1);
      if (r >= o.runs) return;
      runs[static_cast<std::size_t>(r)] = sw::run_figure8(o, a.seed, r);
      ++done;
      if (report && !a.quiet) progress.update(static_cast<std::size_t>(done.load()));
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < a.threads; ++i) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (!a.quiet) progress.finish();

  // Every fix (after l = 0) of every run, pooled in run order.
  constexpr int kBins = 60;
  const sw::Figure8Summary pooled = sw::summarize_figure8(runs, kBins);
  const sw::AxisStats& st = pooled.error_m;
  char summary[1024];
  std::snprintf(summary, sizeof summary,
                "fixes %lld (usable %lld, failed %lld), role swaps per run %.2f\n"
                "ground entity error p_hat_T - p_T [m]: mean x %+.3f y %+.3f, sd x %.3f y %.3f\n"
                "|error| [m]: median %.3f, p95 %.3f\n"
                "thesis Fig. 3.24 (histograms only, no numbers): X and Y errors differ in "
                "spread (PDoP), precision 'sufficiently accurate for outdoor navigation'\n",
                static_cast<long long>(pooled.fixes), static_cast<long long>(st.n),
                static_cast<long long>(pooled.failed), pooled.swaps_per_run, st.mean_m.x(),
                st.mean_m.y(), st.sd_m.x(), st.sd_m.y(), pooled.median_m, pooled.p95_m);
  std::printf("%s", summary);

  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto open = [](const std::filesystem::path& p) {
    std::ofstream f(p);
    if (!f) throw std::runtime_error(p.string() + ": cannot open for writing");
    return f;
  };
  const auto tracks = dir / "swarm_tracks.csv";
  {
    std::ofstream f = open(tracks);
    f << "run,epoch,t_s,x_m,y_m,x_hat_m,y_hat_m,status,swaps,hovering_group";
    const auto nq = runs[0][0].uav_truth.cols();
    for (Eigen::Index i = 0; i < nq; ++i) {
      const std::string k = std::to_string(i);
      for (const char* c : {"uav", "uav_hat"})
        for (const char* ax : {"_x_m", "_y_m"}) {
          std::string name(c);
          name.append(k).append(ax);
          f << ',' << name;
        }
    }
    f << '\n';
    for (const auto& run : runs)
      for (const sw::Figure8Epoch& e : run) {
        f << e.run << ',' << e.epoch << ',' << g17(e.t_s) << ',' << g17(e.truth.x()) << ','
          << g17(e.truth.y()) << ',' << g17(e.estimate.x()) << ',' << g17(e.estimate.y()) << ','
          << uwb::to_string(e.status) << ',' << e.swaps << ',' << e.hovering_group;
        for (Eigen::Index i = 0; i < nq; ++i)
          f << ',' << g17(e.uav_truth(0, i)) << ',' << g17(e.uav_truth(1, i)) << ','
            << g17(e.uav_estimate(0, i)) << ',' << g17(e.uav_estimate(1, i));
        f << '\n';
      }
    f.close();
    if (!f) throw std::runtime_error(tracks.string() + ": write failed");
  }
  // Histograms of e_x and e_y: 60 bins over [-hi, hi), hi = the 99.5 % |component| rounded up.
  const auto hist = dir / "swarm_hist.csv";
  {
    std::ofstream f = open(hist);
    f << "axis,bin_lo_m,bin_hi_m,count,density_per_m\n";
    const std::size_t n = pooled.errors_m.size();
    for (int ax = 0; ax < 2; ++ax) {
      const uwb::Histogram& h = ax == 0 ? pooled.ex_hist : pooled.ey_hist;
      for (std::size_t i = 0; i < h.count.size(); ++i)
        f << (ax == 0 ? "x" : "y") << ',' << g17(h.edge(i)) << ',' << g17(h.edge(i + 1)) << ','
          << h.count[i] << ',' << g17(h.density(i, n)) << '\n';
    }
    f.close();
    if (!f) throw std::runtime_error(hist.string() + ": write failed");
  }
  const auto sum = dir / "summary.txt";
  {
    std::ofstream f = open(sum);
    f << "uwbkit swarm: seed " << a.seed << ", " << o.runs << " runs x " << o.epochs
      << " epochs, mu_rho " << o.mission.range_bias_m << " m, sigma_rho "
      << o.mission.range_sigma_m << " m, toa sigma " << o.fix.toa_sigma_m << " m\n"
      << summary;
  }
  const auto png = dir / "swarm.png";
  const auto script = dir / "swarm.gp";
  {
    std::ofstream gp = open(script);
    gp << "set terminal pngcairo size 1100,900 enhanced font ',10'\n"
       << "set output '" << png.string() << "'\nset datafile separator ','\n"
       << "t = '" << tracks.string() << "'\nh = '" << hist.string() << "'\n"
       << "set multiplot title 'uwbkit swarm (thesis Figs 3.23-3.24): mu_{rho} = "
       << o.mission.range_bias_m << " m, sigma_{rho} = " << o.mission.range_sigma_m
       << " m, seed " << a.seed << "'\nset grid\n"
       << "set size 1, 0.48\nset origin 0, 0.48\n"
       << "set title 'run 0: UAVs (true, leapfrogging along X_w) and the ground entity'\n"
       << "set xlabel 'X_w [m]'\nset ylabel 'Y_w [m]'\nset key outside right box opaque\n"
       << "r0(c) = column(1) == 0 ? column(c) : NaN\n"
       << "plot for [i=0:5] t skip 1 u (r0(11 + 4*i)):(r0(12 + 4*i)) w l lw 1 "
       << "t sprintf('UAV %d', i), \\\n"
       << "  t skip 1 u (r0(4)):(r0(5)) w l lw 2 lc rgb 'black' t 'entity, true', \\\n"
       << "  t skip 1 u (r0(6)):(r0(7)) w p pt 7 ps 0.4 lc rgb 'red' t 'entity, DTDoA fix'\n"
       << "set key inside top right\nset style fill transparent solid 0.4\n"
       << "set size 0.5, 0.46\nset origin 0, 0\n"
       << "set title '(a) X_w error, all fixes'\nset xlabel 'x_{hat} - x [m]'\n"
       << "set ylabel 'density [1/m]'\n"
       << "plot h skip 1 u ((column(2) + column(3)) / 2):(strcol(1) eq 'x' ? column(5) : NaN) "
       << "w boxes lc rgb 'red' t 'X'\n"
       << "set origin 0.5, 0\nset title '(b) Y_w error, all fixes'\nset xlabel 'y_{hat} - y [m]'\n"
       << "plot h skip 1 u ((column(2) + column(3)) / 2):(strcol(1) eq 'y' ? column(5) : NaN) "
       << "w boxes lc rgb 'blue' t 'Y'\n"
       << "unset multiplot\n";
  }
  run_gnuplot(script.string(), png.string());
  std::filesystem::remove(script);
  std::printf("wrote %s, %s, %s and %s\n", tracks.string().c_str(), hist.string().c_str(),
              sum.string().c_str(), png.string().c_str());
  if (a.check_sd_m > 0 && !(st.sd_m.maxCoeff() <= a.check_sd_m)) {
    std::fprintf(stderr, "swarm: check failed: sd %.3f / %.3f m above --check-sd %.3f m\n",
                 st.sd_m.x(), st.sd_m.y(), a.check_sd_m);
    return kExitFailure;
  }
  return kExitOk;
}

const Command kSwarm{
    "swarm",
    "Cooperative UAV swarm (thesis 3.3): role swaps, MDS + majorization, a figure-8 ground "
    "entity by DTDoA",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<SwarmCmdArgs>();
      const unsigned hc = std::thread::hardware_concurrency();
      a->threads = hc == 0 ? 1 : static_cast<int>(std::min(hc, 64u));
      sub.add_option("-o,--out", a->out, "Output folder (created)")->required();
      sub.add_option("--runs", a->runs, "Independent runs (each a fresh seeded mission)")
          ->capture_default_str();
      sub.add_option("--epochs", a->epochs, "Epochs per run (one fix each)")
          ->capture_default_str();
      sub.add_option("--seed", a->seed, "Seed (printed)")->capture_default_str();
      sub.add_option("--threads", a->threads, "Worker threads; the output does not depend on it")
          ->capture_default_str();
      sub.add_option("--range-bias", a->range_bias_m, "mu_rho of the UAV-UAV ranges [m]")
          ->capture_default_str();
      sub.add_option("--range-sigma", a->range_sigma_m, "sigma_rho of the UAV-UAV ranges [m]")
          ->capture_default_str();
      sub.add_option("--toa-sigma", a->toa_sigma_m,
                     "Per-UAV DTDoA arrival sigma [m] (< 0: the DTDoA model's, ~0.135 m)")
          ->capture_default_str();
      sub.add_option("--max-separation", a->max_separation_m,
                     "Swap the roles beyond this distance between the groups [m]")
          ->capture_default_str();
      sub.add_option("--speed", a->speed_mps, "Moving group's speed along X_w [m/s]")
          ->capture_default_str();
      sub.add_option("--dt", a->dt_s, "delta_t between range exchanges [s]")
          ->capture_default_str();
      sub.add_flag("--way-start", a->way_start,
                   "X_0 by the WAY start (UAV 0 flies a known left turn; ranges only) instead of "
                   "MDS with the gauge from the truth");
      sub.add_flag("--literal-prior", a->literal_prior,
                   "Moving UAVs' prior = previous estimate (as printed), not + displacement");
      sub.add_option("--check-sd", a->check_sd_m,
                     "Exit 1 when the ground entity's per-axis error sd exceeds this [m]");
      sub.add_flag("-q,--quiet", a->quiet, "No progress line");
      sub.callback([a, &exit_code] { exit_code = run_swarm(*a); });
    }};

}  // namespace
}  // namespace uwbkit
