// Fixed-capacity multilateration: equals the span-based API (which dispatches to it), allocates
// nothing per solve (global operator new counted), the heap-storage instantiation used above
// kFixedCapacity gives the same answers. (Its speed: BM_FixedGaussNewton, bench/solve_bench.cpp.)
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "seed.hpp"
#include "uwb/core/random.hpp"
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
// The nothrow forms too (std::stable_sort's temporary buffer takes one and gives it back
// through the sized delete above): every new of the binary must pair with this free.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_news.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  g_news.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace uwb::solve {
namespace {

const std::vector<Vec3> kSix = {{0, 0, 0.2}, {8, 0, 2.8}, {8, 6, 0.3},
                                {0, 6, 2.6}, {4, -1, 1.5}, {4, 7, 2.9}};

std::vector<RangeObs> noisy(const std::vector<Vec3>& a, const Vec3& p, uwb::Rng& rng,
                            double sigma = 0.1) {
  std::vector<RangeObs> obs;
  for (const Vec3& x : a) obs.push_back({x, (p - x).norm() + sigma * rng.normal(), sigma});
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
  uwb::test::print_seed(seed);
  RecordProperty("seed", std::to_string(seed));
  uwb::Rng rng(seed);
  for (int t = 0; t < 100; ++t) {
    Vec3 truth = rng.uniform_vector<3>(-2, 10);
    truth.z() /= 3;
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
  uwb::Rng rng(5);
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

}  // namespace
}  // namespace uwb::solve
