// Google Benchmark kernels of uwb::solve: LLS, WLS, GN (span API and fixed-size), LM, robust and
// TDoA in 2-D and 3-D with 4, 6 and 8 anchors. Problems are drawn once per benchmark (seed 7) and cycled, so the
// timings include the variety of real geometry. Run: make bench, or build/bench/uwb_bench.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "uwb/solve/fixed_multilateration.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"
#include "uwb/solve/tdoa.hpp"

namespace {

using uwb::Vec3;
using uwb::solve::RangeObs;

constexpr int kProblems = 256;

struct Problems {
  std::vector<std::vector<RangeObs>> ranges;
  std::vector<uwb::solve::TdoaProblem> tdoa;
};

// Anchors on a 20 m x 20 m hall at two heights, tag anywhere inside at 0-2 m, sigma 0.1 m.
Problems make(int n_anchors, int dim) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.1);
  Problems p;
  for (int k = 0; k < kProblems; ++k) {
    std::vector<Vec3> anchors;
    for (int i = 0; i < n_anchors; ++i) {
      const double ang = 2 * M_PI * i / n_anchors + 0.2 * u(rng);
      anchors.emplace_back(10 + 10 * std::cos(ang), 10 + 10 * std::sin(ang), dim == 3 ? (i % 2 ? 3.0 : 0.3) : 0.0);
    }
    const Vec3 tag(4 + 12 * u(rng), 4 + 12 * u(rng), dim == 3 ? 2 * u(rng) : 0.0);
    std::vector<RangeObs> obs;
    uwb::solve::TdoaProblem tp;
    tp.anchors = anchors;
    tp.anchor_sigma_m.assign(anchors.size(), 0.1);
    std::vector<double> toa;
    for (const auto& a : anchors) {
      obs.push_back({a, (tag - a).norm() + noise(rng), 0.1});
      toa.push_back((tag - a).norm() + noise(rng));
    }
    for (int i = 1; i < n_anchors; ++i) tp.pairs.push_back({0, i, toa[static_cast<std::size_t>(i)] - toa[0]});
    p.ranges.push_back(std::move(obs));
    p.tdoa.push_back(std::move(tp));
  }
  return p;
}

template <class F>
void run(benchmark::State& state, F&& solve) {
  const int n = static_cast<int>(state.range(0)), dim = static_cast<int>(state.range(1));
  const Problems p = make(n, dim);
  uwb::solve::Options o;
  o.dim = dim;
  std::size_t k = 0;
  for (auto _ : state) {
    auto r = solve(p, k++ % kProblems, o);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_Linear(benchmark::State& s) {
  run(s, [](const Problems& p, std::size_t k, const auto& o) { return uwb::solve::solve_linear(p.ranges[k], o).p_world; });
}
void BM_Wls(benchmark::State& s) {
  run(s, [](const Problems& p, std::size_t k, const auto& o) { return uwb::solve::solve_wls(p.ranges[k], o).p_world; });
}
void BM_GaussNewton(benchmark::State& s) {
  run(s, [](const Problems& p, std::size_t k, const auto& o) { return uwb::solve::solve_gauss_newton(p.ranges[k], o).p_world; });
}
void BM_LevenbergMarquardt(benchmark::State& s) {
  run(s, [](const Problems& p, std::size_t k, const auto& o) {
    return uwb::solve::solve_levenberg_marquardt(p.ranges[k], o).p_world;
  });
}
void BM_Robust(benchmark::State& s) {
  run(s, [](const Problems& p, std::size_t k, const auto& o) { return uwb::solve::solve_robust(p.ranges[k], o).p_world; });
}
void BM_Tdoa(benchmark::State& s) {
  run(s, [](const Problems& p, std::size_t k, const auto& o) { return uwb::solve::solve_tdoa(p.tdoa[k], o).p_world; });
}
void BM_TdoaLinear(benchmark::State& s) {
  run(s, [](const Problems& p, std::size_t k, const auto& o) { return uwb::solve::solve_tdoa_linear(p.tdoa[k], o).p_world; });
}

// The fixed-size path (FixedMultilateration<Dim>): load (with its linear start) and Gauss-Newton,
// on the same problems as BM_GaussNewton's span API. (Was the unit test
// FixedMultilateration.TimingPrinted, which only timed.)
template <int Dim>
void fixed_gn(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Problems p = make(n, Dim);
  uwb::solve::Options o;
  o.dim = Dim;
  uwb::solve::FixedMultilateration<Dim> solver;
  std::size_t k = 0;
  for (auto _ : state) {
    solver.load(p.ranges[k++ % kProblems], o);
    auto r = solver.gauss_newton();
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
void BM_FixedGaussNewton(benchmark::State& s) {
  if (s.range(1) == 2) {
    fixed_gn<2>(s);
  } else {
    fixed_gn<3>(s);
  }
}

void Args(benchmark::internal::Benchmark* b) {
  for (int dim : {2, 3})
    for (int n : {4, 6, 8}) b->Args({n, dim});
  b->ArgNames({"anchors", "dim"});
}

BENCHMARK(BM_Linear)->Apply(Args);
BENCHMARK(BM_Wls)->Apply(Args);
BENCHMARK(BM_GaussNewton)->Apply(Args);
BENCHMARK(BM_FixedGaussNewton)->Apply(Args);
BENCHMARK(BM_LevenbergMarquardt)->Apply(Args);
BENCHMARK(BM_Robust)->Apply(Args);
BENCHMARK(BM_TdoaLinear)->Apply(Args);
BENCHMARK(BM_Tdoa)->Apply(Args);

}  // namespace
