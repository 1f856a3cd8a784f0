/// @file id_map.hpp
/// Hash and equality for device ids (short strings such as "T12" or "A3") as the keys of a
/// per-record lookup, e.g. `std::unordered_map<std::string, V, uwb::IdHash, uwb::IdEq>`: both
/// are inline and transparent (lookups by std::string_view without building a string).
/// DtdoaEngine routes every rx record through one such lookup, where a call to libc's memcmp or
/// to std::hash's out-of-line MurmurHash costs more than the rest of the record's routing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace uwb {

/// FNV-1a over the id's bytes. Deliberately not noexcept: libstdc++ then keeps each node's
/// hash, so a lookup compares hashes before strings and never hashes a node again to find where
/// its bucket ends (about 10 % of DtdoaEngine's routing per record).
struct IdHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const {
    std::uint64_t h = 14695981039346656037ull;
    for (const char ch : s) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
    return static_cast<std::size_t>(h);
  }
};

/// Equality of two ids, compared in place (GCC calls libc's memcmp for a length it does not
/// know at compile time). Ids are a few bytes, so: whole 8-byte words with the last one
/// overlapping its neighbour; for 4-7 bytes the first and the last four; for 1-3 bytes the
/// first, middle and last byte (together every byte). No byte outside either id is read.
struct IdEq {
  using is_transparent = void;
  static bool same(std::string_view a, std::string_view b) noexcept {
    const std::size_t n = a.size();
    if (n != b.size()) return false;
    const char *p = a.data(), *q = b.data();
    if (n >= 8) {
      for (std::size_t i = 0; i + 8 < n; i += 8)
        if (load<std::uint64_t>(p + i) != load<std::uint64_t>(q + i)) return false;
      return load<std::uint64_t>(p + n - 8) == load<std::uint64_t>(q + n - 8);
    }
    if (n >= 4)
      return ((load<std::uint32_t>(p) ^ load<std::uint32_t>(q)) |
              (load<std::uint32_t>(p + n - 4) ^ load<std::uint32_t>(q + n - 4))) == 0;
    return n == 0 || (p[0] == q[0] && p[n / 2] == q[n / 2] && p[n - 1] == q[n - 1]);
  }
  bool operator()(std::string_view a, std::string_view b) const noexcept { return same(a, b); }

 private:
  template <class U>
  static U load(const char* p) noexcept {
    U u;
    std::memcpy(&u, p, sizeof u);
    return u;
  }
};

}  // namespace uwb
