/// @file constants.hpp
/// Physical and radio constants shared by every module, each with its source.
#pragma once

#include <cstdint>

namespace uwb {

/// Speed of light in vacuum [m/s] (SI definition).
inline constexpr double kSpeedOfLight_mps = 299'792'458.0;

/// DW1000 timestamp clock: 128 x 499.2 MHz = 63.8976 GHz (DW1000 User Manual, sec. 4.1.6).
inline constexpr double kDwTickFrequency_hz = 128.0 * 499.2e6;

/// One DW1000 tick, about 15.65 ps.
inline constexpr double kDwTick_s = 1.0 / kDwTickFrequency_hz;

/// One DW1000 tick expressed as a distance travelled by light [m] (about 4.69 mm).
inline constexpr double kDwTick_m = kSpeedOfLight_mps * kDwTick_s;

/// Width of the DW1000 system-time counter (wraps every 2^40 ticks, about 17.2 s).
inline constexpr int kDwCounterBits = 40;
inline constexpr std::uint64_t kDwCounterModulus = std::uint64_t{1} << kDwCounterBits;

/// Width of the truncated timestamps many protocols put on air (wraps every ~67.2 ms).
inline constexpr int kDwOnAirBits = 32;
inline constexpr std::uint64_t kDwOnAirModulus = std::uint64_t{1} << kDwOnAirBits;

}  // namespace uwb
