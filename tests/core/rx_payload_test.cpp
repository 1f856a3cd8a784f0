// uwb::RxPayload (rx_payload.hpp) against std::map, the container it replaces: the same
// contents, order and answers after every operation of a random sequence.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <string>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/core/rx_payload.hpp"

namespace uwb {
namespace {

using Map = std::map<std::string, double, std::less<>>;

void expect_same(const RxPayload& p, const Map& m) {
  ASSERT_EQ(p.size(), m.size());
  EXPECT_EQ(p.empty(), m.empty());
  auto it = p.begin();
  for (const auto& [k, v] : m) {  // same keys in the same (sorted) order, same values
    EXPECT_EQ(it->first, k);
    EXPECT_EQ(it->second, v);
    ++it;
  }
}

TEST(RxPayload, MatchesStdMapOnRandomOperations) {
  const std::uint64_t seed = 20261221;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  const char* keys[] = {"m_seq", "m_tx1", "m_rx1", "m_tx2", "m_rx2", "rssi_dbm", "fp_dbm", "a", "z"};
  RxPayload p;
  Map m;
  for (int step = 0; step < 5000; ++step) {
    const std::string k = keys[rng.engine()() % 9];
    const double v = static_cast<double>(rng.engine()() % 1000);
    switch (rng.engine()() % 6) {
      case 0: {
        const auto a = p.emplace(k, v);
        const auto b = m.emplace(k, v);
        EXPECT_EQ(a.second, b.second);
        EXPECT_EQ(a.first->second, b.first->second);
        break;
      }
      case 1: {
        const auto a = p.insert_or_assign(k, v);
        const auto b = m.insert_or_assign(k, v);
        EXPECT_EQ(a.second, b.second);
        break;
      }
      case 2:
        p[k] += v;
        m[k] += v;
        break;
      case 3:
        EXPECT_EQ(p.erase(k), m.erase(k));
        break;
      case 4:
        EXPECT_EQ(p.count(k), m.count(k));
        EXPECT_EQ(p.contains(k), m.contains(k));
        EXPECT_EQ(p.find(k) == p.end(), m.find(k) == m.end());
        if (m.count(k)) {
          EXPECT_EQ(p.at(k), m.at(k));
        } else {
          EXPECT_THROW((void)p.at(k), std::out_of_range);
        }
        break;
      default:
        if (rng.engine()() % 50 == 0) {
          p.clear();
          m.clear();
        }
        break;
    }
    expect_same(p, m);
    if (HasFailure()) {
      ADD_FAILURE() << "at step " << step << ", key " << k;
      return;
    }
  }
}

TEST(RxPayload, InitializerListKeepsTheFirstOfARepeatedKeyAndSorts) {
  const RxPayload p = {{"m_tx1", 2}, {"m_seq", 1}, {"m_tx1", 9}};
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.begin()->first, "m_seq");
  EXPECT_EQ(p.at("m_tx1"), 2);
  EXPECT_EQ(p, (RxPayload{{"m_seq", 1}, {"m_tx1", 2}}));
  EXPECT_NE(p, (RxPayload{{"m_seq", 1}, {"m_tx1", 3}}));
}

TEST(RxPayload, ValuesChangeThroughIterators) {
  RxPayload p = {{"b", 1}, {"a", 2}};
  for (auto& [k, v] : p) v *= 10;
  EXPECT_EQ(p.at("a"), 20);
  EXPECT_EQ(p.at("b"), 10);
}

}  // namespace
}  // namespace uwb
