// The one way a test takes a seed: print it (so a failure can be rerun with it) and draw from the
// library's generator, uwb::Rng (core/random.hpp), whose uniforms, normals, integers and shuffles
// are written out in the library, not left to the standard library's distributions: the printed
// seed reproduces the same numbers with libstdc++, libc++ or MSVC.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "uwb/core/random.hpp"

namespace uwb::test {

/// Prints "[ seed     ] <suite>.<test> <what>: <seed>" and records the seed as the test's "seed"
/// property (gtest's XML output; the last one when a test draws from several).
inline void print_seed(std::uint64_t seed, const char* what = "seed") {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  std::printf("[ seed     ] %s.%s %s: %llu\n", t ? t->test_suite_name() : "", t ? t->name() : "",
              what, static_cast<unsigned long long>(seed));
  if (t) ::testing::Test::RecordProperty("seed", std::to_string(seed));
}

/// A generator for a test's draws, its seed printed.
inline uwb::Rng seeded_rng(std::uint64_t seed, const char* what = "seed") {
  print_seed(seed, what);
  return uwb::Rng(seed);
}

}  // namespace uwb::test
