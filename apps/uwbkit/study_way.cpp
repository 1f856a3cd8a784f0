// `uwbkit study way-montecarlo`: thesis 2.2.3's Monte Carlo (Table 2.2) of the WAY pipeline
// (uwb::relative::Way, include/uwb/relative/way.hpp). Per trial: 4 static nodes p_1..p_4 drawn
// uniformly on a 15 x 15 m square (225 m^2, the thesis's area) and the moving node 0 at three
// epochs k, k+1, k+2 (two steps and one turn, Corollary 2); every pair's range is
// rho_ij + eta_ij with eta_ij ~ N(0, sigma_rho^2) (2.12), one draw per pair and epoch; the three
// distance matrices go through Way with node 0's turn sign known (the thesis's minimal
// information); the map of epoch k+2 is compared with the truth. Prints ours beside Table 2.2
// and writes the table (CSV) and a plot of sigma_s, sigma_u against sigma_rho (PNG, gnuplot).
//
// Reading of Table 2.2 (the thesis does not define s and u): the two components of a static
// node's position error, per axis of node 0's frame (s: along node 0's first step, x; u: to
// its left, y), mean mu and standard deviation sigma over the 1000 configurations. The thesis
// does not say how the estimate is compared with the truth; its figures (sigma ~ 0.75-0.9
// sigma_rho per axis) match the map's shape error, so the columns s, u are taken after a
// rigid alignment of the estimated static nodes onto the true ones (rotation + translation,
// no reflection: the flip is Way's to get right), for evaluation only. The error in node 0's
// frame as estimated (its x-axis from one noisy 1.5 m step) is printed beside it.
//
// Assumed (the thesis gives none of it): node 0 starts uniformly in the square, heading
// uniform, two steps of 1.5 m with a turn of 30-90 degrees of random sign, both later
// positions inside the square (redrawn otherwise); the same 1000 configurations for every
// sigma_rho (the noise draws differ), so the columns differ only by the noise.
//
// Trials are split in chunks over --threads threads; every trial draws from (seed, trial) for
// its layout and (seed, sigma index, trial) for its noise, and the statistics are summed in
// trial order, so the output is bit-identical for any thread count.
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
#include "uwb/relative/procrustes.hpp"
#include "uwb/relative/way.hpp"
#include "uwb/sim/rng.hpp"

namespace uwbkit {
namespace {

namespace rel = uwb::relative;
using uwb::Vec2;

constexpr int kStatic = 4;               // p_1..p_4 of Table 2.2
constexpr int kNodes = kStatic + 1;      // with the moving node 0
constexpr int kSigmas = 5;
constexpr double kSigma_mm[kSigmas] = {0, 100, 200, 300, 400};
constexpr double kArea_m = 15;           // 15 x 15 m = 225 m^2 (thesis 2.2.3)
constexpr double kStep_m = 1.5;          // node 0's steps (assumed)
constexpr double kTurnMin_rad = 30 * std::numbers::pi / 180;  // |turn| (assumed)
constexpr double kTurnMax_rad = 90 * std::numbers::pi / 180;

// Thesis Table 2.2 [mm]: [stat][sigma][node]; stat 0..3 = mu_s, mu_u, sigma_s, sigma_u. The
// sigma_rho = 0 column reads "< 10^-3" everywhere (kept as 0, printed as "<1e-3").
constexpr double kThesis[4][kSigmas][kStatic] = {
    {{0, 0, 0, 0}, {-2, -2, -3, -1}, {4, -1, -1, -3}, {-3, -18, -8, -3}, {11, 14, 23, 7}},
    {{0, 0, 0, 0}, {-2, -5, -3, -1}, {1, -6, 1, 8}, {5, -11, 3, -15}, {-17, -23, -13, -26}},
    {{0, 0, 0, 0}, {78, 72, 75, 75}, {150, 157, 150, 150}, {229, 228, 236, 222},
     {313, 291, 289, 294}},
    {{0, 0, 0, 0}, {88, 83, 89, 87}, {192, 191, 189, 189}, {257, 280, 268, 285},
     {359, 370, 381, 376}}};
const char* const kStatName[4] = {"mu_s", "mu_u", "sigma_s", "sigma_u"};

struct WayArgs {
  std::int64_t trials = 1000;
  std::uint64_t seed = 1;
  int threads = 1;
  bool quiet = false;
  std::string out = "way-montecarlo";
};

// One configuration: nodes 1..4 static, node 0 at epochs k, k+1, k+2.
struct Layout {
  Vec2 p_static[kStatic];
  Vec2 p0[3];
  double turn_rad = 0;
};

Layout draw_layout(std::uint64_t seed, std::int64_t trial) {
  uwb::sim::Rng rng(uwb::sim::mix_seed(uwb::sim::mix_seed(seed, uwb::sim::stream_id("layout")),
                                       static_cast<std::uint64_t>(trial)));
  Layout l;
  for (Vec2& p : l.p_static) p = Vec2(rng.uniform(0, kArea_m), rng.uniform(0, kArea_m));
  const auto inside = [](const Vec2& p) {
    return p.x() >= 0 && p.x() <= kArea_m && p.y() >= 0 && p.y() <= kArea_m;
  };
  for (;;) {
    l.p0[0] = Vec2(rng.uniform(0, kArea_m), rng.uniform(0, kArea_m));
    const double h = rng.uniform(0, 2 * std::numbers::pi);
    const double mag = rng.uniform(kTurnMin_rad, kTurnMax_rad);
    l.turn_rad = rng.uniform() < 0.5 ? -mag : mag;
    l.p0[1] = l.p0[0] + kStep_m * Vec2(std::cos(h), std::sin(h));
    l.p0[2] = l.p0[1] + kStep_m * Vec2(std::cos(h + l.turn_rad), std::sin(h + l.turn_rad));
    if (inside(l.p0[1]) && inside(l.p0[2])) return l;
  }
}

// What one trial gives. Errors are estimate - truth [m], in node 0's frame axes.
struct Trial {
  uwb::SolveStatus status = uwb::SolveStatus::kInvalidInput;
  bool wrong_flip = false;
  bool no_map = false;            // degenerate: no map at all (nodes near collinear)
  double e[kStatic][2] = {};      // static nodes, after the evaluation alignment
  double frame_e2[kStatic] = {};  // squared 2-D error in node 0's frame as estimated [m^2]
  double path_e2[2] = {};         // node 0 at k+1, k+2, squared 2-D error, aligned [m^2]
  bool usable() const {
    return (status == uwb::SolveStatus::kOk || status == uwb::SolveStatus::kMaxIterations) &&
           !wrong_flip;
  }
};

Trial run_trial(std::uint64_t seed, int sigma_index, std::int64_t trial) {
  const Layout l = draw_layout(seed, trial);
  const double sigma_m = kSigma_mm[sigma_index] / 1000;
  uwb::sim::Rng rng(uwb::sim::mix_seed(
      uwb::sim::mix_seed(seed, static_cast<std::uint64_t>(sigma_index) + 1),
      static_cast<std::uint64_t>(trial)));
  rel::Way way(kNodes);
  rel::WayEpoch out;
  for (int k = 0; k < 3; ++k) {
    rel::Points<2> p(2, kNodes);
    p.col(0) = l.p0[k];
    for (int i = 0; i < kStatic; ++i) p.col(i + 1) = l.p_static[i];
    rel::WayInput in;
    in.range_m = uwb::MatX::Zero(kNodes, kNodes);
    for (int i = 0; i < kNodes; ++i)
      for (int j = i + 1; j < kNodes; ++j) {
        const double r = (p.col(i) - p.col(j)).norm() + sigma_m * rng.normal();  // (2.12)
        in.range_m(i, j) = in.range_m(j, i) = r;
      }
    // Node 0's turn between its steps k -> k+1 and k+1 -> k+2, known on board (its sign only).
    if (k == 2) in.turn = l.turn_rad > 0 ? rel::Turn::kCounterClockwise : rel::Turn::kClockwise;
    out = way.push(in);
  }
  Trial t;
  t.status = out.status;
  t.no_map = std::none_of(out.located.begin(), out.located.end(), [](bool b) { return b; });
  if (out.status != uwb::SolveStatus::kOk && out.status != uwb::SolveStatus::kMaxIterations)
    return t;
  // The truth in node 0's frame as Way defines it: origin at node 0 at epoch k, x-axis along
  // its first step, y-axis to the left.
  const Vec2 x_axis = (l.p0[1] - l.p0[0]).normalized();
  uwb::Mat2 frame_R_site;
  frame_R_site << x_axis.x(), x_axis.y(), -x_axis.y(), x_axis.x();
  rel::Points<2> truth(2, kStatic), est(2, kStatic);
  for (int i = 0; i < kStatic; ++i) {
    truth.col(i) = frame_R_site * (l.p_static[i] - l.p0[0]);
    est.col(i) = out.p_node0.col(i + 1);
    t.frame_e2[i] = (est.col(i) - truth.col(i)).squaredNorm();
  }
  // The flip: a reflection fitting better than any rotation means Way chose the mirror map.
  rel::ProcrustesOptions with_reflection;
  with_reflection.allow_reflection = true;
  const auto any = rel::align_procrustes<2>(est, truth, uwb::VecX(), with_reflection);
  t.wrong_flip = any.status == uwb::SolveStatus::kOk && any.dst_T_src.reflection();
  // Evaluation alignment (proper rotation + translation, static nodes only).
  const auto al = rel::align_procrustes<2>(est, truth);
  const rel::RigidTransform<2> T =
      al.status == uwb::SolveStatus::kOk ? al.dst_T_src : rel::RigidTransform<2>{};
  for (int i = 0; i < kStatic; ++i) {
    const Vec2 e = T.apply(rel::VecD<2>(est.col(i))) - truth.col(i);
    t.e[i][0] = e.x();
    t.e[i][1] = e.y();
  }
  // Node 0's path at k+1, k+2 (the last two path points: one per epoch, all located).
  const std::size_t n = out.path.size();
  for (int q = 0; q < 2 && n >= 3; ++q) {
    const Vec2 truth0 = frame_R_site * (l.p0[q + 1] - l.p0[0]);
    t.path_e2[q] = (T.apply(rel::VecD<2>(out.path[n - 2 + q])) - truth0).squaredNorm();
  }
  return t;
}

// Statistics of one sigma_rho, summed in trial order.
struct Stats {
  std::int64_t trials = 0, usable = 0, degenerate = 0, no_turn = 0, too_few = 0, other = 0;
  std::int64_t wrong_flip = 0;
  double mu[kStatic][2] = {}, sd[kStatic][2] = {}, max_abs = 0;
  double frame_rms[kStatic] = {}, path_rms[2] = {};
};

Stats summarize(const std::vector<Trial>& v) {
  Stats s;
  s.trials = static_cast<std::int64_t>(v.size());
  double sum[kStatic][2] = {}, sum2[kStatic][2] = {}, fsum[kStatic] = {}, psum[2] = {};
  for (const Trial& t : v) {
    if (t.status == uwb::SolveStatus::kDegenerateGeometry) {
      ++(t.no_map ? s.degenerate : s.no_turn);
      continue;
    }
    if (t.status == uwb::SolveStatus::kTooFewMeasurements) {
      ++s.too_few;
      continue;
    }
    if (t.status != uwb::SolveStatus::kOk && t.status != uwb::SolveStatus::kMaxIterations) {
      ++s.other;
      continue;
    }
    if (t.wrong_flip) {
      ++s.wrong_flip;
      continue;
    }
    ++s.usable;
    for (int i = 0; i < kStatic; ++i) {
      for (int a = 0; a < 2; ++a) {
        sum[i][a] += t.e[i][a];
        sum2[i][a] += t.e[i][a] * t.e[i][a];
        s.max_abs = std::max(s.max_abs, std::abs(t.e[i][a]));
      }
      fsum[i] += t.frame_e2[i];
    }
    for (int q = 0; q < 2; ++q) psum[q] += t.path_e2[q];
  }
  if (s.usable == 0) return s;
  const double n = static_cast<double>(s.usable);
  for (int i = 0; i < kStatic; ++i) {
    for (int a = 0; a < 2; ++a) {
      s.mu[i][a] = sum[i][a] / n;
      const double var = s.usable > 1 ? (sum2[i][a] - n * s.mu[i][a] * s.mu[i][a]) / (n - 1) : 0;
      s.sd[i][a] = std::sqrt(std::max(0.0, var));
    }
    s.frame_rms[i] = std::sqrt(fsum[i] / n);
  }
  for (int q = 0; q < 2; ++q) s.path_rms[q] = std::sqrt(psum[q] / n);
  return s;
}

std::vector<Trial> run_sigma(const WayArgs& a, int k, Progress& progress, std::size_t& done) {
  const std::int64_t n = a.trials;
  const std::size_t before = done;
  std::vector<Trial> out = parallel_chunks<Trial>(
      n, a.threads, 32,
      [&](std::int64_t first, std::int64_t count) {
        std::vector<Trial> part;
        part.reserve(static_cast<std::size_t>(count));
        for (std::int64_t i = first; i < first + count; ++i) part.push_back(run_trial(a.seed, k, i));
        return part;
      },
      [&](std::int64_t d) {
        if (!a.quiet) progress.update(before + static_cast<std::size_t>(d));
      });
  done += static_cast<std::size_t>(n);
  return out;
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
  std::printf("way-montecarlo: seed %llu, %lld configurations per sigma_rho, %d thread%s\n",
              static_cast<unsigned long long>(a.seed), static_cast<long long>(a.trials),
              a.threads, a.threads == 1 ? "" : "s");
  std::printf("scenario: %d static nodes uniform on %g x %g m (225 m^2), node 0 moving k -> k+1 "
              "-> k+2 by two %g m steps with a %g-%g deg turn (sign known), ranges rho + "
              "N(0, sigma_rho^2) (2.12), classical MDS (2.7) + Procrustes (2.11) + Corollary 2 "
              "(uwb::relative::Way)\n",
              kStatic, kArea_m, kArea_m, kStep_m, kTurnMin_rad * 180 / std::numbers::pi,
              kTurnMax_rad * 180 / std::numbers::pi);
  Progress progress("way-montecarlo", static_cast<std::size_t>(kSigmas * a.trials));
  std::size_t done = 0;
  Stats st[kSigmas];
  for (int k = 0; k < kSigmas; ++k) st[k] = summarize(run_sigma(a, k, progress, done));
  if (!a.quiet) progress.finish();

  std::printf("\nTable 2.2 layout: error of p_1..p_4 at epoch k+2 [mm], ours (thesis); s = x "
              "along node 0's first step, u = y to its left; after a rigid evaluation "
              "alignment\n");
  for (int k = 0; k < kSigmas; ++k) {
    const Stats& s = st[k];
    std::printf("\nsigma_rho = %g mm: %lld configurations, %lld usable, %lld degenerate "
                "(nodes near collinear), %lld turn not observable in the map, %lld too few, "
                "%lld wrong flip\n",
                kSigma_mm[k], static_cast<long long>(s.trials), static_cast<long long>(s.usable),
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
        const double ours = stat < 2 ? s.mu[i][axis] : s.sd[i][axis];
        std::printf(" %18s", cell(mm(ours), kThesis[stat][k][i], k == 0).c_str());
      }
      std::printf("\n");
    }
    std::printf("%-9s", "frame");
    for (int i = 0; i < kStatic; ++i) std::printf(" %18.1f", mm(s.frame_rms[i]));
    std::printf("   (2-D RMS in node 0's frame as estimated, no alignment)\n");
    std::printf("node 0 path, 2-D RMS after the alignment: k+1 %.1f mm, k+2 %.1f mm\n",
                mm(s.path_rms[0]), mm(s.path_rms[1]));
  }

  // The linearity the thesis reports: sigma per axis / sigma_rho, averaged over p_1..p_4.
  std::printf("\nsigma / sigma_rho (mean over p_1..p_4): ");
  bool linear = true;
  double first_ratio = 0;
  for (int k = 1; k < kSigmas; ++k) {
    double ours = 0, thesis = 0;
    for (int i = 0; i < kStatic; ++i)
      for (int a2 = 0; a2 < 2; ++a2) {
        ours += st[k].sd[i][a2] / (kSigma_mm[k] / 1000) / (2 * kStatic);
        thesis += kThesis[2 + a2][k][i] / kSigma_mm[k] / (2 * kStatic);
      }
    if (k == 1) first_ratio = ours;
    linear = linear && std::abs(ours - first_ratio) < 0.25 * first_ratio;
    std::printf("%g mm: %.3f (thesis %.3f)%s", kSigma_mm[k], ours, thesis,
                k + 1 < kSigmas ? ", " : "\n");
  }
  std::printf("check: sigma_rho = 0 exact (max |e| %.2g m < 1e-6): %s; error linear in "
              "sigma_rho (ratio within 25 %%): %s\n",
              st[0].max_abs, st[0].max_abs < 1e-6 && st[0].usable > 0 ? "PASS" : "FAIL",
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
      const Stats& s = st[k];
      f << kSigma_mm[k] << ",p_" << i + 1 << ',' << s.trials << ',' << s.usable << ','
        << s.degenerate << ',' << s.no_turn << ',' << s.too_few << ',' << s.wrong_flip << ','
        << g17(mm(s.mu[i][0])) << ',' << g17(mm(s.mu[i][1])) << ',' << g17(mm(s.sd[i][0])) << ','
        << g17(mm(s.sd[i][1])) << ',' << g17(mm(s.frame_rms[i]));
      for (int stat = 0; stat < 4; ++stat) f << ',' << kThesis[stat][k][i];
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
      v[0] += mm(st[k].sd[i][0]) / kStatic;
      v[1] += mm(st[k].sd[i][1]) / kStatic;
      v[2] += kThesis[2][k][i] / kStatic;
      v[3] += kThesis[3][k][i] / kStatic;
      v[4] += mm(st[k].frame_rms[i]) / kStatic;
    }
    m << kSigma_mm[k];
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
