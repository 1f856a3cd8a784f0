/// @file random.hpp
/// Seeded random numbers shared by the numerical modules (the particle filter, the Monte Carlos
/// of follow and swarm): `mix_seed` derives an independent 64-bit seed for one stream, trial or
/// run from (seed, index) by splitmix64, and `Rng` draws from a 64-bit Mersenne twister with
/// uniforms from the top 53 bits of one draw and normals by Box-Muller written out here, not by
/// std::normal_distribution, whose output the C++ standard leaves to each library: the same seed
/// gives the same numbers with any standard library. There is no default seed. (The radio
/// simulator keeps its own faster generator, sim/rng.hpp, seeded with the same mix_seed.)
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

namespace uwb {

/// splitmix64 of (seed, index): an independent 64-bit seed for stream / trial / run `index`.
constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t index) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(seed) {}

  /// Uniform on [0, 1), from the top 53 bits of one 64-bit draw.
  double uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Standard normal by Box-Muller (the second value of each pair is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }
  /// N(mean, sd^2).
  double normal(double mean, double sd) { return mean + sd * normal(); }

  /// Uniform integer on [lo, hi] (inclusive), without modulo bias: draws above the largest
  /// multiple of the span are redrawn.
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) + 1;
    if (span == 0) return static_cast<std::int64_t>(eng_());  // the whole 64-bit range
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() -
                                std::numeric_limits<std::uint64_t>::max() % span;
    std::uint64_t x = eng_();
    while (x >= limit) x = eng_();
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + x % span);
  }
  /// True with probability p.
  bool bernoulli(double p) { return uniform() < p; }
  /// Shuffles [first, last) by Fisher-Yates with uniform_int (std::shuffle's order is left to
  /// each standard library).
  template <class It>
  void shuffle(It first, It last) {
    const auto n = static_cast<std::int64_t>(last - first);
    for (std::int64_t i = n - 1; i > 0; --i) std::iter_swap(first + i, first + uniform_int(0, i));
  }

  /// A vector of independent uniforms on [lo, hi), drawn in index order.
  template <int N>
  Eigen::Matrix<double, N, 1> uniform_vector(double lo, double hi) {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v(i) = uniform(lo, hi);
    return v;
  }

  /// A vector of independent standard normals, drawn in index order. (Draw into named values or
  /// through these, not as several arguments of one call, whose order of evaluation C++ leaves
  /// to the compiler.)
  template <int N>
  Eigen::Matrix<double, N, 1> normal_vector() {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v(i) = normal();
    return v;
  }

  std::mt19937_64& engine() noexcept { return eng_; }

 private:
  std::mt19937_64 eng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace uwb
