// Precondition checks and record helpers.
#include <gtest/gtest.h>

#include "uwb/core/check.hpp"
#include "uwb/core/constants.hpp"
#include "uwb/core/records.hpp"
#include "uwb/core/status.hpp"

namespace uwb {
namespace {

TEST(Check, DefaultHandlerThrowsWithLocation) {
  try {
    UWB_CHECK(1 + 1 == 3, "arithmetic");
    FAIL() << "no throw";
  } catch (const PreconditionError& e) {
    EXPECT_NE(std::string(e.what()).find("arithmetic"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("check_test.cpp"), std::string::npos);
  }
}

TEST(Constants, DwTick) {
  EXPECT_NEAR(kDwTick_s, 15.65e-12, 0.01e-12);
  EXPECT_NEAR(kDwCounterModulus * kDwTick_s, 17.2074, 1e-3);
  EXPECT_NEAR(kDwOnAirModulus * kDwTick_s, 0.0672, 1e-4);
}

TEST(Status, RoundTripNames) {
  for (auto s : {SolveStatus::kOk, SolveStatus::kMaxIterations, SolveStatus::kDegenerateGeometry,
                 SolveStatus::kTooFewMeasurements, SolveStatus::kDiverged,
                 SolveStatus::kInvalidInput, SolveStatus::kStalled, SolveStatus::kInconsistent,
                 SolveStatus::kNotRigid, SolveStatus::kAmbiguousFlip}) {
    SolveStatus back;
    ASSERT_TRUE(parse_status(to_string(s), back));
    EXPECT_EQ(back, s);
  }
  EXPECT_EQ(to_string(SolveStatus::kStalled), "stalled");
  EXPECT_EQ(to_string(SolveStatus::kInconsistent), "inconsistent");
  EXPECT_FALSE(usable(SolveStatus::kStalled));
  EXPECT_FALSE(usable(SolveStatus::kInconsistent));
  EXPECT_EQ(to_string(SolveStatus::kNotRigid), "not-rigid");
  EXPECT_EQ(to_string(SolveStatus::kAmbiguousFlip), "ambiguous-flip");
  EXPECT_FALSE(usable(SolveStatus::kNotRigid));
  EXPECT_FALSE(usable(SolveStatus::kAmbiguousFlip));
  EXPECT_TRUE(usable(SolveStatus::kOk));
  EXPECT_TRUE(usable(SolveStatus::kMaxIterations));
  SolveStatus dummy;
  EXPECT_FALSE(parse_status("fine", dummy));
}

TEST(Records, TypeAndTime) {
  Record r = TdoaRecord{.t = 2.5, .tag = "T1", .anchor_a = "A0", .anchor_b = "A1", .ddiff_m = 1.0};
  EXPECT_EQ(record_type(r), "tdoa");
  EXPECT_DOUBLE_EQ(record_time(r), 2.5);
  Site s;
  s.anchors.push_back({.id = "A0"});
  s.anchors.push_back({.id = "A1"});
  EXPECT_EQ(s.find("A1"), 1);
  EXPECT_EQ(s.find("A9"), -1);
}

TEST(Types, PackCovRoundTrip) {
  Mat3 c;
  c << 1, 2, 3, 2, 4, 5, 3, 5, 6;
  EXPECT_EQ(unpack_cov(pack_cov(c)), c);
}

}  // namespace
}  // namespace uwb
