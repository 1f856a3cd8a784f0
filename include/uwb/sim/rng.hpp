/// @file rng.hpp
/// Seeded random numbers for the simulator. Every draw of a simulation comes from a generator
/// seeded from the scenario seed and a named stream (mix_seed), so the same seed gives the same
/// output and adding a device does not change the draws of the others' trajectories.
#pragma once

#include <boost/random/normal_distribution.hpp>
#include <cstdint>
#include <random>
#include <string_view>

#include "uwb/core/random.hpp"

namespace uwb::sim {

/// splitmix64 of (seed, stream): an independent 64-bit seed for one stream of a simulation
/// (uwb::mix_seed, core/random.hpp).
using uwb::mix_seed;

/// FNV-1a hash of a stream name ("trajectory/alice", "clock/A3").
constexpr std::uint64_t stream_id(std::string_view name) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : name) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

/// A 64-bit Mersenne twister with a ziggurat normal (Boost.Random).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(seed) {}
  Rng(std::uint64_t seed, std::string_view stream) : eng_(mix_seed(seed, stream_id(stream))) {}
  /// Uniform on [0, 1).
  double uniform() { return std::generate_canonical<double, 53>(eng_); }
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal.
  double normal() { return normal_(eng_); }
  /// Exponential with the given mean.
  double exponential(double mean) { return -mean * std::log1p(-uniform()); }
  /// True with probability p.
  bool bernoulli(double p) { return p > 0 && uniform() < p; }
  std::uint64_t next() { return eng_(); }
  std::mt19937_64& engine() noexcept { return eng_; }

 private:
  std::mt19937_64 eng_;
  boost::random::normal_distribution<double> normal_;
};

}  // namespace uwb::sim
