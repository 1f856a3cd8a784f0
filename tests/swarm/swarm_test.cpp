// Tests of uwb::swarm (thesis 3.3): roles and the swap rule, the infrastructure estimate, the
// ground entity's DTDoA fix, missions, the Table 3.5 trial runners and the figure-8 run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "seed.hpp"
#include "uwb/core/check.hpp"
#include "uwb/swarm/figure8.hpp"
#include "uwb/swarm/ground_fix.hpp"
#include "uwb/swarm/infrastructure.hpp"
#include "uwb/swarm/mission.hpp"
#include "uwb/swarm/roles.hpp"
#include "uwb/swarm/table35.hpp"

namespace uwb::swarm {
namespace {

constexpr double kExact_m = 1e-9;

MatX true_planar_ranges(const relative::Points<2>& p) {
  MatX r(p.cols(), p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    for (Eigen::Index j = 0; j < p.cols(); ++j) r(i, j) = (p.col(i) - p.col(j)).norm();
  return r;
}

MissionOptions noise_free() {
  MissionOptions m;
  m.range_sigma_m = 0;
  m.estimator.sigma_rho_m = 0.1;
  m.estimator.majorization.delta = 1e-12;
  return m;
}

// ---- roles ----------------------------------------------------------------------------------
TEST(Roles, SplitAndValidate) {
  const Roles r = split_roles(6, 3);
  EXPECT_TRUE(r.validate().empty());
  EXPECT_FALSE(r.moving(0));
  EXPECT_TRUE(r.moving(5));
  Roles bad = r;
  bad.group.assign(6, 0);
  EXPECT_EQ(bad.validate(), "group: both groups must be non-empty");
  bad = r;
  bad.group[2] = 3;
  EXPECT_EQ(bad.validate(), "group: entries must be 0 or 1");
  EXPECT_THROW(split_roles(6, 6), PreconditionError);
  RoleOptions o;
  o.max_separation_m = 0;
  EXPECT_EQ(o.validate(), "max_separation_m: must be finite and > 0");
}

TEST(Roles, SwapTriggersStrictlyBeyondTheBound) {
  Roles r = split_roles(4, 2);
  relative::Points<2> p(2, 4);
  p << 0, 0, 10, 10,  //
      -1, 1, -1, 1;
  RoleOptions o;
  o.max_separation_m = 10;
  EXPECT_DOUBLE_EQ(group_separation_m(p, r), 10);
  EXPECT_FALSE(update_roles(r, p, o));  // exactly at the bound: no swap
  EXPECT_EQ(r.hovering_group, 0);
  p(0, 2) = p(0, 3) = 10.001;
  EXPECT_TRUE(update_roles(r, p, o));
  EXPECT_EQ(r.hovering_group, 1);
  EXPECT_EQ(r.swaps, 1);
  EXPECT_TRUE(r.moving(0));
  EXPECT_FALSE(r.moving(3));
}

TEST(Roles, MissionSwapsAtTheFirstEpochBeyondTheBound) {
  // Default geometry: group 1's centroid starts 40/3 m ahead in x and 5 m off in y; the
  // separation sqrt(dx^2 + 25) first exceeds 20 m at dx = 40/3 + 7 m, i.e. epoch 7.
  Mission m(noise_free(), 1);
  for (int l = 1; l <= 6; ++l) {
    EXPECT_FALSE(m.step().swapped) << "epoch " << l;
    EXPECT_LE(group_separation_m(m.current().estimate, m.current().roles), 20);
  }
  EXPECT_TRUE(m.step().swapped);
  EXPECT_EQ(m.current().epoch, 7);
  EXPECT_GT(group_separation_m(m.current().estimate, m.current().roles), 20);
  EXPECT_TRUE(m.step().roles.moving(0));  // epoch 8: group 0 moves
  EXPECT_FALSE(m.current().roles.moving(3));
}

// ---- infrastructure ------------------------------------------------------------------------
TEST(Infrastructure, NoiseFreeMdsIsExactAfterGaugeRemoval) {
  const relative::Points<2> p = default_start_p();
  // A rotated, flipped, shifted reference is not needed: MDS's own gauge is arbitrary, so
  // recovering p to 1e-9 shows rotation, flip and translation are removed.
  const InitialEstimate x0 = initial_infrastructure(true_planar_ranges(p), p);
  ASSERT_EQ(x0.status, SolveStatus::kOk);
  EXPECT_LT((x0.p - p).cwiseAbs().maxCoeff(), kExact_m);
  EXPECT_LT(x0.align_rms_m, kExact_m);
}

TEST(Infrastructure, PlanarRangesRemoveKnownHeights) {
  MatX r(2, 2);
  r << 0, 5, 5, 0;
  VecX h(2);
  h << 10, 13;
  const MatX pl = planar_ranges(r, h);
  EXPECT_NEAR(pl(0, 1), 4, 1e-12);
  EXPECT_EQ(pl(0, 0), 0);
}

TEST(Infrastructure, NoiseFreeMajorizationKeepsTruthAndHoveringFixed) {
  const relative::Points<2> p = default_start_p();
  relative::Points<2> prior = p;
  prior(0, 4) += 0.7;  // a moving UAV's prior off by 0.7 m
  prior(1, 5) -= 0.4;
  prior(0, 1) += 0.3;  // a hovering UAV's prior off: it must stay where its prior is
  InfrastructureOptions o;
  o.gamma_moving = 0;  // without the prior's pull the ranges alone decide
  o.majorization.delta = 1e-14;
  o.majorization.max_iterations = 5000;
  const Roles roles = split_roles(6, 3);
  relative::Points<2> exact_prior = p;
  exact_prior.col(4) = prior.col(4);
  exact_prior.col(5) = prior.col(5);
  const auto r = update_infrastructure(true_planar_ranges(p), exact_prior, roles, o);
  ASSERT_TRUE(usable(r.status)) << to_string(r.status);
  EXPECT_LT((r.points - p).cwiseAbs().maxCoeff(), 1e-6);
  const auto r2 = update_infrastructure(true_planar_ranges(p), prior, roles, o);
  EXPECT_EQ(r2.points.col(1), prior.col(1));  // hovering: not updated (thesis 3.3.2)
}

TEST(Infrastructure, OptionValidationNamesTheField) {
  InfrastructureOptions o;
  o.sigma_rho_m = 0;
  EXPECT_EQ(o.validate(), "sigma_rho_m: must be finite and > 0");
  o = {};
  o.gamma_moving = -1;
  EXPECT_EQ(o.validate(), "gamma_moving: must be finite and >= 0");
  o = {};
  o.majorization.max_iterations = 0;
  EXPECT_EQ(o.validate(), "majorization.max_iterations: must be >= 1");
  MissionOptions m;
  m.hovering = 6;
  EXPECT_EQ(m.validate(), "hovering: must be in [1, q - 1]");
  m = {};
  m.height_m = VecX::Zero(5);
  EXPECT_EQ(m.validate(), "height_m: must have one entry per UAV");
  m = {};
  m.dt_s = 0;
  EXPECT_EQ(m.validate(), "dt_s: must be finite and > 0");
  m = {};
  m.estimator.gamma_hovering = NAN;
  EXPECT_EQ(m.validate(), "estimator.gamma_hovering: must be finite and >= 0");
  EXPECT_THROW(Mission(m, 1), PreconditionError);
}

// ---- ground fix -----------------------------------------------------------------------------
std::vector<Vec3> uavs3(const relative::Points<2>& p, const VecX& h) {
  std::vector<Vec3> u;
  for (Eigen::Index i = 0; i < p.cols(); ++i) u.emplace_back(p(0, i), p(1, i), h(i));
  return u;
}

TEST(GroundFix, NoiseFreeIsExact) {
  const auto u = uavs3(default_start_p(), default_height_m());
  for (const Vec2& t : {Vec2(5, 2.5), Vec2(-3, 7), Vec2(14, -8), Vec2(30, 4)}) {
    const Vec3 p(t.x(), t.y(), 0);
    const GroundFix f = locate_ground(u, ground_ddiff(u, p, 0));
    ASSERT_EQ(f.status, SolveStatus::kOk) << t.transpose();
    EXPECT_LT((f.p - t).norm(), kExact_m) << t.transpose();
  }
}

TEST(GroundFix, BadInputIsAStatus) {
  const auto u = uavs3(default_start_p(), default_height_m());
  EXPECT_EQ(locate_ground(u, VecX::Zero(5)).status, SolveStatus::kInvalidInput);
  GroundFixOptions o;
  o.toa_sigma_m = -1;
  EXPECT_EQ(o.validate(), "toa_sigma_m: must be finite and > 0");
  EXPECT_EQ(locate_ground(u, VecX::Zero(6), o).status, SolveStatus::kInvalidInput);
  o = {};
  o.reference = 9;
  EXPECT_EQ(locate_ground(u, VecX::Zero(6), o).status, SolveStatus::kInvalidInput);
}

// The per-UAV arrival sigma of the default DTDoA spec (0.45 ns stamps, the default protocol),
// five slots: sqrt(mean_k var_k / 2) of sync::dtdoa_difference_variance_m2 (ground_fix.hpp), and
// the figure docs/swarm.md and `uwbkit swarm` print, 0.1352 m. The reference value 0.135161 m was
// measured once; 1e-6 m is far below what a change of the spec's defaults or of the variance
// model moves it by (0.46 ns on every clock instead of 0.45: 0.138165 m, 3 mm more) and far
// above rounding.
TEST(GroundFix, DtdoaSigmaOfTheDefaultSpecIsItsReferenceValue) {
  const sync::DtdoaEstimatorSpec spec{};
  const double s = dtdoa_toa_sigma_m(spec, 5);
  std::printf("DTDoA model toa sigma: %.6f m\n", s);
  double mean_var = 0;
  for (int k = 1; k <= 5; ++k) mean_var += sync::dtdoa_difference_variance_m2(spec, k) / 5;
  EXPECT_NEAR(s, std::sqrt(mean_var / 2), 1e-12);
  EXPECT_NEAR(s, 0.135161, 1e-6);
}

// ---- missions and Monte Carlo ---------------------------------------------------------------
TEST(Mission, NoiseFreeTracksTruthExactlyThroughSwaps) {
  Mission m(noise_free(), 3);
  ASSERT_EQ(m.current().status, SolveStatus::kOk);
  EXPECT_LT((m.current().estimate - m.current().truth).cwiseAbs().maxCoeff(), kExact_m);
  for (int l = 0; l < 60; ++l) {
    const MissionEpoch& e = m.step();
    ASSERT_TRUE(usable(e.status)) << "epoch " << e.epoch;
    ASSERT_LT((e.estimate - e.truth).cwiseAbs().maxCoeff(), kExact_m) << "epoch " << e.epoch;
  }
  EXPECT_EQ(m.current().roles.swaps, 2);  // at l = 7 and l = 47
  const GroundFix f =
      locate_ground(m.broadcast_3d(), ground_ddiff(m.truth_3d(), Vec3(42, 3, 0), 0));
  EXPECT_LT((f.p - Vec2(42, 3)).norm(), kExact_m);
}

// The WAY start of [187]: UAV 0 flies two legs with a known left turn while the others hover;
// from ranges only, every UAV is mapped in UAV 0's frame and the mission continues from there.
TEST(Mission, WayStartMapsTheSwarmFromRangesOnly) {
  MissionOptions o = noise_free();
  o.way_start = true;
  Mission m(o, 3);
  ASSERT_EQ(m.current().status, SolveStatus::kOk);
  EXPECT_EQ(m.current().way_epochs, 3);
  EXPECT_LT((m.current().estimate - m.current().truth).cwiseAbs().maxCoeff(), 1e-6);
  for (int l = 0; l < 20; ++l) ASSERT_TRUE(usable(m.step().status));
  EXPECT_LT((m.current().estimate - m.current().truth).cwiseAbs().maxCoeff(), 1e-6);

  // With ranging noise the WAY start is as good as its one turn: seeded, sigma 0.1 m.
  const std::uint64_t seed = 17;
  uwb::test::print_seed(seed);
  o.range_sigma_m = 0.1;
  double worst = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    Mission n(o, mix_seed(seed, k));
    ASSERT_TRUE(usable(n.current().status));
    worst = std::max(worst, (n.current().estimate - n.current().truth).colwise().norm().maxCoeff());
  }
  std::printf("WAY start, sigma 0.1 m, 20 runs: worst UAV error %.3f m\n", worst);
  EXPECT_LT(worst, 1.0);
  o.way_rounds = 0;
  EXPECT_EQ(o.validate(), "way_rounds: must be >= 1");
}

TEST(MonteCarlo, InfraErrorZeroNoiseIsExactAndBiasShifts) {
  InfraErrorScenario sc;
  sc.sigma_eta_m = 0;
  sc.fix.toa_sigma_m = 1e-12;
  for (const GroundTrial& t : run_infra_error_trials(sc, 5, 0, 3))
    EXPECT_LT(t.error_m.norm(), 1e-6);
  // A common shift of every UAV shifts the fix by the same amount (the differences are
  // translation invariant).
  sc.mu_eta_m = 0.5;
  for (const GroundTrial& t : run_infra_error_trials(sc, 5, 0, 3))
    EXPECT_LT((t.error_m - Vec2(0.5, 0.5)).norm(), 1e-6);
}

TEST(MonteCarlo, DeterministicPerSeedAndIndependentOfChunks) {
  const std::uint64_t seed = 20261216;
  uwb::test::print_seed(seed);
  InfraErrorScenario a;
  a.sigma_eta_m = 0.3;
  const auto all = run_infra_error_trials(a, seed, 0, 20);
  const auto tail = run_infra_error_trials(a, seed, 12, 8);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(all[12 + k].error_m, tail[k].error_m);
  EXPECT_NE(run_infra_error_trials(a, seed + 1, 0, 1)[0].error_m, all[0].error_m);
  RangingScenario b;
  b.mission.range_sigma_m = 0.1;
  b.epochs = 15;
  const auto r1 = run_ranging_trials(b, seed, 0, 4);
  const auto r2 = run_ranging_trials(b, seed, 2, 2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(r1[2 + k].ground.error_m, r2[k].ground.error_m);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(r1[2 + k].uav_error_m[i], r2[k].uav_error_m[i]);
  }
  EXPECT_EQ(r1[0].swaps, 1);
}

TEST(MonteCarlo, InfraErrorSpreadGrowsWithSigma) {
  const std::uint64_t seed = 11;
  uwb::test::print_seed(seed);
  InfraErrorScenario sc;
  double prev = 0;
  for (double s : {0.1, 0.3, 0.7}) {
    sc.sigma_eta_m = s;
    std::vector<Vec2> e;
    for (const GroundTrial& t : run_infra_error_trials(sc, seed, 0, 400))
      if (t.usable()) e.push_back(t.error_m);
    const AxisStats st = axis_stats(e);
    std::printf("sigma_eta %.1f: sd %.3f %.3f\n", s, st.sd_m.x(), st.sd_m.y());
    EXPECT_GT(st.sd_m.norm(), prev);
    EXPECT_GT(st.sd_m.norm(), 0.5 * s);  // of the order of sigma_eta (thesis: ~linear)
    EXPECT_LT(st.sd_m.norm(), 4 * s);
    prev = st.sd_m.norm();
  }
}

TEST(MonteCarlo, ScenarioValidation) {
  InfraErrorScenario a;
  a.sigma_eta_m = -1;
  EXPECT_EQ(a.validate(), "sigma_eta_m: must be finite and >= 0");
  a = {};
  a.fix.reference = 6;
  EXPECT_EQ(a.validate(), "fix.reference: must be < q");
  RangingScenario b;
  b.epochs = 0;
  EXPECT_EQ(b.validate(), "epochs: must be >= 1");
  b = {};
  b.mission.range_sigma_m = -0.1;
  EXPECT_EQ(b.validate(), "mission.range_sigma_m: must be finite and >= 0");
  Figure8Options f;
  f.runs = 0;
  EXPECT_EQ(f.validate(), "runs: must be >= 1");
  f = {};
  f.period_s = 0;
  EXPECT_EQ(f.validate(), "period_s: must be > 0");
}

TEST(Figure8, NoiseFreeFixesAreExactAndRunsAreSeeded) {
  Figure8Options o;
  o.mission = noise_free();
  o.fix.toa_sigma_m = 1e-12;
  o.epochs = 30;
  const auto run = run_figure8(o, 9, 0);
  ASSERT_EQ(run.size(), 31u);
  for (const Figure8Epoch& e : run) {
    ASSERT_TRUE(usable(e.status));
    EXPECT_LT(e.error().norm(), 1e-6) << "epoch " << e.epoch;
  }
  EXPECT_EQ(run.back().swaps, 1);
  Figure8Options n;
  n.epochs = 10;
  const auto a = run_figure8(n, 9, 3), b = run_figure8(n, 9, 3), c = run_figure8(n, 9, 4);
  EXPECT_EQ(a.back().estimate, b.back().estimate);
  EXPECT_NE(a.back().estimate, c.back().estimate);
  // The 8 returns to its centre after a period, which advances at half the group speed.
  EXPECT_LT((figure8_position(n, 50) - figure8_position(n, 0) - Vec2(25, 0)).norm(), 1e-9);
}

}  // namespace
}  // namespace uwb::swarm
