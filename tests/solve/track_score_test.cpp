// Scoring a run of tags (track_score.hpp) on tracks with closed-form errors and NEES.
#include "uwb/solve/track_score.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "uwb/solve/dop.hpp"

namespace uwb::solve {
namespace track_score_test {

std::vector<TruthRecord> still_truth(const std::string& id, double t1) {  // at the origin
  return {{0.0, id, 0, 0, 0, {}}, {t1, id, 0, 0, 0, {}}};
}

// A fix at (dx, dy, dz) from the origin with a diagonal covariance.
PositionRecord fix(double t, double dx, double dy, double dz, double vx, double vy, double vz,
                   const char* status = "ok") {
  PositionRecord p;
  p.t = t;
  p.x = dx;
  p.y = dy;
  p.z = dz;
  p.cov = {vx, 0, 0, vy, 0, vz};
  p.status = status;
  return p;
}

TEST(TrackScore, OneTagsErrorsAvailabilityRateAndNees) {
  const auto truth = still_truth("T", 10);
  // Errors (0.3, 0.4, 0) and (0, 0, 1.2): 2-D 0.5 and 0; NEES 2-D 0.09/0.09 + 0.16/0.16 = 2.
  const std::vector<PositionRecord> fixes = {
      fix(1, 0.3, 0.4, 0, 0.09, 0.16, 1), fix(2, 0, 0, 1.2, 1, 1, 0.36),
      fix(3, 0.1, 0, 0, 0, 0, 0, "inconsistent"),  // zero covariance: NEES infinite
      fix(11, 0, 0, 0, 1, 1, 1)};                  // after the truth: not scored (kDrop)
  TagScoreOptions o;
  o.error.edge = TruthEdge::kDrop;
  o.slots = 8;
  o.duration_s = 2;
  const TagScore s = score_tag(truth, fixes, o);
  EXPECT_EQ(s.fixes, 4u);
  EXPECT_EQ(s.err.n_dropped, 1u);
  EXPECT_DOUBLE_EQ(s.availability, 0.5);
  EXPECT_DOUBLE_EQ(s.update_rate_hz, 2.0);
  ASSERT_EQ(s.nees_2d.size(), 3u);
  EXPECT_NEAR(s.nees_2d[0], 2.0, 1e-12);
  EXPECT_NEAR(s.nees_2d[1], 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(s.nees_2d[2]));
  ASSERT_EQ(s.nees_2d_ok.size(), 2u);
  ASSERT_EQ(s.nees_3d_ok.size(), 2u);
  EXPECT_NEAR(s.nees_3d_ok[0], 2.0, 1e-12);
  EXPECT_NEAR(s.nees_3d_ok[1], 1.44 / 0.36, 1e-12);
  EXPECT_NEAR(s.err.stats_2d.rmse, std::sqrt((0.25 + 0 + 0.01) / 3), 1e-12);
  o.nees_3d = false;
  EXPECT_TRUE(score_tag(truth, fixes, o).nees_3d_ok.empty());
}

TEST(TrackScore, RunPoolsTagsInOrder) {
  TagScoreOptions o;
  o.slots = 10;
  o.duration_s = 5;
  const std::vector<TagScore> tags = {
      score_tag(still_truth("A", 10), std::vector<PositionRecord>{fix(1, 3, 4, 0, 9, 16, 1)}, o),
      score_tag(still_truth("B", 10),
                std::vector<PositionRecord>{fix(1, 0, 1, 0, 1, 1, 1), fix(2, 0, 0, 0, 0, 0, 0, "x")}, o)};
  const RunScore r = score_run(tags, o);
  EXPECT_EQ(r.tags, 2u);
  EXPECT_EQ(r.fixes, 3u);
  EXPECT_EQ(r.unscored, 0u);
  EXPECT_DOUBLE_EQ(r.availability, 3.0 / 20.0);
  EXPECT_DOUBLE_EQ(r.update_rate_hz, 3.0 / 5.0 / 2.0);
  ASSERT_EQ(r.err_2d_m.size(), 3u);
  EXPECT_DOUBLE_EQ(r.err_2d_m[0], 5.0);  // tag A first
  EXPECT_DOUBLE_EQ(r.err_2d_m[1], 1.0);
  EXPECT_NEAR(r.stats_2d.rmse, std::sqrt(26.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(r.stats_2d.max, 5.0);
  EXPECT_EQ(r.nees_2d_ok.n, 2u);
  EXPECT_NEAR(r.nees_2d_ok.mean, (2.0 + 1.0) / 2.0, 1e-12);
  EXPECT_EQ(r.nees_2d_all.n, 3u);
  EXPECT_EQ(r.not_ok(), 1u);
  EXPECT_EQ(r.nees_3d_ok.n, 2u);
  // No slots, no duration, no tags: zeros, not NaN.
  const RunScore z = score_run({}, TagScoreOptions{});
  EXPECT_EQ(z.availability, 0.0);
  EXPECT_EQ(z.update_rate_hz, 0.0);
}

TEST(MapSummary, CountsUsableCellsAndThePdopRange) {
  // Two anchors on the x axis: the cells on the axis are degenerate in 2-D.
  const std::vector<Vec3> anchors = {{0, 0, 0}, {4, 0, 0}};
  Options o;
  o.dim = 2;
  const auto map = dop_map(anchors, {}, -2, 6, -2, 2, 0.5, 0, MapKind::kRange, o);
  const MapSummary m = summarize_map(map);
  EXPECT_EQ(m.cells, map.size());
  std::size_t usable = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const auto& c : map)
    if (c.dop.status == SolveStatus::kOk) {
      ++usable;
      lo = std::min(lo, c.dop.pdop);
      hi = std::max(hi, c.dop.pdop);
    }
  EXPECT_EQ(m.usable, usable);
  EXPECT_LT(m.usable, m.cells);  // the axis row is degenerate
  EXPECT_GT(m.usable, 0u);
  EXPECT_EQ(m.pdop_min, lo);
  EXPECT_EQ(m.pdop_max, hi);
  EXPECT_NEAR(m.pdop_min, std::sqrt(2.0), 1e-9);  // on the bisector at y = +-2: right angle
  const MapSummary none = summarize_map(dop_map({{0, 0, 0}}, {}, 0, 1, 0, 1, 0.5, 0, MapKind::kRange, o));
  EXPECT_EQ(none.usable, 0u);
  EXPECT_EQ(none.pdop_min, 0.0);
  EXPECT_EQ(none.pdop_max, 0.0);
}

}  // namespace track_score_test
}  // namespace uwb::solve
