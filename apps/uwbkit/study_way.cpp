// `uwbkit study way-montecarlo`: thesis 2.2.3's Monte Carlo (Table 2.2) of the WAY pipeline,
// printed beside the thesis's values, with the table (CSV) and a plot of sigma_s, sigma_u
// against sigma_rho (PNG, gnuplot). The trial, its reading of the table and its assumptions
// are uwb::relative's (include/uwb/relative/way_montecarlo.hpp); the seeded streams are
// uwb::sim::run_way_trials (include/uwb/sim/way_montecarlo.hpp). This file splits the trials in
// chunks over --threads threads and prints; every trial draws from (seed, trial) for its layout
// and (seed, sigma index, trial) for its noise, and the statistics are summed in trial order,
// so the output is bit-identical for any thread count.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "study.hpp"
#include "uwb/relative/way_montecarlo.hpp"
#include "uwb/sim/way_montecarlo.hpp"

namespace uwbkit {
namespace {

namespace rel = uwb::relative;
using uwb::Vec2;

constexpr int kStatic = rel::kWayTableStatic;  // p_1..p_4 of Table 2.2
const char* const kStatName[4] = {"mu_s", "mu_u", "sigma_s", "sigma_u"};

struct WayArgs {
  std::int64_t trials = 1000;
  std::uint64_t seed = 1;
  int threads = 1;
  bool quiet = false;
  std::string out = "way-montecarlo";
};

// One table row: the trials of sigma index k split over the threads (uwb::sim::run_way_trials),
// summed in trial order.
rel::WayTableRow run_sigma(const WayArgs& a, const rel::WayMonteCarloOptions& o, int k,
                           Progress& progress, std::size_t& done) {
  const std::int64_t n = a.trials;
  const std::size_t before = done;
  const std::vector<rel::WayTrial> trials = parallel_chunks<rel::WayTrial>(
      n, a.threads, 32,
      [&](std::int64_t first, std::int64_t count) {
        return uwb::sim::run_way_trials(o, a.seed, k, first, count);
      },
      [&](std::int64_t d) {
        if (!a.quiet) progress.update(before + static_cast<std::size_t>(d));
      });
  done += static_cast<std::size_t>(n);
  return rel::summarize_way_trials(o.sigma_rho_m[static_cast<std::size_t>(k)], trials);
}

double mm(double m) { return 1000 * m; }

// Our value beside the thesis's, e.g. "  -2.1 (-2)".
std::string cell(double ours_mm, double thesis_mm, bool zero_column) {
  char buf[48];
  if (zero_column)
    std::snprintf(buf, sizeof buf, "%9.2g (<1e-3)", ours_mm);
  else
    std::snprintf(buf, sizeof buf, "%7.1f (%4.0f)", ours_mm, thesis_mm);
  return buf;
}

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

int run_way_montecarlo(const WayArgs& a) {
  if (a.trials < 2) throw std::invalid_argument("--trials: must be >= 2");
  if (a.threads < 1 || a.threads > 256)
    throw std::invalid_argument("--threads: must be in [1, 256]");
  const auto t0 = std::chrono::steady_clock::now();
  const rel::WayMonteCarloOptions o;  // Table 2.2's set-up (uwb/relative/way_montecarlo.hpp)
  const int kSigmas = static_cast<int>(o.sigma_rho_m.size());
  std::printf("way-montecarlo: seed %llu, %lld configurations per sigma_rho, %d thread%s\n",
              static_cast<unsigned long long>(a.seed), static_cast<long long>(a.trials),
              a.threads, a.threads == 1 ? "" : "s");
  std::printf("scenario: %d static nodes uniform on %g x %g m (225 m^2), node 0 moving k -> k+1 "
              "-> k+2 by two %g m steps with a %g-%g deg turn (sign known), ranges rho + "
              "N(0, sigma_rho^2) (2.12), classical MDS (2.7) + Procrustes (2.11) + Corollary 2 "
              "(uwb::relative::Way)\n",
              kStatic, o.area_m, o.area_m, o.step_m, o.turn_min_rad * 180 / std::numbers::pi,
              o.turn_max_rad * 180 / std::numbers::pi);
  Progress progress("way-montecarlo", static_cast<std::size_t>(kSigmas * a.trials));
  std::size_t done = 0;
  std::vector<rel::WayTableRow> st;
  for (int k = 0; k < kSigmas; ++k) st.push_back(run_sigma(a, o, k, progress, done));
  if (!a.quiet) progress.finish();

  std::printf("\nTable 2.2 layout: error of p_1..p_4 at epoch k+2 [mm], ours (thesis); s = x "
              "along node 0's first step, u = y to its left; after a rigid evaluation "
              "alignment\n");
  for (int k = 0; k < kSigmas; ++k) {
    const rel::WayTableRow& s = st[static_cast<std::size_t>(k)];
    std::printf("\nsigma_rho = %g mm: %lld configurations, %lld usable, %lld degenerate "
                "(nodes near collinear), %lld turn not observable in the map, %lld too few, "
                "%lld wrong flip\n",
                mm(s.sigma_rho_m), static_cast<long long>(s.trials), static_cast<long long>(s.usable),
                static_cast<long long>(s.degenerate), static_cast<long long>(s.no_turn),
                static_cast<long long>(s.too_few),
                static_cast<long long>(s.wrong_flip));
    std::printf("%-9s", "");
    for (int i = 0; i < kStatic; ++i) std::printf(" %17s%d", "p_", i + 1);
    std::printf("\n");
    for (int stat = 0; stat < 4; ++stat) {
      std::printf("%-9s", kStatName[stat]);
      for (int i = 0; i < kStatic; ++i) {
        const int axis = stat % 2;
        const auto node = static_cast<std::size_t>(i);
        const double ours = stat < 2 ? s.mu_m[node](axis) : s.sd_m[node](axis);
        std::printf(" %18s", cell(mm(ours), rel::way_table22_thesis_mm(stat, k, i), k == 0).c_str());
      }
      std::printf("\n");
    }
    std::printf("%-9s", "frame");
    for (int i = 0; i < kStatic; ++i) std::printf(" %18.1f", mm(s.frame_rms_m[static_cast<std::size_t>(i)]));
    std::printf("   (2-D RMS in node 0's frame as estimated, no alignment)\n");
    std::printf("node 0 path, 2-D RMS after the alignment: k+1 %.1f mm, k+2 %.1f mm\n",
                mm(s.path_rms_m[0]), mm(s.path_rms_m[1]));
  }

  // The linearity the thesis reports: sigma per axis / sigma_rho, averaged over p_1..p_4.
  std::printf("\nsigma / sigma_rho (mean over p_1..p_4): ");
  bool linear = true;
  double first_ratio = 0;
  for (int k = 1; k < kSigmas; ++k) {
    double ours = 0, thesis = 0;
    for (int i = 0; i < kStatic; ++i)
      for (int a2 = 0; a2 < 2; ++a2) {
        const rel::WayTableRow& r = st[static_cast<std::size_t>(k)];
        ours += r.sd_m[static_cast<std::size_t>(i)](a2) / r.sigma_rho_m / (2 * kStatic);
        thesis += rel::way_table22_thesis_mm(2 + a2, k, i) / mm(r.sigma_rho_m) / (2 * kStatic);
      }
    if (k == 1) first_ratio = ours;
    linear = linear && std::abs(ours - first_ratio) < 0.25 * first_ratio;
    std::printf("%g mm: %.3f (thesis %.3f)%s", mm(st[static_cast<std::size_t>(k)].sigma_rho_m), ours, thesis,
                k + 1 < kSigmas ? ", " : "\n");
  }
  std::printf("check: sigma_rho = 0 exact (max |e| %.2g m < 1e-6): %s; error linear in "
              "sigma_rho (ratio within 25 %%): %s\n",
              st[0].max_abs_m, st[0].max_abs_m < 1e-6 && st[0].usable > 0 ? "PASS" : "FAIL",
              linear ? "PASS" : "FAIL");

  namespace fs = std::filesystem;
  const fs::path dir(a.out);
  fs::create_directories(dir);
  const auto csv = dir / "way_montecarlo.csv";
  std::ofstream f = open_output(csv);
  f << "sigma_rho_mm,node,trials,usable,degenerate,no_turn,too_few,wrong_flip,mu_s_mm,"
       "mu_u_mm,sigma_s_mm,sigma_u_mm,frame_rms_mm,thesis_mu_s_mm,thesis_mu_u_mm,thesis_sigma_s_mm,"
       "thesis_sigma_u_mm\n";
  for (int k = 0; k < kSigmas; ++k)
    for (int i = 0; i < kStatic; ++i) {
      const rel::WayTableRow& s = st[static_cast<std::size_t>(k)];
      const auto node = static_cast<std::size_t>(i);
      f << mm(s.sigma_rho_m) << ",p_" << i + 1 << ',' << s.trials << ',' << s.usable << ','
        << s.degenerate << ',' << s.no_turn << ',' << s.too_few << ',' << s.wrong_flip << ','
        << g17(mm(s.mu_m[node].x())) << ',' << g17(mm(s.mu_m[node].y())) << ','
        << g17(mm(s.sd_m[node].x())) << ',' << g17(mm(s.sd_m[node].y())) << ','
        << g17(mm(s.frame_rms_m[node]));
      for (int stat = 0; stat < 4; ++stat) f << ',' << rel::way_table22_thesis_mm(stat, k, i);
      f << '\n';
    }
  close_output(f, csv);
  // Per sigma_rho, the mean over p_1..p_4 (what the plot shows).
  const auto mcsv = dir / "way_montecarlo_mean.csv";
  std::ofstream m = open_output(mcsv);
  m << "sigma_rho_mm,sigma_s_mm,sigma_u_mm,thesis_sigma_s_mm,thesis_sigma_u_mm,frame_rms_mm\n";
  for (int k = 0; k < kSigmas; ++k) {
    double v[5] = {};
    for (int i = 0; i < kStatic; ++i) {
      const rel::WayTableRow& r = st[static_cast<std::size_t>(k)];
      const auto node = static_cast<std::size_t>(i);
      v[0] += mm(r.sd_m[node].x()) / kStatic;
      v[1] += mm(r.sd_m[node].y()) / kStatic;
      v[2] += rel::way_table22_thesis_mm(2, k, i) / kStatic;
      v[3] += rel::way_table22_thesis_mm(3, k, i) / kStatic;
      v[4] += mm(r.frame_rms_m[node]) / kStatic;
    }
    m << mm(st[static_cast<std::size_t>(k)].sigma_rho_m);
    for (double x : v) m << ',' << g17(x);
    m << '\n';
  }
  close_output(m, mcsv);
  const auto png = dir / "way_montecarlo.png";
  const auto script = dir / "way_montecarlo.gp";
  {
    std::ofstream gp(script);
    if (!gp) throw std::runtime_error(script.string() + ": cannot open for writing");
    gp << "set terminal pngcairo size 900,600 enhanced font ',10'\n"
       << "set output '" << png.string() << "'\nset datafile separator ','\n"
       << "f = '" << mcsv.string() << "'\n"
       << "set title 'uwbkit study way-montecarlo (thesis Table 2.2): " << a.trials
       << " configurations per {/Symbol s}_{/Symbol r}, seed " << a.seed
       << ", mean over p_1..p_4'\n"
       << "set xlabel '{/Symbol s}_{/Symbol r} [mm]'\nset ylabel 'error sigma per axis [mm]'\n"
       << "set grid\nset key top left box opaque\nset xrange [-20:420]\nset yrange [0:*]\n"
       << "plot f skip 1 u 1:2 w lp lw 2 pt 7 lc rgb 'blue' t 'ours {/Symbol s}_s', \\\n"
       << "  f skip 1 u 1:3 w lp lw 2 pt 7 lc rgb 'red' t 'ours {/Symbol s}_u', \\\n"
       << "  f skip 1 u 1:4 w p pt 6 ps 2 lc rgb 'blue' t 'thesis {/Symbol s}_s', \\\n"
       << "  f skip 1 u 1:5 w p pt 6 ps 2 lc rgb 'red' t 'thesis {/Symbol s}_u'\n";
  }
  run_gnuplot(script.string(), png.string());
  fs::remove(script);
  std::printf("\nwrote %s, %s and %s (%.1f s)\n", csv.string().c_str(), mcsv.string().c_str(),
              png.string().c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return kExitOk;
}

const Study kWayMonteCarlo{
    "way-montecarlo",
    "Thesis Table 2.2: WAY map error per static node vs ranging sigma 0-400 mm (Monte Carlo)",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<WayArgs>();
      a->threads = default_threads();
      sub.add_option("--trials", a->trials, "Configurations per sigma_rho (>= 2)")
          ->capture_default_str();
      sub.add_option("--seed", a->seed, "Seed of every configuration (printed)")
          ->capture_default_str();
      sub.add_option("--threads", a->threads,
                     "Worker threads (default: hardware concurrency); the output does not depend "
                     "on it")
          ->capture_default_str();
      sub.add_option("-o,--out", a->out, "Output directory (CSV and PNG)")->capture_default_str();
      sub.add_flag("-q,--quiet", a->quiet, "No progress line");
      sub.callback([a, &exit_code] { exit_code = run_way_montecarlo(*a); });
    }};

}  // namespace
}  // namespace uwbkit
