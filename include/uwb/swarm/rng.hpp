/// @file rng.hpp
/// The swarm module's seeded random numbers: splitmix64 to derive a per-run / per-trial seed
/// from (seed, index), a 64-bit Mersenne twister, uniforms from its top 53 bits and normals by
/// Box-Muller written out (not std::normal_distribution), so draws do not depend on the
/// standard library. The same scheme as follow/fix_error.cpp and sim::mix_seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace uwb::swarm {

/// splitmix64 of (seed, index): the index's own 64-bit seed.
constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t index) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// One run's or trial's generator.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(seed) {}
  /// Uniform on [0, 1).
  double uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  /// Standard normal (Box-Muller, both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  /// N(mean, sd^2).
  double normal(double mean, double sd) { return mean + sd * normal(); }

 private:
  std::mt19937_64 eng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace uwb::swarm
