// Fixed-capacity multilateration: equals the span-based API (which dispatches to it), allocates
// nothing per solve (global operator new counted), the heap-storage instantiation used above
// kFixedCapacity gives the same answers, and a rough per-solve time is printed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "uwb/solve/fixed_multilateration.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"

// Replacement global allocation functions that count calls (whole test binary).
namespace {
std::atomic<long> g_news{0};
}  // namespace
void* operator new(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace uwb::solve {
namespace {

const std::vector<Vec3> kSix = {{0, 0, 0.2}, {8, 0, 2.8}, {8, 6, 0.3},
                                {0, 6, 2.6}, {4, -1, 1.5}, {4, 7, 2.9}};

std::vector<RangeObs> noisy(const std::vector<Vec3>& a, const Vec3& p, std::mt19937_64& rng,
                            double sigma = 0.1) {
  std::normal_distribution<double> n01(0, 1);
  std::vector<RangeObs> obs;
  for (const Vec3& x : a) obs.push_back({x, (p - x).norm() + sigma * n01(rng), sigma});
  return obs;
}

TEST(FixedMultilateration, NoiseFreeExact3DAnd2D) {
  const Vec3 truth(2.5, 3.5, 1.2);
  std::vector<RangeObs> obs;
  for (const Vec3& a : kSix) obs.push_back({a, (truth - a).norm(), 0.1});
  FixedMultilateration<3> s;
  ASSERT_EQ(s.load(obs, {}), SolveStatus::kOk);
  for (const auto& sol : {s.linear(), s.wls(), s.gauss_newton(), s.levenberg_marquardt()}) {
    ASSERT_EQ(sol.status, SolveStatus::kOk);
    EXPECT_LT((sol.p - truth).norm(), 1e-9);
  }
  Options o;
  o.dim = 2;
  o.known_height_m = 1.2;
  FixedMultilateration<2, 8> s2;
  ASSERT_EQ(s2.load(obs, o), SolveStatus::kOk);
  const auto g = s2.gauss_newton();
  ASSERT_EQ(g.status, SolveStatus::kOk);
  EXPECT_LT((s2.to_world(g.p) - truth).norm(), 1e-9);
  // Capacity exceeded is reported, not overrun.
  FixedMultilateration<3, 4> tiny;
  EXPECT_EQ(tiny.load(obs, {}), SolveStatus::kInvalidInput);
}

TEST(FixedMultilateration, EqualsDynamicPathAndHeapInstantiation) {
  const std::uint64_t seed = 31337;
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  RecordProperty("seed", std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-2, 10);
  for (int t = 0; t < 100; ++t) {
    const Vec3 truth(u(rng), u(rng), u(rng) / 3);
    const auto obs = noisy(kSix, truth, rng);
    FixedMultilateration<3> s;
    FixedMultilateration<3, Eigen::Dynamic> h;
    ASSERT_EQ(s.load(obs, {}), SolveStatus::kOk);
    ASSERT_EQ(h.load(obs, {}), SolveStatus::kOk);
    const Result rg = solve_gauss_newton(obs, {});
    const Result rl = solve_linear(obs, {});
    const Result rw = solve_wls(obs, {});
    const Result rm = solve_levenberg_marquardt(obs, {});
    const auto fg = s.gauss_newton(), hg = h.gauss_newton();
    EXPECT_EQ(rg.p_world, s.to_world(fg.p));
    EXPECT_EQ(rg.cov, fg.cov);
    EXPECT_EQ(rg.iterations, fg.iterations);
    EXPECT_EQ(fg.p, hg.p);
    EXPECT_EQ(rl.p_world, s.to_world(s.linear().p));
    EXPECT_EQ(rw.p_world, s.to_world(s.wls().p));
    EXPECT_EQ(rm.p_world, s.to_world(s.levenberg_marquardt().p));
  }
  // More than kFixedCapacity measurements takes the heap path through the same code.
  std::vector<Vec3> many;
  for (int i = 0; i < 40; ++i)
    many.push_back(Vec3(10 * std::cos(i * 0.7), 10 * std::sin(i * 0.7), (i % 5) * 0.8));
  const Vec3 truth(1, 2, 1.5);
  std::vector<RangeObs> obs;
  for (const Vec3& a : many) obs.push_back({a, (truth - a).norm(), 0.1});
  for (const Result& r : {solve_linear(obs, {}), solve_wls(obs, {}), solve_gauss_newton(obs, {}),
                          solve_levenberg_marquardt(obs, {}), solve_robust(obs, {})}) {
    ASSERT_EQ(r.status, SolveStatus::kOk);
    EXPECT_LT((r.p_world - truth).norm(), 1e-9);
    EXPECT_EQ(r.residuals_m.size(), 40);
  }
}

TEST(FixedMultilateration, ZeroAllocationsPerSolve) {
  std::mt19937_64 rng(5);
  const auto obs = noisy(kSix, Vec3(3, 2, 1), rng);
  Options o;
  FixedMultilateration<3> s;
  FixedMultilateration<2> s2;
  Options o2;
  o2.dim = 2;
  o2.known_height_m = 1.0;
  const Vec3 start(1, 1, 1);
  double sink = 0;
  const long before = g_news.load();
  for (int k = 0; k < 100; ++k) {
    s.load(obs, o);
    sink += s.linear().p.sum() + s.wls().p.sum() + s.gauss_newton().p.sum() +
            s.levenberg_marquardt(&start).p.sum();
    s2.load(obs, o2);
    sink += s2.gauss_newton().p.sum();
  }
  const long during = g_news.load() - before;
  EXPECT_EQ(during, 0) << "allocations in 100 x 5 fixed solves";
  EXPECT_TRUE(std::isfinite(sink));
  // The span API allocates only the Result's two vectors.
  const long b2 = g_news.load();
  const Result r = solve_gauss_newton(obs, o);
  EXPECT_LE(g_news.load() - b2, 2);
  EXPECT_EQ(r.status, SolveStatus::kOk);
}

TEST(FixedMultilateration, TimingPrinted) {
  // Not a benchmark (bench/ has those); prints a rough figure so regressions are visible.
  std::mt19937_64 rng(11);
  std::vector<std::vector<RangeObs>> sets;
  for (int i = 0; i < 256; ++i) sets.push_back(noisy(kSix, Vec3(3, 2, 1), rng));
  FixedMultilateration<3> s;
  const int reps = 20000;
  double sink = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < reps; ++k) {
    s.load(sets[static_cast<std::size_t>(k & 255)], {});
    sink += s.gauss_newton().p.x();
  }
  const auto t1 = std::chrono::steady_clock::now();
  for (int k = 0; k < reps; ++k)
    sink += solve_gauss_newton(sets[static_cast<std::size_t>(k & 255)], {}).p_world.x();
  const auto t2 = std::chrono::steady_clock::now();
  const double us_fixed = std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
  const double us_span = std::chrono::duration<double, std::micro>(t2 - t1).count() / reps;
  std::printf("[ timing   ] 3-D GN, 6 anchors, incl. load + linear init: fixed %.3f us, "
              "span API %.3f us per solve\n", us_fixed, us_span);
  RecordProperty("us_per_gn_solve_fixed", std::to_string(us_fixed));
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace uwb::solve
