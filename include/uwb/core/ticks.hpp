/// @file ticks.hpp
/// Arithmetic on raw DW1000 timestamps: the 40-bit counter (wraps every 2^40 ticks, ~17.2 s)
/// and the 32 low bits some protocols put on air (wraps every ~67.2 ms). An interval between
/// two wrapped stamps is their difference modulo the counter, valid while the interval is
/// shorter than one wrap (unsigned form) or half a wrap (signed form).
#pragma once

#include <cstdint>

#include "uwb/core/constants.hpp"

namespace uwb {

/// Wraps to the 40-bit counter.
constexpr std::int64_t wrap40(std::int64_t ticks) noexcept {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(ticks) & (kDwCounterModulus - 1));
}

/// Truncates to the 32 low bits a protocol puts on air.
constexpr std::int64_t wrap32(std::int64_t ticks) noexcept {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(ticks) & (kDwOnAirModulus - 1));
}

/// (later - earlier) modulo 2^bits, in [0, 2^bits).
constexpr std::int64_t tick_diff(std::int64_t later, std::int64_t earlier, int bits = 40) noexcept {
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1;
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(later) -
                                    static_cast<std::uint64_t>(earlier)) & mask);
}

/// (a - b) modulo 2^bits as a signed interval, in [-2^(bits-1), 2^(bits-1)): the low `bits`
/// bits of a - b, sign-extended (a shift up and an arithmetic shift down).
constexpr std::int64_t signed_tick_diff(std::int64_t a, std::int64_t b, int bits = 40) noexcept {
  const int unused = 64 - bits;
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b)) << unused) >>
         unused;
}

}  // namespace uwb
