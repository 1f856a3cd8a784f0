// Epoch grouping rule of epochs.hpp.
#include <gtest/gtest.h>

#include "uwb/solve/epochs.hpp"

namespace uwb::solve {
namespace {

RangeRecord rr(double t, const char* tag, const char* anchor, double r = 1.0) {
  RangeRecord x;
  x.t = t;
  x.tag = tag;
  x.anchor = anchor;
  x.range_m = r;
  return x;
}

TEST(Epochs, WindowPerTagAndMeanTime) {
  std::vector<RangeRecord> in = {rr(0.00, "T1", "A0"), rr(0.02, "T2", "A0"), rr(0.04, "T1", "A1"),
                                 rr(0.11, "T1", "A2"), rr(0.06, "T2", "A1")};
  auto ep = group_epochs<RangeRecord>(in, {.window_s = 0.1});
  ASSERT_EQ(ep.size(), 3u);
  EXPECT_EQ(ep[0].tag, "T1");
  EXPECT_EQ(ep[0].indices, (std::vector<std::size_t>{0, 2}));
  EXPECT_DOUBLE_EQ(ep[0].t, 0.02);
  EXPECT_DOUBLE_EQ(ep[0].t_last, 0.04);
  EXPECT_EQ(ep[1].tag, "T2");
  EXPECT_EQ(ep[1].indices, (std::vector<std::size_t>{1, 4}));
  EXPECT_EQ(ep[2].indices, (std::vector<std::size_t>{3}));
}

TEST(Epochs, LatestPerAnchorKeepsLastRepeat) {
  std::vector<RangeRecord> in = {rr(0.0, "T", "A0", 1), rr(0.01, "T", "A1", 2),
                                 rr(0.02, "T", "A0", 3)};
  auto all = group_epochs<RangeRecord>(in, {.window_s = 0.1});
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].indices.size(), 3u);
  auto latest = group_epochs<RangeRecord>(in, {.window_s = 0.1, .latest_per_anchor = true});
  ASSERT_EQ(latest.size(), 1u);
  EXPECT_EQ(latest[0].indices, (std::vector<std::size_t>{1, 2}));
}

TEST(Epochs, UnsortedInputAndTdoaKeys) {
  std::vector<TdoaRecord> in(3);
  in[0] = {.t = 0.5, .tag = "T", .anchor_a = "A0", .anchor_b = "A1", .ddiff_m = 0};
  in[1] = {.t = 0.1, .tag = "T", .anchor_a = "A0", .anchor_b = "A1", .ddiff_m = 0};
  in[2] = {.t = 0.12, .tag = "T", .anchor_a = "A0", .anchor_b = "A2", .ddiff_m = 0};
  auto ep = group_epochs<TdoaRecord>(in, {.window_s = 0.05, .latest_per_anchor = true});
  ASSERT_EQ(ep.size(), 2u);
  EXPECT_EQ(ep[0].indices, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(ep[1].indices, (std::vector<std::size_t>{0}));
}

TEST(Epochs, RejectsNonPositiveWindow) {
  std::vector<RangeRecord> in = {rr(0, "T", "A0")};
  EXPECT_THROW(group_epochs<RangeRecord>(in, {.window_s = 0}), PreconditionError);
}

}  // namespace
}  // namespace uwb::solve

namespace uwb::solve {
namespace {

TEST(Epochs, SlidingHoldsLatestOfEachOtherAnchor) {
  std::vector<RangeRecord> in = {rr(0.00, "T", "A0", 1), rr(0.03, "T", "A1", 2), rr(0.06, "T", "A0", 3),
                                 rr(0.09, "T", "A2", 4), rr(0.20, "T", "A1", 5)};
  auto ep = group_epochs<RangeRecord>(in, {.window_s = 0.1, .sliding = true});
  ASSERT_EQ(ep.size(), 5u);
  EXPECT_EQ(ep[0].indices, (std::vector<std::size_t>{0}));
  EXPECT_EQ(ep[1].indices, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(ep[2].indices, (std::vector<std::size_t>{1, 2}));     // A0 at 0.00 replaced by 0.06
  EXPECT_EQ(ep[3].indices, (std::vector<std::size_t>{1, 2, 3}));  // A0 at 0.00 is older than the window
  EXPECT_EQ(ep[4].indices, (std::vector<std::size_t>{4}));        // all others older than 0.1 s
  EXPECT_DOUBLE_EQ(ep[3].t_last, 0.09);
  EXPECT_DOUBLE_EQ(ep[3].t, (0.03 + 0.06 + 0.09) / 3);
}

}  // namespace
}  // namespace uwb::solve
