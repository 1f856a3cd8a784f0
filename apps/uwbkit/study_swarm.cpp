// `uwbkit study swarm-montecarlo`: thesis 3.3.3, Table 3.5, both halves, through uwb::swarm
// (include/uwb/swarm/table35.hpp): (a) the ground entity's DTDoA fix error when the UAVs'
// broadcast positions carry eta_i ~ N(mu [1, 1], sigma^2 I); (b) the UAVs' and the ground
// entity's errors when the ranges carry N(mu_rho, sigma_rho^2), through missions of the
// distributed majorization with hover / move role swaps. Prints ours beside the thesis's values
// and writes swarm_montecarlo.csv and swarm_montecarlo.png to --out; docs/swarm.md gives the
// geometry we chose (the thesis does not give it) and where ours differ.
//
// The table is uwb::swarm::table35 (table35.hpp); this file parses, prints and plots, and hands
// the library runners that split the trials in chunks over --threads threads. Trial k draws from
// (seed, k) only and the statistics are accumulated in trial order, so the output is identical
// for any thread count.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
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
#include "study.hpp"
#include "uwb/swarm/table35.hpp"

namespace uwbkit {
namespace {

namespace sw = uwb::swarm;

struct SwarmArgs {
  std::int64_t trials = 5000;
  std::uint64_t seed = 1;
  int threads = 1;
  bool quiet = false;
  std::string out = "swarm-montecarlo";
  double toa_sigma_m = -1;  // < 0: from the DTDoA model
  int epochs = 60;
};

// Runs fn(first, count) -> vector<T> over chunks on the thread pool; results in trial order.
template <class T, class Fn>
std::vector<T> run_parallel(std::int64_t n, int threads, Progress* progress, std::size_t& done_all,
                            Fn fn) {
  const std::size_t before = done_all;
  std::vector<T> out = parallel_chunks<T>(n, threads, 64, fn, [&](std::int64_t done) {
    if (progress) progress->update(before + static_cast<std::size_t>(done));
  });
  done_all += static_cast<std::size_t>(n);
  return out;
}

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// ---- the thesis's Table 3.5, transcribed (mm; strings as printed) -----------------------------
// The cases are sw::kTable35MuEta_mm, kTable35SigmaEta_mm and kTable35Rho_mm.
constexpr auto kMuEta_mm = sw::kTable35MuEta_mm;
constexpr auto kSigmaEta_mm = sw::kTable35SigmaEta_mm;
constexpr auto kRho_mm = sw::kTable35Rho_mm;
// (a): every row gives mu ~ mu_H and the same sigmas (with "~" on the mu = 500, 1000 rows).
const char* const kThesisA_sd[4][2] = {{"130", "150"}, {"280", "420"}, {"670", "970"},
                                       {">1000", ">1000"}};
// (b): columns mu_rho / sigma_rho = 0/100, 0/500, 500/100, 500/500 (the last two groups carry
// no mu_rho label in the thesis; we read them as mu_rho = 500 mm). Rows p1..p6, p_T; each
// mu_x, mu_y, sigma_x, sigma_y.
const char* const kThesisB[7][4][4] = {
    {{"<50", "<50", "270", "170"}, {"<50", "<50", ">1000", "800"},
     {"340", "430", "270", "170"}, {"330", "-420", ">1000", "800"}},
    {{"<50", "<50", "310", "120"}, {"<50", "<50", ">1000", "600"},
     {"<50", "<50", "320", "120"}, {"<50", "-510", ">1000", "800"}},
    {{"<50", "<50", "260", "160"}, {"<50", "<50", ">1000", "800"},
     {"-310", "-450", "270", "160"}, {"-280", "-450", ">1000", "830"}},
    {{"<50", "<50", "210", "150"}, {">1000", "300", "800", ">1000"},
     {"230", "<50", "210", "150"}, {"300", "-240", ">1000", "860"}},
    {{"<50", "<50", "240", "120"}, {"-550", "-70", ">1000", "600"},
     {"230", "<50", "230", "120"}, {"610", "220", ">1000", "630"}},
    {{"<50", "<50", "200", "150"}, {"170", "200", ">1000", "700"},
     {"210", "<50", "240", "150"}, {"270", "800", ">1000", "800"}},
    {{"-140", "-54", "300", "290"}, {"-400", "<50", ">1000", "900"},
     {"200", "-250", "640", "390"}, {"<50", "-450", ">1000", "950"}},
};

// The thesis's strings for a row of the table: mu_x, mu_y, sd_x, sd_y.
std::array<std::string, 4> thesis_of(const sw::Table35Row& r) {
  const auto g = static_cast<std::size_t>(r.group), i = static_cast<std::size_t>(r.index);
  if (r.part == "a") return {"~mu", "~mu", kThesisA_sd[i][0], kThesisA_sd[i][1]};
  return {kThesisB[i][g][0], kThesisB[i][g][1], kThesisB[i][g][2], kThesisB[i][g][3]};
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run_montecarlo(const SwarmArgs& a) {
  if (a.trials < 2) throw std::invalid_argument("--trials: must be >= 2");
  if (a.threads < 1 || a.threads > 256)
    throw std::invalid_argument("--threads: must be in [1, 256]");
  if (a.epochs < 1) throw std::invalid_argument("--epochs: must be >= 1");
  if (!std::isfinite(a.toa_sigma_m) || a.toa_sigma_m == 0)
    throw std::invalid_argument("--toa-sigma: must be > 0 (or < 0 for the DTDoA model)");
  const auto t0 = std::chrono::steady_clock::now();
  const double toa = a.toa_sigma_m > 0 ? a.toa_sigma_m
                                       : sw::dtdoa_toa_sigma_m(uwb::sync::DtdoaEstimatorSpec{}, 5);
  std::printf("swarm-montecarlo: seed %llu, %lld trials per case, %d thread%s\n",
              static_cast<unsigned long long>(a.seed), static_cast<long long>(a.trials),
              a.threads, a.threads == 1 ? "" : "s");
  std::printf("geometry (ours, docs/swarm.md): q = 6, UAVs 0-2 at (0,-10) (-5,0) (0,10) m, 10 m "
              "high; UAVs 3-5 at (10,-5) (15,5) (10,15) m, 12 m high; ground entity on z = 0, "
              "reference (master) UAV 0; toa sigma %.4f m per UAV (%s)\n",
              toa, a.toa_sigma_m > 0 ? "--toa-sigma" : "DTDoA model, sync::DtdoaEstimatorSpec");
  std::printf("(a) entity at (5, 2.5) m; (b) missions of %d epochs (1 m/s leapfrog along x, "
              "swap beyond 20 m), entity at the swarm centroid + (1, 0.5) m at the last epoch; "
              "gamma 100 / 4, Delta 0.1, w = 1/sigma_rho^2\n",
              a.epochs);
  Progress progress("swarm-montecarlo", static_cast<std::size_t>(16 * a.trials));
  Progress* pr = a.quiet ? nullptr : &progress;
  std::size_t done = 0;
  sw::Table35Options opt;
  opt.trials = a.trials;
  opt.seed = a.seed;
  opt.toa_sigma_m = toa;
  opt.epochs = a.epochs;
  sw::Table35Runners runners;
  runners.infra = [&](const sw::InfraErrorScenario& sc, std::int64_t n) {
    return run_parallel<sw::GroundTrial>(
        n, a.threads, pr, done,
        [&](std::int64_t f, std::int64_t c) {
          return sw::run_infra_error_trials(sc, a.seed, f, c);
        });
  };
  runners.ranging = [&](const sw::RangingScenario& sc, std::int64_t n) {
    return run_parallel<sw::RangingTrial>(
        n, a.threads, pr, done,
        [&](std::int64_t f, std::int64_t c) { return sw::run_ranging_trials(sc, a.seed, f, c); });
  };
  const sw::Table35 table = sw::table35(opt, runners);
  const std::vector<sw::Table35Row>& rows = table.rows;
  if (pr) pr->finish();

  std::printf("\nTable 3.5, first half: p_hat_T - p_T [mm] (thesis labels sigma_n, mu_H = our "
              "sigma_eta, mu_eta); ours / thesis\n");
  std::printf("%8s %8s | %7s %7s | %7s %7s | %13s %13s | %6s\n", "mu_eta", "sigma", "mu_x",
              "mu_y", "thesis", "", "sd_x / thesis", "sd_y / thesis", "usable");
  for (const sw::Table35Row& r : rows) {
    if (r.part != "a") continue;
    const auto th = thesis_of(r);
    std::printf("%8.0f %8.0f | %+7.0f %+7.0f | %7s %7s | %5.0f / %-5s %5.0f / %-5s | %6lld\n",
                r.mu_mm, r.sigma_mm, r.error_mm.mean_m.x(), r.error_mm.mean_m.y(), th[0].c_str(),
                th[1].c_str(), r.error_mm.sd_m.x(), th[2].c_str(), r.error_mm.sd_m.y(),
                th[3].c_str(), static_cast<long long>(r.error_mm.n));
  }
  std::printf("\nTable 3.5, second half: p_hat_i - p_i, p_hat_T - p_T [mm]; ours (thesis)\n");
  for (int c = 0; c < 4; ++c) {
    const auto& rho = kRho_mm[static_cast<std::size_t>(c)];
    std::printf("mu_rho = %.0f, sigma_rho = %.0f mm%s\n", rho[0], rho[1],
                c >= 2 ? " (thesis column group without a mu_rho label: read as 500)" : "");
    std::printf("  %-3s | %15s %15s | %15s %15s | %6s\n", "", "mu_x", "mu_y", "sd_x", "sd_y",
                "usable");
    for (const sw::Table35Row& r : rows) {
      if (r.part != "b" || r.group != c) continue;
      const auto th = thesis_of(r);
      std::printf("  %-3s | %+6.0f (%6s) %+6.0f (%6s) | %6.0f (%6s) %6.0f (%6s) | %6lld\n",
                  r.entity.c_str(), r.error_mm.mean_m.x(), th[0].c_str(), r.error_mm.mean_m.y(),
                  th[1].c_str(), r.error_mm.sd_m.x(), th[2].c_str(), r.error_mm.sd_m.y(),
                  th[3].c_str(), static_cast<long long>(r.error_mm.n));
    }
  }
  std::printf("\ncheck (a): a bias mu_eta moves the fix by mu_eta on both axes: %s; it leaves the "
              "precision unchanged (within 10 %%): %s\n",
              table.bias_moves_fix ? "PASS" : "FAIL", table.precision_unchanged ? "PASS" : "FAIL");
  std::printf("check (b): sigma_rho 500 mm gives a wider ground-entity error than 100 mm: %s\n",
              table.wider_with_sigma_rho ? "PASS" : "FAIL");

  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto csv = dir / "swarm_montecarlo.csv";
  {
    std::ofstream f(csv);
    if (!f) throw std::runtime_error(csv.string() + ": cannot open for writing");
    f << "part,mu_mm,sigma_mm,entity,trials,usable,mean_x_mm,mean_y_mm,sd_x_mm,sd_y_mm,"
         "thesis_mean_x_mm,thesis_mean_y_mm,thesis_sd_x_mm,thesis_sd_y_mm\n";
    for (const sw::Table35Row& r : rows) {
      const sw::AxisStats& st = r.error_mm;
      f << r.part << ',' << r.mu_mm << ',' << r.sigma_mm << ',' << r.entity << ',' << r.trials
        << ',' << st.n << ',' << g17(st.mean_m.x()) << ',' << g17(st.mean_m.y()) << ','
        << g17(st.sd_m.x()) << ',' << g17(st.sd_m.y());
      for (const std::string& t : thesis_of(r)) f << ',' << t;
      f << '\n';
    }
    f.close();
    if (!f) throw std::runtime_error(csv.string() + ": write failed");
  }
  // Plot: (a) sd per axis vs sigma_eta, ours for mu = 0 and the thesis's numbers.
  const auto png = dir / "swarm_montecarlo.png";
  const auto script = dir / "swarm_montecarlo.gp";
  {
    std::ofstream gp(script);
    if (!gp) throw std::runtime_error(script.string() + ": cannot open for writing");
    gp << "set terminal pngcairo size 1000,500 enhanced font ',10'\n"
       << "set output '" << png.string() << "'\nset datafile separator ','\n"
       << "f = '" << csv.string() << "'\n"
       << "set multiplot layout 1,2 title 'uwbkit study swarm-montecarlo (thesis Table 3.5), "
       << a.trials << " trials per case, seed " << a.seed << "'\n"
       << "set grid\nset key top left box opaque\n"
       << "set title '(a) ground entity vs infrastructure uncertainty, mu_{eta} = 0'\n"
       << "set xlabel 'sigma_{eta} [mm]'\nset ylabel 'sd of p_T error [mm]'\n"
       << "a(c) = (strcol(1) eq 'a' && column(2) == 0) ? column(c) : NaN\n"
       << "$thesis << EOD\n100,130,150\n300,280,420\n700,670,970\nEOD\n"
       << "plot f skip 1 u 3:(a(9)) w lp lw 2 pt 7 lc rgb 'red' t 'ours, x', \\\n"
       << "  f skip 1 u 3:(a(10)) w lp lw 2 pt 7 lc rgb 'blue' t 'ours, y', \\\n"
       << "  $thesis u 1:2 w p pt 6 ps 2 lc rgb 'red' t 'thesis, x', \\\n"
       << "  $thesis u 1:3 w p pt 6 ps 2 lc rgb 'blue' t 'thesis, y'\n"
       << "set title '(b) sd per axis vs ranging error (mu_{rho}/sigma_{rho} mm)'\n"
       << "set xlabel 'entity (1-6 = UAV p_i, 7 = ground p_T)'\nset ylabel 'sd [mm]'\n"
       << "set xrange [0.5:7.5]\nset logscale y\n"
       << "b(m, s, c) = (strcol(1) eq 'b' && column(2) == m && column(3) == s) ? column(c) : NaN\n"
       << "idx(x) = (strcol(4) eq 'T') ? 7 : real(substr(strcol(4), 2, 2))\n"
       << "plot for [m in '0 500'] for [s in '100 500'] f skip 1 "
       << "u (idx(0)):(sqrt(b(m + 0, s + 0, 9)**2 + b(m + 0, s + 0, 10)**2)) w lp lw 2 "
       << "t sprintf('ours |sd|, %s/%s', m, s)\n"
       << "unset multiplot\n";
  }
  run_gnuplot(script.string(), png.string());
  std::filesystem::remove(script);
  std::printf("\nwrote %s and %s (%.1f s)\n", csv.string().c_str(), png.string().c_str(),
              seconds_since(t0));
  return kExitOk;
}

const Study kSwarmMonteCarlo{
    "swarm-montecarlo",
    "Thesis Table 3.5: swarm ground-entity and UAV errors vs infrastructure and ranging noise",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<SwarmArgs>();
      a->threads = default_threads();
      sub.add_option("--trials", a->trials, "Trials per case (16 cases; >= 2)")
          ->capture_default_str();
      sub.add_option("--seed", a->seed, "Seed of every trial (printed)")->capture_default_str();
      sub.add_option("--threads", a->threads,
                     "Worker threads (default: hardware concurrency); the output does not "
                     "depend on it")
          ->capture_default_str();
      sub.add_option("-o,--out", a->out, "Output directory (CSV and PNG)")->capture_default_str();
      sub.add_option("--toa-sigma", a->toa_sigma_m,
                     "Per-UAV DTDoA arrival sigma [m] (< 0: from the DTDoA model, ~0.135 m)")
          ->capture_default_str();
      sub.add_option("--epochs", a->epochs, "Epochs per mission in (b) (>= 1)")
          ->capture_default_str();
      sub.add_flag("-q,--quiet", a->quiet, "No progress line");
      sub.callback([a, &exit_code] { exit_code = run_montecarlo(*a); });
    }};

}  // namespace
}  // namespace uwbkit
