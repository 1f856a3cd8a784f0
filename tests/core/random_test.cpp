// uwb::Rng (core/random.hpp), the generator every test and Monte Carlo draws from: the engine is
// the standard's mt19937_64 (its 10000th output is fixed by the C++ standard), and uniforms,
// normals, integers and shuffles are written out in the library, so a printed seed gives the
// same numbers with any standard library. The reference values below were measured once with
// this code (GCC 12, libstdc++); the uniforms and integers are exact functions of the engine's
// output, the normals go through log, sin and cos and may differ in the last ulp between libms.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "seed.hpp"
#include "uwb/core/random.hpp"

namespace uwb {
namespace {

TEST(Rng, EngineIsTheStandardsMt19937_64) {
  Rng r(5489u);  // the standard's default seed; [rand.predef]: the 10000th draw is fixed
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = r.engine()();
  EXPECT_EQ(x, 9981545732273789042ull);
}

TEST(Rng, ReferenceDrawsForSeedOne) {
  Rng u(1);
  EXPECT_EQ(u.uniform(), 0.13387664401253263);
  EXPECT_EQ(u.uniform(), 0.13640703636619722);
  EXPECT_EQ(u.uniform(), 0.45121490384453811);
  Rng n(1);
  const std::array<double, 4> want = {0.35099249780849107, 0.40529019332161598,
                                      1.0859449105047105, 0.14429265930606544};
  for (double w : want) EXPECT_NEAR(n.normal(), w, 1e-15 * (1 + std::abs(w)));
  Rng k(1);
  for (std::int64_t w : {-1, -1, 1, 2, -1}) EXPECT_EQ(k.uniform_int(-3, 3), w);
  Rng s(1);
  std::array<int, 6> a = {0, 1, 2, 3, 4, 5};
  s.shuffle(a.begin(), a.end());
  EXPECT_EQ(a, (std::array<int, 6>{1, 3, 0, 4, 5, 2}));
}

TEST(Rng, UniformIntCoversItsRangeEvenly) {
  Rng r = test::seeded_rng(11);
  std::array<int, 7> count{};
  constexpr int kDraws = 70000;
  for (int i = 0; i < kDraws; ++i) {
    const std::int64_t v = r.uniform_int(-3, 3);
    ASSERT_GE(v, -3);
    ASSERT_LE(v, 3);
    ++count[static_cast<std::size_t>(v + 3)];
  }
  // Each face expects 10000 with sd sqrt(10000 * 6/7) = 93: 5 sd is 465.
  for (int c : count) EXPECT_NEAR(c, kDraws / 7, 465);
  EXPECT_EQ(Rng(3).uniform_int(4, 4), 4);
}

TEST(Rng, ShuffleIsAPermutationAndBernoulliHasItsRate) {
  Rng r = test::seeded_rng(12);
  std::array<int, 50> a{};
  std::iota(a.begin(), a.end(), 0);
  r.shuffle(a.begin(), a.end());
  std::array<int, 50> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i) EXPECT_EQ(sorted[static_cast<std::size_t>(i)], i);
  EXPECT_FALSE(std::is_sorted(a.begin(), a.end()));
  int hits = 0;
  for (int i = 0; i < 100000; ++i) hits += r.bernoulli(0.3);
  EXPECT_NEAR(hits, 30000, 5 * 145);  // sd sqrt(1e5 * 0.3 * 0.7) = 145
}

}  // namespace
}  // namespace uwb
