// The DTDoA studies' tables (uwb/sim/dtdoa_study.hpp) on a lab built in code (the thesis lab's
// six positions, one moving tag): the static test tags, noise-free differences (only the tick
// quantisation left), the uncertainty table's acceptance test, the delta table's layout, and
// the moving table's references, whose differences are the tag's speed times the cycle's frame
// times in closed form.
#include "uwb/sim/dtdoa_study.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "uwb/sim/scalability.hpp"

namespace uwb::sim {
namespace {

constexpr double kSpeed_mps = 1.0;

// Master + 5 anchors of lab-2.5.yaml, the DtdoaProtocol defaults (3 ms slots, 1.1 ms pair gap),
// the ideal channel, and tag T1 moving +x at 1 m/s for 3 m at 1.2 m.
Scenario study_lab(double jitter_s) {
  Scenario s;
  s.name = "study-lab";
  s.seed = 1;
  s.site.bounds = Box{Vec3(0, 0, 0), Vec3(12, 9, 3)};
  s.channel = channel_preset("ideal");
  const Site lab = thesis_lab_site();
  DtdoaProtocol p;
  p.master = "M";
  for (std::size_t i = 0; i < lab.anchors.size(); ++i) {
    Device d;
    d.id = lab.anchors[i].id;
    d.role = i == 0 ? Role::kMaster : Role::kAnchor;
    d.trajectory = make_static(lab.anchors[i].p_world);
    d.clock.skew_ppm = 2.0 * static_cast<double>(i) - 4;
    d.clock.offset_s = 0.01 * static_cast<double>(i);
    d.clock.jitter_s = jitter_s;
    if (i > 0) p.order.push_back(d.id);
    s.devices.push_back(std::move(d));
  }
  Device t;
  t.id = "T1";
  t.role = Role::kTag;
  t.trajectory = make_line(Vec3(3, 4.5, 1.2), Vec3(6, 4.5, 1.2), kSpeed_mps, false);
  t.clock.skew_ppm = -5;
  t.clock.offset_s = 0.2;
  t.clock.jitter_s = jitter_s;
  s.devices.push_back(std::move(t));
  s.protocol = p;
  return s;
}

TEST(DtdoaStudy, StaticTestTagsTakeTheTagsClocks) {
  Scenario s = study_lab(0.45e-9);
  const auto pts = dtdoa_test_points();
  set_static_tags(s, pts);
  std::size_t tags = 0;
  for (const Device& d : s.devices) {
    if (d.role != Role::kTag) continue;
    const std::size_t i = tags++;
    std::string id = "P";
    id.append(std::to_string(i + 1));
    EXPECT_EQ(d.id, id);
    EXPECT_EQ(d.trajectory->position(0), pts[i]);
    EXPECT_DOUBLE_EQ(d.clock.skew_ppm, -5 + static_cast<double>(i));
    EXPECT_DOUBLE_EQ(d.clock.offset_s, 0.2);
  }
  EXPECT_EQ(tags, pts.size());
  EXPECT_EQ(s.find_device("T1"), -1);
  Scenario none = study_lab(0);
  std::erase_if(none.devices, [](const Device& d) { return d.role == Role::kTag; });
  EXPECT_THROW(set_static_tags(none, pts), std::invalid_argument);
}

TEST(DtdoaStudy, NoiseFreeDifferencesAreTheTruth) {
  const std::uint64_t seed = 4;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  Scenario s = study_lab(0);
  const auto pts = dtdoa_test_points();
  set_static_tags(s, pts);
  const DtdoaRun r = run_dtdoa_pipeline(s, seed, 100, 1.2);
  const auto st = difference_stats(r, s, pts);
  ASSERT_EQ(st.size(), 5u);
  for (const auto& d : st) {
    SCOPED_TRACE(d.anchor);
    EXPECT_GT(d.n, 4u * 80);
    // Only the 15.65 ps (4.7 mm) stamp quantisation is left.
    EXPECT_LT(std::abs(d.bias_m), 3e-3);
    EXPECT_LT(d.sd_m, 6e-3);
  }
  EXPECT_GT(r.counters.fixes, 4u * 80);
}

TEST(DtdoaStudy, UncertaintyTableMeetsTheAcceptanceTest) {
  DtdoaStudyOptions o;
  o.seed = 2;
  o.cycles = 300;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const DtdoaUncertaintyTable t = dtdoa_uncertainty_study(study_lab(0.45e-9), o);
  ASSERT_EQ(t.rows.size(), 5u);
  EXPECT_TRUE(t.pass);
  EXPECT_EQ(t.points, 4u);
  EXPECT_DOUBLE_EQ(t.slot_s, 3e-3);
  for (const auto& row : t.rows) {
    SCOPED_TRACE(row.anchor);
    // 1200 differences per anchor: the sample sigma is within ~2 % of the truth.
    EXPECT_LT(std::abs(row.deviation), 0.1);
    EXPECT_DOUBLE_EQ(row.propagation_sd_m * row.propagation_sd_m, row.propagation_var_m2);
    EXPECT_LT(row.crlb_m2, row.propagation_var_m2);
    // The thesis's (2.47) as printed is far larger than this estimator's sigma (docs/studies.md).
    EXPECT_GT(row.thesis_247_sd_m, 2 * row.sim_clean_sd_m);
  }
  // An impossible tolerance fails the check.
  o.tolerance = 0;
  EXPECT_FALSE(dtdoa_uncertainty_study(study_lab(0.45e-9), o).pass);
}

TEST(DtdoaStudy, DeltaTableLayout) {
  DtdoaStudyOptions o;
  o.seed = 3;
  o.cycles = 60;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  std::size_t calls = 0;
  o.progress = [&](const std::string&, double t, double d) {
    ++calls;
    EXPECT_LE(t, d + 1e-9);
  };
  const auto rows = dtdoa_delta_study(study_lab(0.45e-9), o);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_GT(calls, 0u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_DOUBLE_EQ(rows[i].slot_s, i % 2 ? 16e-3 : 3e-3);
    EXPECT_DOUBLE_EQ(rows[i].skew_walk_ppm, i >= 4 ? 0.01 : 0);
    EXPECT_GT(rows[i].fixes, 0u);
    EXPECT_LE(rows[i].p50_m, rows[i].p99_m);
    EXPECT_GT(rows[i].sd_last_difference_m, 0);
  }
  EXPECT_EQ(rows[0].case_name, "clean (jitter only)");
  EXPECT_EQ(rows[2].case_name, "hanyang");
}

TEST(DtdoaStudy, MovingReferencesDifferBySpeedTimesFrameTimes) {
  DtdoaStudyOptions o;
  o.seed = 5;
  o.cycles = 100;   // 1 + 100 x 18 ms = 2.8 s: the tag is still moving (3 m at 1 m/s)
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const auto rows = dtdoa_moving_study(study_lab(0.45e-9), o);
  ASSERT_EQ(rows.size(), 6u);
  // A cycle's frames reach the tag at 0, 1.1 ms (master) and k x 3 ms, k x 3 + 1.1 ms (anchor k),
  // plus flight times (ns): the last is 16.1 ms after the first, the mean 8.05 ms.
  const double last_s = 5 * 3e-3 + 1.1e-3, mean_s = (6 * 15e-3 + 6 * 1.1e-3) / 12;
  // Per fix, a cycle heard whole spans last_s to the flight-time differences (ns) and the
  // clocks' rate errors (ppm of 16 ms).
  Scenario s = study_lab(0.45e-9);
  std::erase_if(s.devices, [](const Device& d) { return d.id == "T2"; });
  const DtdoaRun run = run_dtdoa_pipeline(s, o.seed, o.cycles, 1.2);
  std::size_t whole = 0, fixes = 0;
  for (const auto& [p, times] : run.tags.at("T1").fixes) {
    ++fixes;
    if (times.t.size() != 12) continue;
    ++whole;
    EXPECT_NEAR(times.t.back() - times.t.front(), last_s, 1e-6);
  }
  std::printf("%zu of %zu fixes with their whole cycle's 12 receptions\n", whole, fixes);
  EXPECT_GT(whole, fixes * 9 / 10);
  // The table's means over all fixes: within 1 % of the closed form (a fix whose cycle record
  // is partial, such as the first heard, has a shorter span).
  const double tol_m = 0.01 * kSpeed_mps * last_s;
  for (const auto& r : rows) {
    SCOPED_TRACE(r.channel + " " + r.direction);
    if (r.direction == "-x") {
      EXPECT_EQ(r.fixes, 0u);   // one-way run
      continue;
    }
    ASSERT_GT(r.fixes, 50u);
    EXPECT_NEAR(r.first_mu_x_m - r.last_mu_x_m, kSpeed_mps * last_s, tol_m);
    EXPECT_NEAR(r.first_mu_x_m - r.mean_mu_x_m, kSpeed_mps * mean_s, tol_m);
    // The tag moves along x only: the references share y.
    EXPECT_NEAR(r.first_mu_y_m, r.last_mu_y_m, 1e-12);
    EXPECT_NEAR(r.first_mu_y_m, r.mean_mu_y_m, 1e-12);
    EXPECT_GT(r.sd_x_m, 0);
  }
  EXPECT_EQ(rows[0].fixes, rows[2].fixes);   // "+x" is "both"
}

}  // namespace
}  // namespace uwb::sim
