// `uwbkit study follow-baseline | follow-bias | follow-repeats`: thesis 3.1.2's Monte-Carlo
// studies of the UAV leader-follower's on-board fix (Figs 3.6-3.8 and the Kalman filter's R),
// run through uwb::follow::run_fix_error_trials (include/uwb/follow/fix_error.hpp): the leader
// 2-4 m from the UAV on any bearing, on the ground at z = h = 1.5 m, three anchors on the
// triangle of baseline b, Table 3.1 radios. Each prints its table beside what the thesis gives
// (mostly figures without numbers) and writes the figure's data (CSV) and a plot (PNG, gnuplot)
// to --out; docs/studies.md says where and why ours differ.
//
// Trials are split in chunks over --threads threads; every trial draws its randomness from
// (seed, trial index) only and the statistics are summed in trial order, so the output is
// bit-identical for any thread count.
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
#include "uwb/follow/fix_error.hpp"

namespace uwbkit {
namespace {

namespace follow = uwb::follow;
using follow::FixErrorScenario;
using follow::FixErrorStats;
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

// The study's base scenario from the common options.
FixErrorScenario base_scenario(const FollowArgs& a) {
  FixErrorScenario s;
  s.baseline_m = a.baseline_m;
  s.height_m = a.height_m;
  s.min_distance_m = a.min_distance_m;
  s.max_distance_m = a.max_distance_m;
  return s;
}

FixErrorScenario with_method(FixErrorScenario s, LeaderMethod m) {
  s.fix.method = m;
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

  void finish() {
    if (!a_.quiet) progress_.finish();
  }

 private:
  const FollowArgs& a_;
  Progress progress_;
  std::size_t fixes_done_ = 0;
};

// Order statistics of ||e|| over the usable trials.
struct Summary {
  FixErrorStats st;
  double p50_m = 0, p95_m = 0, p995_m = 0;
  std::vector<double> norms, ex, ey;
};

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(sorted.size() - 1, k)];
}

Summary summarize(const std::vector<FixErrorTrial>& t) {
  Summary s;
  s.st = follow::summarize_fix_error(t);
  for (const FixErrorTrial& x : t) {
    if (!x.usable()) continue;
    const uwb::Vec2 e = x.error_r();
    s.norms.push_back(e.norm());
    s.ex.push_back(e.x());
    s.ey.push_back(e.y());
  }
  std::vector<double> n = s.norms;
  std::sort(n.begin(), n.end());
  s.p50_m = quantile(n, 0.5);
  s.p95_m = quantile(n, 0.95);
  s.p995_m = quantile(n, 0.995);
  return s;
}

// Fixed-width histogram of `v` on [lo, hi); values outside are counted in under/over.
struct Histogram {
  double lo = 0, hi = 1;
  std::vector<std::int64_t> count;
  std::int64_t under = 0, over = 0;
};

Histogram histogram(const std::vector<double>& v, double lo, double hi, int bins) {
  Histogram h{lo, hi, std::vector<std::int64_t>(static_cast<std::size_t>(bins), 0), 0, 0};
  for (double x : v) {
    if (x < lo) {
      ++h.under;
    } else if (x >= hi) {
      ++h.over;
    } else {
      const auto k = static_cast<std::size_t>((x - lo) / (hi - lo) * bins);
      ++h.count[std::min(k, h.count.size() - 1)];
    }
  }
  return h;
}

double round_up(double x, double step) { return std::max(step, std::ceil(x / step) * step); }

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

std::string stats_csv(const Summary& s) {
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
// 13 baselines b = 0.1, 0.1333, ..., 0.5 m: 13 x 4000 = the thesis's 52,000 trials, 4000 per b as
// in its bias study (the thesis gives neither the grid nor the split).
constexpr int kBaselines = 13;
double baseline_k(int k) { return 0.1 + 0.4 * k / (kBaselines - 1); }

int run_baseline(const FollowArgs& a) {
  check_common(a, kBaselines, " (one per baseline)");
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = std::to_string(a.trials);
  what.append(" trials over 13 baselines b = 0.1..0.5 m, m_i = 5, each trial solved by LLS and "
              "NLLS");
  print_scenario(a, "follow-baseline", what);
  Runner runner(a, "follow-baseline", static_cast<std::size_t>(2 * a.trials));
  struct Row {
    double b;
    Summary s[2];
  };
  std::vector<Row> rows;
  for (int k = 0; k < kBaselines; ++k) {
    const std::int64_t n = a.trials / kBaselines + (k < a.trials % kBaselines ? 1 : 0);
    FixErrorScenario s = base_scenario(a);
    s.baseline_m = baseline_k(k);
    Row r{s.baseline_m, {}};
    for (int m = 0; m < 2; ++m) {
      const auto method = m == 0 ? LeaderMethod::kLinear : LeaderMethod::kGaussNewton;
      r.s[m] = summarize(runner.run(with_method(s, method), n));
    }
    rows.push_back(std::move(r));
  }
  runner.finish();

  std::printf("\nFig. 3.6 layout: position error ||p_r - p_hat_r|| [m] vs baseline b\n");
  std::printf("%7s %7s | %8s %8s | %8s %8s | %9s\n", "b [m]", "trials", "LLS mean", "LLS p95",
              "NLLS mean", "NLLS p95", "NLLS/LLS");
  bool nlls_better = true, decreasing = true;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::printf("%7.4f %7lld | %8.4f %8.4f | %9.4f %8.4f | %9.3f\n", r.b,
                static_cast<long long>(r.s[0].st.trials), r.s[0].st.mean_error_m, r.s[0].p95_m,
                r.s[1].st.mean_error_m, r.s[1].p95_m,
                r.s[1].st.mean_error_m / r.s[0].st.mean_error_m);
    nlls_better = nlls_better && r.s[1].st.mean_error_m < r.s[0].st.mean_error_m;
    if (i > 0)
      for (int m = 0; m < 2; ++m)
        decreasing = decreasing && r.s[m].st.mean_error_m < rows[i - 1].s[m].st.mean_error_m;
  }
  std::printf("\nthesis Fig. 3.6 (figure only, no numbers in the text): the error falls as b "
              "grows, NLLS below LLS, b = 0.2 m 'sufficient to have good precision'\n");
  std::printf("check: mean error decreases with b for both methods: %s; NLLS < LLS at every b: "
              "%s\n",
              decreasing ? "PASS" : "FAIL", nlls_better ? "PASS" : "FAIL");

  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto csv = dir / "follow_baseline.csv";
  std::ofstream f = open_output(csv);
  f << "b_m,method," << stats_csv_header() << "\n";
  for (const Row& r : rows)
    for (int m = 0; m < 2; ++m)
      f << g17(r.b) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << stats_csv(r.s[m]) << '\n';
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
const double kBiases_m[] = {0.0, 0.05, 0.10, 0.15, 0.20};

int run_bias(const FollowArgs& a) {
  check_common(a, 1, " (per bias value)");
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = std::to_string(a.trials);
  what.append(" trials per bias beta = 0, 5, 10, 15, 20 cm (equal on the three anchors, left "
              "uncompensated), b = ")
      .append(g6(a.baseline_m))
      .append(" m, m_i = 5, LLS and NLLS on the same draws");
  print_scenario(a, "follow-bias", what);
  constexpr std::size_t kN = std::size(kBiases_m);
  Runner runner(a, "follow-bias", static_cast<std::size_t>(2 * kN * a.trials));
  Summary s[kN][2];
  for (std::size_t k = 0; k < kN; ++k) {
    FixErrorScenario sc = base_scenario(a);
    // The radios carry Table 3.1's bias plus beta; the estimator compensates Table 3.1 only.
    for (auto& r : sc.radios) r.bias.b0_m += kBiases_m[k];
    for (int m = 0; m < 2; ++m) {
      const auto method = m == 0 ? LeaderMethod::kLinear : LeaderMethod::kGaussNewton;
      s[k][m] = summarize(runner.run(with_method(sc, method), a.trials));
    }
  }
  runner.finish();

  std::printf("\nFig. 3.7 layout: position error ||p_r - p_hat_r|| [m] with an uncompensated "
              "bias beta_i\n");
  std::printf("%8s | %8s %8s %8s | %9s %8s %8s\n", "beta [m]", "LLS mean", "LLS p50", "LLS p95",
              "NLLS mean", "NLLS p50", "NLLS p95");
  for (std::size_t k = 0; k < kN; ++k)
    std::printf("%8.2f | %8.4f %8.4f %8.4f | %9.4f %8.4f %8.4f\n", kBiases_m[k],
                s[k][0].st.mean_error_m, s[k][0].p50_m, s[k][0].p95_m, s[k][1].st.mean_error_m,
                s[k][1].p50_m, s[k][1].p95_m);
  std::printf("\nthesis Fig. 3.7 (histograms at beta = 0.2 m only, no numbers in the text): the "
              "error 'well contained by the NLLS, while the LLS returns quite bad results'; "
              "calibration 'a clear performance booster'\n");

  // Histograms of ||e||: 50 bins over [0, hi), hi the largest 99.5 % quantile rounded up.
  double hi = 0;
  for (const auto& row : s)
    for (const auto& x : row) hi = std::max(hi, x.p995_m);
  hi = round_up(hi, 0.1);
  constexpr int kBins = 50;
  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto csv = dir / "follow_bias.csv";
  std::ofstream f = open_output(csv);
  f << "bias_m,method," << stats_csv_header() << "\n";
  for (std::size_t k = 0; k < kN; ++k)
    for (int m = 0; m < 2; ++m)
      f << g17(kBiases_m[k]) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << stats_csv(s[k][m])
        << '\n';
  close_output(f, csv);
  const auto hcsv = dir / "follow_bias_hist.csv";
  std::ofstream hf = open_output(hcsv);
  hf << "bias_m,method,bin_lo_m,bin_hi_m,count,density_per_m\n";
  for (std::size_t k = 0; k < kN; ++k)
    for (int m = 0; m < 2; ++m) {
      const Histogram h = histogram(s[k][m].norms, 0, hi, kBins);
      const double w = hi / kBins;
      const double n = static_cast<double>(s[k][m].norms.size());
      for (int i = 0; i < kBins; ++i) {
        const std::int64_t c = h.count[static_cast<std::size_t>(i)];
        hf << g17(kBiases_m[k]) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << g17(i * w) << ','
           << g17((i + 1) * w) << ',' << c << ',' << g17(static_cast<double>(c) / (n * w))
           << '\n';
      }
      hf << g17(kBiases_m[k]) << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << g17(hi)
         << ",inf," << h.over << ",0\n";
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
const double kThesisR[3] = {0.627, 0.001, 0.630};  // R_xx, R_xy, R_yy [m^2]

// One row of the R investigation: a change of the base scenario (N_rep = 1 unless said).
struct Variant {
  const char* name;
  void (*apply)(FixErrorScenario&);
};

void set_distance(FixErrorScenario& s, double min_m, double max_m) {
  s.min_distance_m = min_m;
  s.max_distance_m = max_m;
}

void table_bias_left_in(FixErrorScenario& s) {
  for (auto& c : s.compensation) c.bias = uwb::model::RangeBias{};
}

const Variant kVariants[] = {
    {"base: NLLS, N_rep 1", [](FixErrorScenario&) {}},
    {"LLS", [](FixErrorScenario& s) { s.fix.method = LeaderMethod::kLinear; }},
    {"m_i = 1", [](FixErrorScenario& s) { s.repeats = 1; }},
    {"b = 0.1 m", [](FixErrorScenario& s) { s.baseline_m = 0.1; }},
    {"leader 4-6 m", [](FixErrorScenario& s) { set_distance(s, 4, 6); }},
    {"leader 9-11 m", [](FixErrorScenario& s) { set_distance(s, 9, 11); }},
    {"leader 14-16 m", [](FixErrorScenario& s) { set_distance(s, 14, 16); }},
    {"m_i = 1, b = 0.1 m",
     [](FixErrorScenario& s) {
       s.repeats = 1;
       s.baseline_m = 0.1;
     }},
    {"m_i = 1, leader 5-7 m",
     [](FixErrorScenario& s) {
       s.repeats = 1;
       set_distance(s, 5, 7);
     }},
    {"leader ahead (+-30 deg)",
     [](FixErrorScenario& s) {
       s.min_bearing_rad = -std::numbers::pi / 6;
       s.max_bearing_rad = std::numbers::pi / 6;
     }},
    {"tag 1 m above ground", [](FixErrorScenario& s) { s.tag_elevation_m = 1.0; }},
    {"20 cm bias left in (equal)",
     [](FixErrorScenario& s) {
       for (auto& r : s.radios) r.bias.b0_m += 0.2;
     }},
    {"Table 3.1 bias left in", table_bias_left_in},
    {"Table 3.1 bias left in, LLS",
     [](FixErrorScenario& s) {
       table_bias_left_in(s);
       s.fix.method = LeaderMethod::kLinear;
     }},
    {"Table 3.1 bias left in, N_rep 25",
     [](FixErrorScenario& s) {
       table_bias_left_in(s);
       s.n_rep = 25;
     }},
};

int run_repeats(const FollowArgs& a) {
  check_common(a, 2, " (per case)");
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = std::to_string(a.trials);
  what.append(" trials per case, N_rep = 1 and 25 fixes of m_i = 5 ranges per anchor averaged, "
              "b = ")
      .append(g6(a.baseline_m))
      .append(" m, LLS and NLLS on the same draws");
  print_scenario(a, "follow-repeats", what);
  constexpr int kNrep[2] = {1, 25};
  std::size_t fixes = 2 * static_cast<std::size_t>(a.trials) * (1 + 25);
  for (const Variant& v : kVariants) {
    FixErrorScenario s = base_scenario(a);
    v.apply(s);
    fixes += static_cast<std::size_t>(a.trials * s.n_rep);
  }
  Runner runner(a, "follow-repeats", fixes);
  Summary s[2][2];  // [N_rep index][LLS, NLLS]
  for (int r = 0; r < 2; ++r) {
    FixErrorScenario sc = base_scenario(a);
    sc.n_rep = kNrep[r];
    for (int m = 0; m < 2; ++m) {
      const auto method = m == 0 ? LeaderMethod::kLinear : LeaderMethod::kGaussNewton;
      s[r][m] = summarize(runner.run(with_method(sc, method), a.trials));
    }
  }
  std::vector<Summary> vs;
  for (const Variant& v : kVariants) {
    FixErrorScenario sc = base_scenario(a);
    v.apply(sc);
    vs.push_back(summarize(runner.run(sc, a.trials)));
  }
  runner.finish();

  std::printf("\nFig. 3.8 layout: errors e_x = x - x_hat, e_y = y - y_hat [m] and R = cov(e) "
              "[m^2]\n");
  std::printf("%-6s %-5s | %8s %8s %8s %8s | %9s %9s %9s | %8s\n", "N_rep", "", "E e_x", "sd e_x",
              "E e_y", "sd e_y", "R_xx", "R_xy", "R_yy", "mean|e|");
  for (int r = 0; r < 2; ++r)
    for (int m = 0; m < 2; ++m) {
      const FixErrorStats& st = s[r][m].st;
      std::printf("%-6d %-5s | %+8.4f %8.4f %+8.4f %8.4f | %9.5f %+9.5f %9.5f | %8.4f\n", kNrep[r],
                  m == 0 ? "LLS" : "NLLS", st.mean_e_m.x(), std::sqrt(st.cov_m2(0, 0)),
                  st.mean_e_m.y(), std::sqrt(st.cov_m2(1, 1)), st.cov_m2(0, 0), st.cov_m2(0, 1),
                  st.cov_m2(1, 1), st.mean_error_m);
    }
  std::printf("%-6s %-5s | %8s %8s %8s %8s | %9.3f %+9.3f %9.3f | %8s\n", "thesis", "NLLS", "-",
              "-", "-", "-", kThesisR[0], kThesisR[1], kThesisR[2], "-");
  std::printf("\nthesis Fig. 3.8 (figure only): 'increasing N_rep significantly improves the "
              "accuracy'; R from the NLLS 'with the aforementioned parameters' (N_rep not said)\n");
  const double ratio = s[0][1].st.cov_m2.trace() / s[1][1].st.cov_m2.trace();
  std::printf("check: NLLS trace R, N_rep 1 / N_rep 25 = %.1f (25 for unbiased independent "
              "fixes)\n",
              ratio);

  std::printf("\nWhat would give the thesis's R? NLLS, N_rep 1 and the base scenario except the "
              "change named\n");
  std::printf("%-34s | %9s %9s %9s | %8s %8s %8s\n", "case", "R_xx", "R_xy", "R_yy", "mean|e|",
              "E e_x", "E e_y");
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const FixErrorStats& st = vs[i].st;
    std::printf("%-34s | %9.4f %+9.4f %9.4f | %8.4f %+8.4f %+8.4f\n", kVariants[i].name,
                st.cov_m2(0, 0), st.cov_m2(0, 1), st.cov_m2(1, 1), st.mean_error_m,
                st.mean_e_m.x(), st.mean_e_m.y());
  }
  // R grows as d^2 (the bearing error times the distance): the distance at which the base
  // scenario's per-axis R would reach the thesis's.
  const double base_axis = vs[0].st.cov_m2.trace() / 2;
  const double d_mid = (a.min_distance_m + a.max_distance_m) / 2;
  std::printf("%-34s | %9.3f %+9.3f %9.3f |\n", "thesis R", kThesisR[0], kThesisR[1],
              kThesisR[2]);
  std::printf("\nR ~ d^2: the base per-axis R %.4f m^2 at ~%.3g m reaches the thesis's %.3f m^2 "
              "at d ~ %.1f m\n",
              base_axis, d_mid, (kThesisR[0] + kThesisR[2]) / 2,
              d_mid * std::sqrt((kThesisR[0] + kThesisR[2]) / 2 / base_axis));

  // Histograms of e_x and e_y: 60 bins over [-hi, hi).
  double hi = 0;
  for (const auto& row : s)
    for (const auto& x : row) {
      std::vector<double> v;
      for (double e : x.ex) v.push_back(std::abs(e));
      for (double e : x.ey) v.push_back(std::abs(e));
      std::sort(v.begin(), v.end());
      hi = std::max(hi, quantile(v, 0.995));
    }
  hi = round_up(hi, 0.1);
  constexpr int kBins = 60;
  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  const auto csv = dir / "follow_repeats.csv";
  std::ofstream f = open_output(csv);
  f << "case,n_rep,method," << stats_csv_header() << "\n";
  for (int r = 0; r < 2; ++r)
    for (int m = 0; m < 2; ++m)
      f << "fig3.8," << kNrep[r] << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << stats_csv(s[r][m])
        << '\n';
  for (std::size_t i = 0; i < vs.size(); ++i) {
    FixErrorScenario sc = base_scenario(a);
    kVariants[i].apply(sc);
    f << '"' << kVariants[i].name << "\"," << sc.n_rep << ',' << method_name(sc.fix.method) << ','
      << stats_csv(vs[i]) << '\n';
  }
  close_output(f, csv);
  const auto hcsv = dir / "follow_repeats_hist.csv";
  std::ofstream hf = open_output(hcsv);
  hf << "n_rep,method,axis,bin_lo_m,bin_hi_m,count,density_per_m\n";
  for (int r = 0; r < 2; ++r)
    for (int m = 0; m < 2; ++m)
      for (int ax = 0; ax < 2; ++ax) {
        const std::vector<double>& v = ax == 0 ? s[r][m].ex : s[r][m].ey;
        const Histogram h = histogram(v, -hi, hi, kBins);
        const double w = 2 * hi / kBins;
        for (int i = 0; i < kBins; ++i) {
          const std::int64_t c = h.count[static_cast<std::size_t>(i)];
          hf << kNrep[r] << ',' << (m == 0 ? "LLS" : "NLLS") << ',' << (ax == 0 ? "x" : "y")
             << ',' << g17(-hi + i * w) << ',' << g17(-hi + (i + 1) * w) << ',' << c << ','
             << g17(static_cast<double>(c) / (static_cast<double>(v.size()) * w)) << '\n';
        }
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
