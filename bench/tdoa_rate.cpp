// TDoA fixes per second: the allocation-free FixedTdoa path (fixed_tdoa.hpp) against the general
// solve_tdoa implementation (dynamic matrices) in the same run, reported as a ratio. Target of
// the DTDoA issue: >= 10^6 fixes per second per core, rx records in, fixes out.
//
// Problems: the lab of thesis 2.5.3 (scenarios/lab-2.5.yaml: master M and anchors A1..A5), tag
// uniform in the 12 x 9 m room (z uniform in [0.3, 2.7] m in 3-D; z = 1.2 m known height in 2-D),
// every anchor's time of arrival with sigma 0.1 m of independent Gaussian noise, so the five
// differences d(p, A_k) - d(p, M) are correlated through the master (the DTDoA model), seed 1.
// Paths, each over the same problems:
//   fixed    FixedTdoa<Dim>::load(master, sigma, FixedTdoaObs[5]) + solve(): records in, fix out
//   routed   solve_tdoa(TdoaProblem) as the library routes it (FixedTdoa + a Result: 2 allocations)
//   general  solve_tdoa_general(TdoaProblem): the dynamic-matrix implementation of tdoa.cpp
// Each path is timed in --rounds rounds of at least --min-seconds / rounds, interleaved, and the
// best round is kept (the machine is shared). Also printed: allocations per solve (malloc
// counted), the fixed path's mean iteration count, and the largest distance between the fixed and general estimates.
// Usage: uwb_tdoa_rate [--problems N] [--min-seconds S] [--rounds R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "uwb/solve/fixed_tdoa.hpp"
#include "uwb/solve/tdoa.hpp"

#include "malloc_count.hpp"


namespace {

using uwb::Vec3;
using uwb::solve::FixedTdoa;
using uwb::solve::FixedTdoaObs;
using uwb::solve::Options;
using uwb::solve::TdoaProblem;

constexpr double kSigma_m = 0.1;     // per-anchor time-of-arrival sigma [m]
constexpr double kTagHeight_m = 1.2;  // known height of the 2-D case [m]
constexpr std::uint64_t kSeed = 1;

// scenarios/lab-2.5.yaml: M, A1..A5.
const Vec3 kMaster(0.300, 0.300, 2.600);
const std::vector<Vec3> kAnchors = {{4.135, 4.500, 0.500}, {7.753, 8.700, 2.600}, {9.500, 2.983, 1.000},
                                    {0.300, 7.652, 1.200}, {3.926, 0.300, 0.800}};

struct Set {
  std::vector<std::vector<FixedTdoaObs>> obs;  // the records of one fix
  std::vector<TdoaProblem> problems;           // the same as TdoaProblem
  std::vector<Vec3> truth;
};

Set make_set(int n, bool known_height) {
  std::mt19937_64 rng(kSeed + (known_height ? 1 : 0));
  std::uniform_real_distribution<double> ux(0, 12), uy(0, 9), uz(0.3, 2.7);
  std::normal_distribution<double> n01(0, 1);
  Set s;
  for (int i = 0; i < n; ++i) {
    const Vec3 p(ux(rng), uy(rng), known_height ? kTagHeight_m : uz(rng));
    const double em = kSigma_m * n01(rng);
    TdoaProblem pb;
    pb.anchors.push_back(kMaster);
    pb.anchors.insert(pb.anchors.end(), kAnchors.begin(), kAnchors.end());
    pb.anchor_sigma_m.assign(pb.anchors.size(), kSigma_m);
    std::vector<FixedTdoaObs> obs;
    for (std::size_t k = 0; k < kAnchors.size(); ++k) {
      const double d = (p - kAnchors[k]).norm() + kSigma_m * n01(rng) - (p - kMaster).norm() - em;
      obs.push_back({kAnchors[k], d, kSigma_m});
      pb.pairs.push_back({0, static_cast<int>(k) + 1, d});
    }
    s.obs.push_back(std::move(obs));
    s.problems.push_back(std::move(pb));
    s.truth.push_back(p);
  }
  return s;
}

struct Timing {
  double best_rate = 0;
  double allocs_per_solve = 0;
};

template <class F>
double time_pass(const Set& s, double min_s, F&& solve_all, double& checksum) {
  std::size_t passes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double el = 0;
  do {
    checksum += solve_all();
    ++passes;
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (el < min_s);
  return static_cast<double>(s.obs.size() * passes) / el;
}

template <int Dim>
void run(const char* label, const Set& s, const Options& o, double min_seconds, int rounds) {
  FixedTdoa<Dim> fixed;
  std::vector<Vec3> pf(s.obs.size()), pg(s.obs.size());
  std::vector<uwb::SolveStatus> sf(s.obs.size()), sg(s.obs.size());
  long iters = 0;
  const auto fixed_all = [&] {
    double c = 0;
    for (std::size_t k = 0; k < s.obs.size(); ++k) {
      fixed.load(kMaster, kSigma_m, s.obs[k], o);
      const auto sol = fixed.solve();
      pf[k] = fixed.to_world(sol.p);
      sf[k] = sol.status;
      c += sol.p(0);
      iters += sol.iterations;
    }
    return c;
  };
  const auto routed_all = [&] {
    double c = 0;
    for (const auto& pb : s.problems) c += uwb::solve::solve_tdoa(pb, o).p_world.x();
    return c;
  };
  const auto general_all = [&] {
    double c = 0;
    for (std::size_t k = 0; k < s.problems.size(); ++k) {
      const auto r = uwb::solve::solve_tdoa_general(s.problems[k], o);
      pg[k] = r.p_world;
      sg[k] = r.status;
      c += r.p_world.x();
    }
    return c;
  };
  // Allocations per solve, one pass each.
  const auto allocs = [&](auto& f) {
    const long b = uwb_bench::malloc_count();
    f();
    return static_cast<double>(uwb_bench::malloc_count() - b) / static_cast<double>(s.obs.size());
  };
  Timing tf, tr, tg;
  tf.allocs_per_solve = allocs(fixed_all);
  const double mean_iters = static_cast<double>(iters) / static_cast<double>(s.obs.size());
  tr.allocs_per_solve = allocs(routed_all);
  tg.allocs_per_solve = allocs(general_all);
  double checksum = 0;
  const double slice = min_seconds / rounds / 3;
  for (int r = 0; r < rounds; ++r) {
    tf.best_rate = std::max(tf.best_rate, time_pass(s, slice, fixed_all, checksum));
    tr.best_rate = std::max(tr.best_rate, time_pass(s, slice, routed_all, checksum));
    tg.best_rate = std::max(tg.best_rate, time_pass(s, slice, general_all, checksum));
  }
  double max_diff = 0, rmse = 0;
  int status_diff = 0, ok = 0;
  for (std::size_t k = 0; k < pf.size(); ++k) {
    max_diff = std::max(max_diff, (pf[k] - pg[k]).norm());
    status_diff += sf[k] != sg[k];
    ok += sf[k] == uwb::SolveStatus::kOk;
    rmse += (pf[k] - s.truth[k]).squaredNorm();
  }
  rmse = std::sqrt(rmse / static_cast<double>(pf.size()));
  std::printf("%s: %zu problems, master + 5 anchors, sigma %.2f m\n", label, s.obs.size(), kSigma_m);
  std::printf("  fixed   FixedTdoa<%d>      %10.0f fixes/s (%6.3f us/fix)  %.1f allocs/fix, %.2f iterations/fix\n",
              Dim, tf.best_rate, 1e6 / tf.best_rate, tf.allocs_per_solve, mean_iters);
  std::printf("  routed  solve_tdoa        %10.0f fixes/s (%6.3f us/fix)  %.1f allocs/fix\n", tr.best_rate,
              1e6 / tr.best_rate, tr.allocs_per_solve);
  std::printf("  general solve_tdoa_general %9.0f fixes/s (%6.3f us/fix)  %.1f allocs/fix\n", tg.best_rate,
              1e6 / tg.best_rate, tg.allocs_per_solve);
  std::printf("  ratio fixed / general %.1fx, routed / general %.1fx; fixed vs general: max |dp| %.2e m, "
              "%d status differences, %d/%zu ok, RMSE to truth %.3f m  [checksum %.3g]\n",
              tf.best_rate / tg.best_rate, tr.best_rate / tg.best_rate, max_diff, status_diff, ok, pf.size(), rmse,
              checksum);
}

}  // namespace

int main(int argc, char** argv) {
  int n = 4096, rounds = 3;
  double min_seconds = 3.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::printf("usage: uwb_tdoa_rate [--problems N] [--min-seconds S] [--rounds R]\n");
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "uwb_tdoa_rate: %s needs a value\n", a.c_str());
      return 2;
    }
    if (a == "--problems") n = std::atoi(argv[++i]);
    else if (a == "--min-seconds") min_seconds = std::atof(argv[++i]);
    else if (a == "--rounds") rounds = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "uwb_tdoa_rate: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (n < 1 || rounds < 1 || !(min_seconds > 0)) {
    std::fprintf(stderr, "uwb_tdoa_rate: --problems, --rounds >= 1 and --min-seconds > 0\n");
    return 2;
  }
  Options o3;
  run<3>("3-D", make_set(n, false), o3, min_seconds, rounds);
  Options o2;
  o2.dim = 2;
  o2.known_height_m = kTagHeight_m;
  run<2>("2-D, known height 1.2 m", make_set(n, true), o2, min_seconds, rounds);
  return 0;
}
