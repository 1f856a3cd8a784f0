// `uwbkit study follow-baseline | follow-bias | follow-repeats`: thesis 3.1.2's Monte-Carlo
// studies of the UAV leader-follower's on-board fix (Figs 3.6-3.8 and the Kalman filter's R),
// whose tables are uwb::follow::baseline_study, bias_study and repeats_study
// (include/uwb/follow/fix_error_study.hpp) over run_fix_error_trials (fix_error.hpp): the leader
// 2-4 m from the UAV on any bearing, on the ground at z = h = 1.5 m, three anchors on the
// triangle of baseline b, Table 3.1 radios. Each prints its table beside what the thesis gives
// (mostly figures without numbers) and writes the figure's data (CSV) and a plot (PNG, gnuplot)
// to --out; docs/studies.md says where and why ours differ.
//
// This file parses, prints and plots. The trials are split in chunks over --threads threads here
// (the runner handed to the library); every trial draws its randomness from (seed, trial index)
// only and the statistics are summed in trial order, so the output is bit-identical for any
// thread count.
#include <algorithm>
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
#include "uwb/follow/fix_error_study.hpp"

namespace uwbkit {
namespace {

namespace follow = uwb::follow;
using follow::FixErrorScenario;
using follow::FixErrorStats;
using follow::FixErrorSummary;
using follow::FixErrorTrial;
using follow::LeaderMethod;

struct FollowArgs {
  std::int64_t trials = 0;
  std::uint64_t seed = 1;
  int threads = 1;
  bool quiet = false;
  std::string out;
  double baseline_m = follow::kThesisBaseline_m;
  double height_m = 1.5;
  double min_distance_m = 2.0;
  double max_distance_m = 4.0;
};

const char* method_name(LeaderMethod m) { return m == LeaderMethod::kLinear ? "LLS" : "NLLS"; }

// m = 0: LLS, 1: NLLS (the order of every table and CSV).
const FixErrorSummary& of(const follow::MethodPair& p, int m) { return m == 0 ? p.lls : p.nlls; }

// The study's base scenario from the common options.
FixErrorScenario base_scenario(const FollowArgs& a) {
  FixErrorScenario s;
  s.baseline_m = a.baseline_m;
  s.height_m = a.height_m;
  s.min_distance_m = a.min_distance_m;
  s.max_distance_m = a.max_distance_m;
  return s;
}

// Runs scenarios' trials over the thread pool, one progress line for the whole study (counted
// in fixes, so N_rep = 25 weighs 25 times N_rep = 1).
class Runner {
 public:
  Runner(const FollowArgs& a, const std::string& label, std::size_t total_fixes)
      : a_(a), progress_(label, total_fixes) {}

  std::vector<FixErrorTrial> run(const FixErrorScenario& s, std::int64_t n) {
    if (const std::string e = s.validate(); !e.empty()) throw std::invalid_argument(e);
    std::vector<FixErrorTrial> out = parallel_chunks<FixErrorTrial>(
        n, a_.threads, 256,
        [&](std::int64_t first, std::int64_t count) {
          return follow::run_fix_error_trials(s, a_.seed, first, count);
        },
        [&](std::int64_t done) {
          if (!a_.quiet) progress_.update(fixes_done_ + static_cast<std::size_t>(done * s.n_rep));
        });
    fixes_done_ += static_cast<std::size_t>(n * s.n_rep);
    if (!a_.quiet) progress_.update(fixes_done_);
    return out;
  }

  follow::FixErrorRunner runner() {
    return [this](const FixErrorScenario& s, std::int64_t n) { return run(s, n); };
  }

  void finish() {
    if (!a_.quiet) progress_.finish();
  }

 private:
  const FollowArgs& a_;
  Progress progress_;
  std::size_t fixes_done_ = 0;
};

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Short number for titles and labels.
std::string g6(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// Writes the gnuplot script `body` (after terminal/output lines) and runs it; removes it.
void plot(const std::filesystem::path& dir, const std::string& name, const std::string& size,
          const std::string& body) {
  const auto png = dir / (name + ".png");
  const auto script = dir / (name + ".gp");
  {
    std::ofstream gp(script);
    if (!gp) throw std::runtime_error(script.string() + ": cannot open for writing");
    gp << "set terminal pngcairo size " << size << " enhanced font ',10'\n"
       << "set output '" << png.string() << "'\n"
       << "set datafile separator ','\n"
       << body;
  }
  run_gnuplot(script.string(), png.string());
  std::filesystem::remove(script);
}

std::string stats_csv_header() {
  return "trials,usable,mean_error_m,rms_error_m,p50_error_m,p95_error_m,mean_ex_m,mean_ey_m,"
         "r_xx_m2,r_xy_m2,r_yy_m2";
}

std::string stats_csv(const FixErrorSummary& s) {
  std::string r = std::to_string(s.st.trials);
  const auto add = [&r](const std::string& x) {
    r.push_back(',');
    r.append(x);
  };
  add(std::to_string(s.st.usable));
  for (double x : {s.st.mean_error_m, s.st.rms_error_m, s.p50_m, s.p95_m, s.st.mean_e_m.x(),
                   s.st.mean_e_m.y(), s.st.cov_m2(0, 0), s.st.cov_m2(0, 1), s.st.cov_m2(1, 1)})
    add(g17(x));
  return r;
}

void print_scenario(const FollowArgs& a, const char* name, const std::string& what) {
  std::printf("%s: seed %llu, %s, %d thread%s\n", name, static_cast<unsigned long long>(a.seed),
              what.c_str(), a.threads, a.threads == 1 ? "" : "s");
  std::printf("scenario: leader %.3g-%.3g m from the UAV centre (uniform), any bearing (uniform), "
              "on the ground at z = h = %.3g m (h known); Table 3.1 radios (beta 584/695/617 mm, "
              "sigma 41/48/38 mm)\n",
              a.min_distance_m, a.max_distance_m, a.height_m);
}

void check_common(const FollowArgs& a, std::int64_t min_trials, const char* trials_rule) {
  if (a.trials < min_trials) {
    std::string m = "--trials: must be >= ";
    m.append(std::to_string(min_trials)).append(trials_rule);
    throw std::invalid_argument(m);
  }
  if (a.threads < 1 || a.threads > 256)
    throw std::invalid_argument("--threads: must be in [1, 256]");
  if (!std::isfinite(a.baseline_m) || !(a.baseline_m > 0))
    throw std::invalid_argument("--baseline: must be > 0");
  if (!std::isfinite(a.height_m) || a.height_m < 0)
    throw std::invalid_argument("--height: must be >= 0");
  if (!std::isfinite(a.min_distance_m) || !(a.min_distance_m > 0))
    throw std::invalid_argument("--distance-min: must be > 0");
  if (!std::isfinite(a.max_distance_m) || a.max_distance_m < a.min_distance_m)
    throw std::invalid_argument("--distance-max: must be >= --distance-min");
  FixErrorScenario s = base_scenario(a);
  if (const std::string e = s.validate(); !e.empty()) {
    std::string m = "bad scenario option: ";
    m.append(e);
    throw std::invalid_argument(m);
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---- follow-baseline (Fig. 3.6) --------------------------------------------------------------
// 13 baselines b = 0.1, 0.1333, ..., 0.5 m (follow::fig36_baseline_m).

int run_baseline(const FollowArgs& a) {
  check_common(a, follow::kFig36Baselines, " (one per baseline)");
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = std::to_string(a.trials);
  what.append(" trials over 13 baselines b = 0.1..0.5 m, m_i = 5, each trial solved by LLS and "
              "NLLS");
  print_scenario(a, "follow-baseline", what);
  Runner runner(a, "follow-baseline", static_cast<std::size_t>(2 * a.trials));
  const follow::BaselineTable table =
      follow::baseline_study(base_scenario(a), a.trials, runner.runner());
  const std::vector<follow::BaselineRow>& rows = table.rows;
  runner.finish();

  std::printf("\nFig. 3.6 layout: position error ||p_r - p_hat_r|| [m] vs baseline b\n");
  std::printf("%7s %7s | %8s %8s | %8s %8s | %9s\n", "b [m]", "trials", "LLS mean", "LLS p95",
              "NLLS mean", "NLLS p95", "NLLS/LLS");
  for (const follow::BaselineRow& r : rows)
    std::printf("%7.4f %7lld | %8.4f %8.4f | %9.4f %8.4f | %9.3f\n", r.baseline_m,
                static_cast<long long>(r.s.lls.st.trials), r.s.lls.st.mean_error_m, r.s.lls.p95_m,
                r.s.nlls.st.mean_error_m, r.s.nlls.p95_m,
                r.s.nlls.st.mean_error_m / r.s.lls.st.mean_error_m);
  std::printf("\nthesis Fig. 3.6 (figure only, no numbers in the text): the error falls as b "
              "grows, NLLS below LLS, b = 0.2 m 'sufficient to have good precision'\n");
  std::printf("check: mean error decreases with b for both methods: %s; NLLS < LLS at every b: "
              "%s\n",
              table.mean_decreases ? "PASS" : "FAIL", table.nlls_below_lls ? "PASS" : "FAIL");

  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto csv = dir / "follow_baseline.csv";
  std::ofstream f = open_output(csv);
  f << "b_m,method," << stats_csv_header() << "\n";
  for (const follow::BaselineRow& r : rows)
    for (int m = 0; m < 2; ++m)
      f << g17(r.baseline_m) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << stats_csv(of(r.s, m))
        << '\n';
  close_output(f, csv);
  std::string body = "f = '";
  body.append(csv.string())
      .append("'\nset title 'uwbkit study follow-baseline (thesis Fig. 3.6): m_i = 5, leader ")
      .append(g6(a.min_distance_m))
      .append("-")
      .append(g6(a.max_distance_m))
      .append(" m, Table 3.1 radios'\n")
      .append("set xlabel 'baseline b [m]'\nset ylabel 'position error [m]'\nset grid\n"
              "set key top right box opaque\nset yrange [0:*]\nset xrange [0.09:0.51]\n"
              "plot f skip 1 every 2 u 1:5 w lp lw 2 pt 7 lc rgb 'red' t 'LLS mean', \\\n"
              "  f skip 1 every 2::1 u 1:5 w lp lw 2 pt 7 lc rgb 'blue' t 'NLLS mean', \\\n"
              "  f skip 1 every 2 u 1:8 w lp dt 2 pt 6 lc rgb 'red' t 'LLS 95 %', \\\n"
              "  f skip 1 every 2::1 u 1:8 w lp dt 2 pt 6 lc rgb 'blue' t 'NLLS 95 %'\n");
  plot(dir, "follow_baseline", "900,600", body);
  std::printf("\nwrote %s and %s (%.1f s)\n", csv.string().c_str(),
              (dir / "follow_baseline.png").string().c_str(), seconds_since(t0));
  return kExitOk;
}

// ---- follow-bias (Fig. 3.7) ------------------------------------------------------------------

int run_bias(const FollowArgs& a) {
  check_common(a, 1, " (per bias value)");
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = std::to_string(a.trials);
  what.append(" trials per bias beta = 0, 5, 10, 15, 20 cm (equal on the three anchors, left "
              "uncompensated), b = ")
      .append(g6(a.baseline_m))
      .append(" m, m_i = 5, LLS and NLLS on the same draws");
  print_scenario(a, "follow-bias", what);
  constexpr std::size_t kN = follow::kFig37Biases_m.size();
  constexpr int kBins = 50;
  Runner runner(a, "follow-bias", static_cast<std::size_t>(2 * kN * a.trials));
  const follow::BiasTable table =
      follow::bias_study(base_scenario(a), a.trials, runner.runner(), kBins);
  runner.finish();

  std::printf("\nFig. 3.7 layout: position error ||p_r - p_hat_r|| [m] with an uncompensated "
              "bias beta_i\n");
  std::printf("%8s | %8s %8s %8s | %9s %8s %8s\n", "beta [m]", "LLS mean", "LLS p50", "LLS p95",
              "NLLS mean", "NLLS p50", "NLLS p95");
  for (const follow::BiasRow& r : table.rows)
    std::printf("%8.2f | %8.4f %8.4f %8.4f | %9.4f %8.4f %8.4f\n", r.bias_m,
                r.s.lls.st.mean_error_m, r.s.lls.p50_m, r.s.lls.p95_m, r.s.nlls.st.mean_error_m,
                r.s.nlls.p50_m, r.s.nlls.p95_m);
  std::printf("\nthesis Fig. 3.7 (histograms at beta = 0.2 m only, no numbers in the text): the "
              "error 'well contained by the NLLS, while the LLS returns quite bad results'; "
              "calibration 'a clear performance booster'\n");

  // Histograms of ||e||: 50 bins over [0, hi), hi the largest 99.5 % quantile rounded up.
  const double hi = table.hist_hi_m;
  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto csv = dir / "follow_bias.csv";
  std::ofstream f = open_output(csv);
  f << "bias_m,method," << stats_csv_header() << "\n";
  for (const follow::BiasRow& r : table.rows)
    for (int m = 0; m < 2; ++m)
      f << g17(r.bias_m) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << stats_csv(of(r.s, m))
        << '\n';
  close_output(f, csv);
  const auto hcsv = dir / "follow_bias_hist.csv";
  std::ofstream hf = open_output(hcsv);
  hf << "bias_m,method,bin_lo_m,bin_hi_m,count,density_per_m\n";
  for (const follow::BiasRow& r : table.rows)
    for (int m = 0; m < 2; ++m) {
      const uwb::Histogram& h = m == 0 ? r.lls_hist : r.nlls_hist;
      const std::size_t n = of(r.s, m).norm_m.size();
      for (std::size_t i = 0; i < h.count.size(); ++i)
        hf << g17(r.bias_m) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << g17(h.edge(i)) << ','
           << g17(h.edge(i + 1)) << ',' << h.count[i] << ',' << g17(h.density(i, n)) << '\n';
      hf << g17(r.bias_m) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << g17(hi) << ",inf,"
         << h.over << ",0\n";
    }
  close_output(hf, hcsv);
  std::string body = "f = '";
  body.append(hcsv.string())
      .append("'\ng = '")
      .append(csv.string())
      .append("'\nset multiplot layout 2,1 title 'uwbkit study follow-bias (thesis Fig. 3.7): "
              "uncompensated bias, b = ")
      .append(g6(a.baseline_m))
      .append(" m, m_i = 5' font ',12'\n")
      .append("h(b, s) = (abs(column(1) - b) < 1e-9 && strcol(2) eq s && strcol(4) ne 'inf') ? "
              "column(6) : NaN\nmid(a, b) = (column(a) + column(b)) / 2\nset grid\n"
              "set title 'histogram of the position error'\n"
              "set xlabel 'position error ||p_r - p@^{\\^}_r|| [m]'\n"
              "set ylabel 'density [1/m]'\nset key top right box opaque\nset style fill "
              "transparent solid 0.35\n"
              "plot f skip 1 u (mid(3, 4)):(h(0.2, 'LLS')) "
              "w boxes lc rgb 'red' t 'LLS, beta = 0.2 m', \\\n"
              "  f skip 1 u (mid(3, 4)):(h(0.2, 'NLLS')) "
              "w boxes lc rgb 'blue' t 'NLLS, beta = 0.2 m', \\\n"
              "  f skip 1 u (mid(3, 4)):(h(0, 'LLS')) "
              "w steps lw 2 lc rgb 'dark-red' t 'LLS, beta = 0', \\\n"
              "  f skip 1 u (mid(3, 4)):(h(0, 'NLLS')) "
              "w steps lw 2 lc rgb 'dark-blue' t 'NLLS, beta = 0'\n"
              "set title 'error vs bias'\nset xlabel 'uncompensated bias beta_i [m]'\n"
              "set ylabel 'position error [m]'\nset yrange [0:*]\nset key top left\n"
              "plot g skip 1 every 2 u 1:5 w lp lw 2 pt 7 lc rgb 'red' t 'LLS mean', \\\n"
              "  g skip 1 every 2::1 u 1:5 w lp lw 2 pt 7 lc rgb 'blue' t 'NLLS mean', \\\n"
              "  g skip 1 every 2 u 1:8 w lp dt 2 pt 6 lc rgb 'red' t 'LLS 95 %', \\\n"
              "  g skip 1 every 2::1 u 1:8 w lp dt 2 pt 6 lc rgb 'blue' t 'NLLS 95 %'\n"
              "unset multiplot\n");
  plot(dir, "follow_bias", "900,1000", body);
  std::printf("\nwrote %s, %s and %s (%.1f s)\n", csv.string().c_str(), hcsv.string().c_str(),
              (dir / "follow_bias.png").string().c_str(), seconds_since(t0));
  return kExitOk;
}

// ---- follow-repeats (Fig. 3.8 and R) ----------------------------------------------------------
// The variants of the R investigation are follow::fig38_variants.

int run_repeats(const FollowArgs& a) {
  check_common(a, 2, " (per case)");
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = std::to_string(a.trials);
  what.append(" trials per case, N_rep = 1 and 25 fixes of m_i = 5 ranges per anchor averaged, "
              "b = ")
      .append(g6(a.baseline_m))
      .append(" m, LLS and NLLS on the same draws");
  print_scenario(a, "follow-repeats", what);
  constexpr auto kNrep = follow::kFig38Nrep;
  constexpr auto kThesisR = follow::kThesisR_m2;
  constexpr int kBins = 60;
  std::size_t fixes = 2 * static_cast<std::size_t>(a.trials) * (1 + 25);
  for (const follow::RepeatsVariant& v : follow::fig38_variants(base_scenario(a)))
    fixes += static_cast<std::size_t>(a.trials * v.scenario.n_rep);
  Runner runner(a, "follow-repeats", fixes);
  const follow::RepeatsTable table =
      follow::repeats_study(base_scenario(a), a.trials, runner.runner(), kBins);
  runner.finish();

  std::printf("\nFig. 3.8 layout: errors e_x = x - x_hat, e_y = y - y_hat [m] and R = cov(e) "
              "[m^2]\n");
  std::printf("%-6s %-5s | %8s %8s %8s %8s | %9s %9s %9s | %8s\n", "N_rep", "", "E e_x", "sd e_x",
              "E e_y", "sd e_y", "R_xx", "R_xy", "R_yy", "mean|e|");
  for (int r = 0; r < 2; ++r)
    for (int m = 0; m < 2; ++m) {
      const FixErrorStats& st = of(table.fig38[static_cast<std::size_t>(r)].s, m).st;
      std::printf("%-6d %-5s | %+8.4f %8.4f %+8.4f %8.4f | %9.5f %+9.5f %9.5f | %8.4f\n",
                  kNrep[static_cast<std::size_t>(r)], m == 0 ? "LLS" : "NLLS", st.mean_e_m.x(),
                  std::sqrt(st.cov_m2(0, 0)), st.mean_e_m.y(), std::sqrt(st.cov_m2(1, 1)),
                  st.cov_m2(0, 0), st.cov_m2(0, 1), st.cov_m2(1, 1), st.mean_error_m);
    }
  std::printf("%-6s %-5s | %8s %8s %8s %8s | %9.3f %+9.3f %9.3f | %8s\n", "thesis", "NLLS", "-",
              "-", "-", "-", kThesisR[0], kThesisR[1], kThesisR[2], "-");
  std::printf("\nthesis Fig. 3.8 (figure only): 'increasing N_rep significantly improves the "
              "accuracy'; R from the NLLS 'with the aforementioned parameters' (N_rep not said)\n");
  const double ratio = table.trace_ratio;
  std::printf("check: NLLS trace R, N_rep 1 / N_rep 25 = %.1f (25 for unbiased independent "
              "fixes)\n",
              ratio);

  std::printf("\nWhat would give the thesis's R? NLLS, N_rep 1 and the base scenario except the "
              "change named\n");
  std::printf("%-34s | %9s %9s %9s | %8s %8s %8s\n", "case", "R_xx", "R_xy", "R_yy", "mean|e|",
              "E e_x", "E e_y");
  for (const follow::VariantRow& v : table.variants) {
    const FixErrorStats& st = v.s.st;
    std::printf("%-34s | %9.4f %+9.4f %9.4f | %8.4f %+8.4f %+8.4f\n", v.name.c_str(),
                st.cov_m2(0, 0), st.cov_m2(0, 1), st.cov_m2(1, 1), st.mean_error_m,
                st.mean_e_m.x(), st.mean_e_m.y());
  }
  std::printf("%-34s | %9.3f %+9.3f %9.3f |\n", "thesis R", kThesisR[0], kThesisR[1],
              kThesisR[2]);
  std::printf("\nR ~ d^2: the base per-axis R %.4f m^2 at ~%.3g m reaches the thesis's %.3f m^2 "
              "at d ~ %.1f m\n",
              table.base_axis_m2, table.mid_distance_m, (kThesisR[0] + kThesisR[2]) / 2,
              table.thesis_distance_m);

  // Histograms of e_x and e_y: 60 bins over [-hi, hi), hi the largest 99.5 % |e| rounded up.
  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto csv = dir / "follow_repeats.csv";
  std::ofstream f = open_output(csv);
  f << "case,n_rep,method," << stats_csv_header() << "\n";
  for (int r = 0; r < 2; ++r)
    for (int m = 0; m < 2; ++m)
      f << "fig3.8," << kNrep[static_cast<std::size_t>(r)] << ',' << (m == 0 ? "LLS" : "NLLS")
        << ',' << stats_csv(of(table.fig38[static_cast<std::size_t>(r)].s, m)) << '\n';
  for (const follow::VariantRow& v : table.variants)
    f << '"' << v.name << "\"," << v.n_rep << ',' << method_name(v.method) << ','
      << stats_csv(v.s) << '\n';
  close_output(f, csv);
  const auto hcsv = dir / "follow_repeats_hist.csv";
  std::ofstream hf = open_output(hcsv);
  hf << "n_rep,method,axis,bin_lo_m,bin_hi_m,count,density_per_m\n";
  for (const follow::RepeatsRow& row : table.fig38)
    for (int m = 0; m < 2; ++m)
      for (int ax = 0; ax < 2; ++ax) {
        const auto mi = static_cast<std::size_t>(m);
        const uwb::Histogram& h = ax == 0 ? row.ex_hist[mi] : row.ey_hist[mi];
        const std::size_t n = of(row.s, m).ex_m.size();
        for (std::size_t i = 0; i < h.count.size(); ++i)
          hf << row.n_rep << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << (ax == 0 ? "x" : "y")
             << ',' << g17(h.edge(i)) << ',' << g17(h.edge(i + 1)) << ',' << h.count[i] << ','
             << g17(h.density(i, n)) << '\n';
      }
  close_output(hf, hcsv);
  std::string body = "f = '";
  body.append(hcsv.string())
      .append("'\nset multiplot layout 2,1 title 'uwbkit study follow-repeats (thesis Fig. 3.8): "
              "b = ")
      .append(g6(a.baseline_m))
      .append(" m, m_i = 5, mean of N_{rep} fixes' font ',12'\n")
      .append("h(n, s, a) = (column(1) == n && strcol(2) eq s && strcol(3) eq a) ? column(7) : "
              "NaN\nmid(a, b) = (column(a) + column(b)) / 2\nset grid\nset ylabel 'density [1/m]'\n"
              "set key top right box opaque\nset logscale y\nset yrange [0.01:*]\n");
  for (const char* ax : {"x", "y"}) {
    body.append("set title 'e_")
        .append(ax)
        .append(" = ")
        .append(ax)
        .append(" - ")
        .append(ax)
        .append("_{hat}'\nset xlabel 'e_")
        .append(ax)
        .append(" [m]'\nplot ");
    bool first = true;
    for (int n : kNrep)
      for (const char* m : {"LLS", "NLLS"}) {
        if (!first) body.append(", \\\n  ");
        first = false;
        body.append("f skip 1 u (mid(4, 5)):(h(")
            .append(std::to_string(n))
            .append(", '")
            .append(m)
            .append("', '")
            .append(ax)
            .append("')) w steps lw 2 lc rgb '")
            .append(m[0] == 'L' ? (n == 1 ? "red" : "dark-orange")
                                : (n == 1 ? "blue" : "dark-green"))
            .append("' t '")
            .append(m)
            .append(", N_{rep} = ")
            .append(std::to_string(n))
            .append("'");
      }
    body.append("\n");
  }
  body.append("unset multiplot\n");
  plot(dir, "follow_repeats", "900,1000", body);
  std::printf("\nwrote %s, %s and %s (%.1f s)\n", csv.string().c_str(), hcsv.string().c_str(),
              (dir / "follow_repeats.png").string().c_str(), seconds_since(t0));
  return kExitOk;
}

void add_common(CLI::App& sub, FollowArgs& a, std::int64_t default_trials, const char* name,
                const char* trials_help) {
  a.trials = default_trials;
  a.threads = default_threads();
  a.out = name;
  sub.add_option("--trials", a.trials, trials_help)->capture_default_str();
  sub.add_option("--seed", a.seed, "Seed of every trial (printed)")->capture_default_str();
  sub.add_option("--threads", a.threads,
                 "Worker threads (default: hardware concurrency); the output does not depend "
                 "on it")
      ->capture_default_str();
  sub.add_option("-o,--out", a.out, "Output directory (CSV and PNG)")->capture_default_str();
  sub.add_option("--height", a.height_m, "h: UAV height above the leader's ground plane [m]")
      ->capture_default_str();
  sub.add_option("--distance-min", a.min_distance_m,
                 "Leader's horizontal distance from the UAV, uniform from [m]")
      ->capture_default_str();
  sub.add_option("--distance-max", a.max_distance_m, "... to [m]")->capture_default_str();
  sub.add_flag("-q,--quiet", a.quiet, "No progress line");
}

const Study kFollowBaseline{
    "follow-baseline",
    "Thesis Fig. 3.6: leader-fix error vs anchor baseline b = 0.1..0.5 m, LLS vs NLLS",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<FollowArgs>();
      add_common(sub, *a, 52000, "follow-baseline",
                 "Trials in all, split over the 13 baselines (>= 13)");
      sub.callback([a, &exit_code] { exit_code = run_baseline(*a); });
    }};

const Study kFollowBias{
    "follow-bias",
    "Thesis Fig. 3.7: leader-fix error histograms with an uncompensated bias of 0-20 cm",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<FollowArgs>();
      add_common(sub, *a, 4000, "follow-bias", "Trials per bias value (>= 1)");
      sub.add_option("--baseline", a->baseline_m, "b [m]")->capture_default_str();
      sub.callback([a, &exit_code] { exit_code = run_bias(*a); });
    }};

const Study kFollowRepeats{
    "follow-repeats",
    "Thesis Fig. 3.8 and R: e_x, e_y for N_rep = 1 vs 25 averaged fixes, the fix covariance",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<FollowArgs>();
      add_common(sub, *a, 4000, "follow-repeats", "Trials per case (>= 2)");
      sub.add_option("--baseline", a->baseline_m, "b [m]")->capture_default_str();
      sub.callback([a, &exit_code] { exit_code = run_repeats(*a); });
    }};

}  // namespace
}  // namespace uwbkit
