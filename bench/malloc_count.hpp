// Allocation counter for the benchmarks: malloc / calloc / realloc are interposed and forwarded
// to glibc (operator new and Eigen's aligned allocator both end there); malloc_count() is the
// number of calls so far. Link bench/malloc_count.cpp (target uwb_bench_malloc_count). Under
// AddressSanitizer, or off glibc, nothing is interposed and the count stays 0.
#pragma once

namespace uwb_bench {
long malloc_count() noexcept;
}  // namespace uwb_bench
