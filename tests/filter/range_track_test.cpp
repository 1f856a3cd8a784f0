// filter::RangeTrack on hand-made, noise-free range streams with closed-form truth: a tag
// walking a straight line at constant velocity past four anchors. No random draws.
#include "uwb/filter/range_track.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace uwb;
using namespace uwb::filter;

namespace {

constexpr double kHeight_m = 1.0;

Site square_site() {
  Site s;
  const auto add = [&](const char* id, Vec3 p) {
    Anchor a;
    a.id = id;
    a.p_world = p;
    s.anchors.push_back(a);
  };
  add("A", Vec3(0, 0, 2.0));
  add("B", Vec3(10, 0, 0.5));
  add("C", Vec3(10, 10, 2.0));
  add("D", Vec3(0, 10, 0.5));
  return s;
}

Vec3 truth_at(double t_s) { return Vec3(2.0 + 1.2 * t_s, 3.0 + 0.5 * t_s, kHeight_m); }

// Round-robin ranges, one anchor every 25 ms; each range measures the tag `delay_s` before its
// stamp (0: at the stamp).
std::vector<RangeRecord> stream(const Site& s, double duration_s, double delay_s = 0) {
  std::vector<RangeRecord> out;
  int k = 0;
  for (double t = 0; t < duration_s; t += 0.025, ++k) {
    const Anchor& a = s.anchors[static_cast<std::size_t>(k % 4)];
    RangeRecord r;
    r.t = t;
    r.tag = "tag";
    r.anchor = a.id;
    r.range_m = (truth_at(t - delay_s) - a.p_world).norm();
    out.push_back(r);
  }
  return out;
}

RangeTrackOptions planar() {
  RangeTrackOptions o;
  o.solve.dim = 2;
  o.solve.known_height_m = kHeight_m;
  o.range_sigma_m = 0.05;
  return o;
}

}  // namespace

TEST(RangeTrack, NoiseFreeConstantVelocityConvergesToTruth) {
  const Site s = square_site();
  RangeTrack track(s, planar());
  const auto est = track_ranges(track, stream(s, 6.0));
  ASSERT_FALSE(est.empty());
  // The first few ranges wait for a start fix (three anchors inside the 0.1 s start window).
  EXPECT_EQ(track.counters().starts, 1u);
  EXPECT_EQ(track.counters().gated, 0u);
  const PositionRecord& last = est.back();
  const Vec3 p = truth_at(last.t);
  EXPECT_NEAR(last.x, p.x(), 1e-3);
  EXPECT_NEAR(last.y, p.y(), 1e-3);
  EXPECT_DOUBLE_EQ(last.z, kHeight_m);
  const Mat3 c = unpack_cov(last.cov);
  EXPECT_GT(c(0, 0), 0);
  EXPECT_GT(c(1, 1), 0);
  EXPECT_EQ(c(2, 2), 0);  // z is known in 2-D
}

TEST(RangeTrack, DelayedRangesAreExplainedByTheDelayModel) {
  // Ranges that describe the tag 0.1 s before their stamp: without the delay model the track
  // lags by v * 0.1 = 0.13 m; with it, it is on the truth.
  const Site s = square_site();
  const auto rs = stream(s, 6.0, 0.1);
  RangeTrackOptions o = planar();
  RangeTrack plain(s, o);
  const auto lag = track_ranges(plain, rs);
  o.range_delay_s = 0.1;
  RangeTrack delayed(s, o);
  const auto on = track_ranges(delayed, rs);
  const auto err = [](const PositionRecord& e) { return (Vec3(e.x, e.y, kHeight_m) - truth_at(e.t)).norm(); };
  EXPECT_NEAR(err(lag.back()), 0.1 * std::hypot(1.2, 0.5), 0.02);
  EXPECT_LT(err(on.back()), 1e-3);
}

TEST(RangeTrack, OutlierRangeIsGatedAndDoesNotMoveTheTrack) {
  const Site s = square_site();
  auto rs = stream(s, 6.0);
  rs[150].range_m += 5.0;  // one NLOS-like range
  RangeTrack track(s, planar());
  const auto est = track_ranges(track, rs);
  EXPECT_EQ(track.counters().gated, 1u);
  const auto err = [](const PositionRecord& e) { return (Vec3(e.x, e.y, kHeight_m) - truth_at(e.t)).norm(); };
  for (const auto& e : est) {
    if (e.t > 3.0) {
      EXPECT_LT(err(e), 0.01) << "t " << e.t;
    }
  }
}

TEST(RangeTrack, UnknownAnchorAndLongGap) {
  const Site s = square_site();
  auto rs = stream(s, 3.0);
  auto later = stream(s, 8.0);
  // Drop 3 s .. 6 s (longer than max_gap_s = 2 s): the track restarts from a new start fix.
  for (const auto& r : later)
    if (r.t >= 6.0) rs.push_back(r);
  RangeRecord stranger = rs[10];
  stranger.anchor = "Z";
  rs.insert(rs.begin() + 10, stranger);
  RangeTrack track(s, planar());
  const auto est = track_ranges(track, rs);
  EXPECT_EQ(track.counters().unknown, 1u);
  EXPECT_EQ(track.counters().starts, 2u);
  const Vec3 p = truth_at(est.back().t);
  EXPECT_NEAR(est.back().x, p.x(), 1e-3);
}

TEST(RangeTrack, OptionsValidateNameTheField) {
  RangeTrackOptions o;
  o.range_sigma_m = 0;
  EXPECT_EQ(o.validate().rfind("range_sigma_m", 0), 0u);
  o = {};
  o.range_delay_s = -1;
  EXPECT_EQ(o.validate().rfind("range_delay_s", 0), 0u);
  EXPECT_THROW(RangeTrack(Site{}, o), std::invalid_argument);
}

TEST(DelayedRangeMeasurement, JacobianMatchesCentralDifferences) {
  DelayedRangeMeasurement<2> m;
  m.anchor = Vec3(1, -2, 2.0);
  m.delay_s = 0.3;
  m.height_m = 1.0;
  DelayedRangeMeasurement<2>::State x(4.0, 3.0, 1.5, -0.7);
  DelayedRangeMeasurement<2>::Jacobian J;
  m.predict(x, &J);
  constexpr double kStep = 1e-6;
  for (int i = 0; i < 4; ++i) {
    auto xp = x, xm = x;
    xp(i) += kStep;
    xm(i) -= kStep;
    const double num = (m.predict(xp)(0) - m.predict(xm)(0)) / (2 * kStep);
    EXPECT_NEAR(J(0, i), num, 1e-8) << "column " << i;
  }
}
