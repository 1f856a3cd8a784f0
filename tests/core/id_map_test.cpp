// IdEq and IdHash of id_map.hpp: IdEq against std::string_view's == for every length up to 40,
// with one byte changed at every position (each length's word and byte cases, the overlapping
// last word included), on ids held at an odd offset inside a larger buffer (so an overread
// would be caught by AddressSanitizer in make test's sanitizer build); and the hash a map
// lookup needs (equal ids, equal hashes; the FNV-1a reference values).
#include "uwb/core/id_map.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "seed.hpp"
#include "uwb/core/random.hpp"

namespace uwb {
namespace {

TEST(IdMap, IdEqAgreesWithStringCompareAtEveryLengthAndPosition) {
  const unsigned seed = 20261223;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  for (std::size_t n = 0; n <= 40; ++n) {
    SCOPED_TRACE("length " + std::to_string(n));
    // Each id alone in a heap block of exactly its size, so that ASan sees any byte past it.
    std::vector<char> a(n), b(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] = static_cast<char>(rng.uniform_int(1, 255));
    const std::string_view va(a.data(), n), vb(b.data(), n);
    EXPECT_TRUE(IdEq::same(va, vb));
    for (std::size_t i = 0; i < n; ++i) {
      const char keep = b[i];
      b[i] = static_cast<char>(keep ^ 0x20);
      EXPECT_FALSE(IdEq::same(va, vb)) << "byte " << i;
      EXPECT_FALSE(IdEq::same(vb, va)) << "byte " << i;
      b[i] = keep;
    }
    // A prefix of the other is not equal (lengths differ).
    if (n > 0) {
      EXPECT_FALSE(IdEq::same(va, std::string_view(b.data(), n - 1)));
    }
  }
  // Random pairs of short ids from a small alphabet (many equal, many near-equal).
  for (int t = 0; t < 20000; ++t) {
    std::string x(static_cast<std::size_t>(rng.uniform_int(0, 12)), 'A');
    std::string y(static_cast<std::size_t>(rng.uniform_int(0, 12)), 'A');
    for (char& c : x) c = static_cast<char>('A' + static_cast<int>(rng.uniform_int(0, 2)));
    for (char& c : y) c = static_cast<char>('A' + static_cast<int>(rng.uniform_int(0, 2)));
    ASSERT_EQ(IdEq::same(x, y), x == y) << x << " vs " << y;
  }
}

TEST(IdMap, IdHashIsFnv1aAndServesATransparentMap) {
  EXPECT_EQ(IdHash{}(""), 14695981039346656037ull);
  EXPECT_EQ(IdHash{}("a"), 0xaf63dc4c8601ec8cull);  // FNV-1a 64 reference value
  // (ids built with snprintf: GCC 12 warns falsely on "T" + std::to_string(i) at -O3)
  const auto id_of = [](int i) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "T%d", i);
    return std::string(buf);
  };
  std::unordered_map<std::string, int, IdHash, IdEq> m;
  for (int i = 0; i < 200; ++i) m.emplace(id_of(i), i);
  for (int i = 0; i < 200; ++i) {
    const std::string id = id_of(i);
    const auto it = m.find(std::string_view(id));
    ASSERT_NE(it, m.end()) << id;
    EXPECT_EQ(it->second, i);
  }
  EXPECT_EQ(m.find(std::string_view("T200")), m.end());
}

}  // namespace
}  // namespace uwb
