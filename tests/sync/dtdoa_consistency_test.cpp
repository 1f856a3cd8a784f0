// Covariances of DTDoA fixes that tell the truth (issue 22, part 6): on simulated static tags
// in the thesis lab with the default channel (DWM1001 line-of-sight fit, 0.45 ns stamps), the
// fixes' own covariances match their errors (2-D NEES mean inside its chi-square bounds, few
// outside the 99.7 % ellipse); a cycle with one anchor's stamp corrupted is flagged
// "inconsistent", never passed as "ok"; the NEES arithmetic and the status names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "seed.hpp"
#include "sim_records.hpp"
#include "uwb/core/status.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/simulator.hpp"
#include "uwb/solve/track_error.hpp"
#include "uwb/sync/dtdoa.hpp"
#include "uwb/sync/dtdoa_uncertainty.hpp"

namespace uwb::sync {
namespace {

void print_mc_seed(std::uint64_t seed) { uwb::test::print_seed(seed); }

// The thesis lab's anchors (scenarios/lab-2.5.yaml) with static tags on a grid over the room
// (inside the anchors' footprint and near its edges), channel and jitter as in the demo.
sim::Scenario lab_grid(double duration_s, std::uint64_t seed, const std::string& channel = "hanyang") {
  std::string tags;
  int i = 0;
  for (double x : {1.5, 4.0, 6.5, 9.0})
    for (double y : {1.5, 4.5, 7.5})
      tags += "  - {id: G" + std::to_string(i++) + ", position: [" + std::to_string(x) + ", " + std::to_string(y) +
              ", 1.2]}\n";
  return io::parse_scenario(R"(
name: dtdoa-consistency
duration_s: )" + std::to_string(duration_s) + R"(
seed: )" + std::to_string(seed) + R"(
site: {bounds: {min: [0, 0, 0], max: [12, 9, 3]}}
channel: {preset: )" + channel + R"(}
clock_defaults: {skew_ppm: random, offset_s: random, jitter_s: 0.45e-9}
anchors:
  - {id: M,  role: master, position: [0.300, 0.300, 2.600]}
  - {id: A1, position: [4.135, 4.500, 0.500]}
  - {id: A2, position: [7.753, 8.700, 2.600]}
  - {id: A3, position: [9.500, 2.983, 1.000]}
  - {id: A4, position: [0.300, 7.652, 1.200]}
  - {id: A5, position: [3.926, 0.300, 0.800]}
tags:
)" + tags + R"(protocol: {type: dtdoa, master: M, slot_s: 3e-3, pair_gap_s: 1.1e-3}
outputs: {truth_rate_hz: 1}
)", "dtdoa-consistency.yaml");
}


std::vector<PositionRecord> positions(const sim::Scenario& s, const std::vector<Record>& recs,
                                      const DtdoaOptions& o = {}) {
  DtdoaEngine engine(test_sim::site_of(s), o);
  std::vector<Record> out;
  for (const Record& r : recs) engine.push(r, out);
  engine.flush(out);
  std::vector<PositionRecord> p;
  for (Record& r : out)
    if (auto* x = std::get_if<PositionRecord>(&r)) p.push_back(std::move(*x));
  return p;
}

// Monte Carlo: 12 static tags for 40 s, two seeds. Consecutive fixes of a tag share their
// clock fits' errors (0.5 s windows) and the channel's bias at the tag's place, so the test
// takes one fix per tag every 0.6 s after the fits' first window (about 1200 nearly independent
// samples) and bounds the mean 2-D NEES by the chi-square interval of that many samples
// (two-sided 99.9 %, 2 +- 3.29 sqrt(4 / n): 1.81-2.19 at n = 1200) widened to +-15 % for
// what is left of that correlation (the same tag at the same place with the same anchor fits
// every 0.6 s). Measured: mean 1.96, 0.39 % outside the 99.7 % ellipse. On the code before
// this change the mean was 5.35 and 10.4 % lay outside: the arrival sigma (0.135 m for one
// frame, divided by sqrt 2 for two) counted the two stamps of a frame as one and left out the
// channel, the clock fits and the channel's bias.
TEST(DtdoaConsistency, FixCovarianceMatchesTheErrorsOfStaticTags) {
  std::vector<double> nees, nees_every;
  std::size_t ok = 0, flagged = 0;
  Vec3 sum_e = Vec3::Zero();
  for (const std::uint64_t seed : {31u, 32u}) {
    print_mc_seed(seed);
    const sim::Scenario s = lab_grid(40, seed);
    std::map<std::string, double> next_t;
    for (const PositionRecord& p : positions(s, test_sim::simulate(s))) {
      if (p.status != "ok") {
        ++flagged;
        continue;
      }
      ++ok;
      const Vec3 truth = s.devices[static_cast<std::size_t>(s.find_device(p.id))].trajectory->position(p.t);
      const Vec3 e = Vec3(p.x, p.y, p.z) - truth;
      const double q = solve::position_nees(e, unpack_cov(p.cov), 2);
      nees_every.push_back(q);
      auto [it, fresh] = next_t.try_emplace(p.id, 1.0);
      if (p.t < it->second) continue;
      it->second = p.t + 0.6;
      nees.push_back(q);
      sum_e += e;
    }
  }
  const solve::NeesStats st = solve::nees_stats(nees, 2), all = solve::nees_stats(nees_every, 2);
  const double n = static_cast<double>(st.n);
  const double half = 3.29 * std::sqrt(4.0 / n);
  std::printf("[ nees     ] %zu samples: 2-D NEES mean %.3f (chi-square 99.9 %% interval %.3f-%.3f), %.2f %% outside the "
              "99.7 %% ellipse; every ok fix (%zu): mean %.3f, %.2f %% outside; %zu flagged; mean error %.3f %.3f m\n",
              st.n, st.mean, 2 - half, 2 + half, 100 * st.outside, all.n, all.mean, 100 * all.outside, flagged,
              sum_e.x() / n, sum_e.y() / n);
  ASSERT_GT(st.n, 1000u);
  EXPECT_GT(st.mean, (2 - half) * 0.85);
  EXPECT_LT(st.mean, (2 + half) * 1.15);
  EXPECT_LT(all.outside, 0.01);
  EXPECT_LT(static_cast<double>(flagged), 0.01 * static_cast<double>(ok + flagged));
}

// Each difference's own sigma (the tdoa record's, the two arrivals' variances summed) against
// the thesis-2.5 propagation for this estimator (dtdoa_difference_variance_m2: 0.45 ns on
// every stamp, the fits' windows) and against the differences' sample sigma, with stamp
// jitter only (ideal channel, no bias sigmas): within 10 % of the propagation and 15 % of the
// sample, for every anchor's slot. (The model is per frame and per fit; the propagation
// takes the window's pairs exactly.)
TEST(DtdoaConsistency, DifferenceSigmaIsTheThesisPropagationAndTheSampleSigma) {
  const std::uint64_t seed = 35;
  print_mc_seed(seed);
  const sim::Scenario s = lab_grid(8, seed, "ideal");
  std::vector<Record> recs = test_sim::simulate(s);
  DtdoaOptions o;
  o.sigma_sync_bias_m = 0;
  o.sigma_bias_per_m = 0;
  const Site site = test_sim::site_of(s);
  DtdoaEngine engine(site, o);
  std::vector<Record> out;
  for (const Record& r : recs) engine.push(r, out);
  engine.flush(out);
  struct Acc {
    double sigma = 0, e = 0, e2 = 0;
    int n = 0;
  };
  std::map<std::string, Acc> by_anchor;
  for (const Record& r : out) {
    const auto* d = std::get_if<TdoaRecord>(&r);
    if (!d || d->t < 1.5 || d->anchor_a != "M") continue;  // past the fits' first window
    const Vec3 p = s.devices[static_cast<std::size_t>(s.find_device(d->tag))].trajectory->position(d->t);
    const double truth = (p - site.anchors[static_cast<std::size_t>(site.find(d->anchor_b))].p_world).norm() -
                         (p - site.anchors[static_cast<std::size_t>(site.find("M"))].p_world).norm();
    Acc& a = by_anchor[d->anchor_b];
    a.sigma += *d->sigma_m;
    a.e += d->ddiff_m - truth;
    a.e2 += (d->ddiff_m - truth) * (d->ddiff_m - truth);
    ++a.n;
  }
  ASSERT_EQ(by_anchor.size(), 5u);
  for (const auto& [id, a] : by_anchor) {
    const double mean = a.e / a.n, sample = std::sqrt(a.e2 / a.n - mean * mean), own = a.sigma / a.n;
    const double thesis = std::sqrt(dtdoa_difference_variance_m2(DtdoaEstimatorSpec{}, id[1] - '0'));
    std::printf("[ sigma    ] %s: %d differences, own sigma %.1f mm, propagation %.1f mm, sample %.1f mm\n",
                id.c_str(), a.n, own * 1e3, thesis * 1e3, sample * 1e3);
    EXPECT_NEAR(own / thesis, 1.0, 0.10) << id;
    EXPECT_NEAR(own / sample, 1.0, 0.15) << id;
  }
}

// One anchor's stamps corrupted in every 25th cycle: the RX stamps of A3's frames at the six
// tags of the grid's west half (x <= 4 m, 5-8 m from A3) late by 1.5 m of light (a multipath
// first path, a firmware slip). Solved in 2-D with the tags' known height (three degrees of
// freedom left for the test), the solver still converges, with a residual chi-square far above
// its quantile: such a fix must come out flagged "inconsistent" (or be rejected by the gross
// residual gate), never "ok" with an error outside its own 99.7 % ellipse. (Near A3, where its
// difference alone decides one direction of the fix, the same error moves the fix instead and
// leaves a residual no test can tell from noise: the tags at x = 6.5 and 9 m passed 54 such
// fixes as ok, all outside their ellipses.) Before this change none was flagged.
TEST(DtdoaConsistency, ACorruptedStampGivesAnInconsistentFixNotAnOkOne) {
  const std::uint64_t seed = 33;
  print_mc_seed(seed);
  const sim::Scenario s = lab_grid(12, seed);
  std::vector<Record> recs = test_sim::simulate(s);
  const auto bad_cycle = [](std::int64_t seq) { return seq / 2 > 60 && (seq / 2) % 25 == 0; };
  const auto shift = static_cast<std::int64_t>(std::lround(1.5 / kDwTick_m));
  std::set<std::pair<std::string, std::int64_t>> corrupted;  // (tag, cycle)
  for (Record& r : recs) {
    auto* x = std::get_if<RxRecord>(&r);
    if (!x || x->rx[0] != 'G' || x->rx.size() != 2 || x->rx[1] > '5' || x->tx != "A3" || !bad_cycle(x->seq)) continue;
    x->rx_ticks = sim::wrap40(x->rx_ticks + shift);
    corrupted.insert({x->rx, x->seq / 2});
  }
  ASSERT_GT(corrupted.size(), 100u);
  // A fix is stamped at its cycle's first frame heard, the master's first (seq 2 cycle).
  std::map<std::pair<std::string, double>, std::int64_t> cycle_of;
  for (const Record& r : recs)
    if (const auto* x = std::get_if<RxRecord>(&r); x && x->rx[0] == 'G' && x->tx == "M" && x->seq % 2 == 0)
      cycle_of[{x->rx, x->t}] = x->seq / 2;
  std::size_t bad_ok = 0, bad_ok_outside = 0, bad_flagged = 0, bad_fixes = 0, good_flagged = 0, good = 0;
  double worst_ok_nees = 0;
  const double ellipse = solve::nees_stats(std::vector<double>{}, 2).threshold;  // 99.7 %
  DtdoaOptions o;
  o.solver.dim = 2;
  o.solver.known_height_m = 1.2;
  for (const PositionRecord& p : positions(s, recs, o)) {
    const auto c = cycle_of.find({p.id, p.t});
    ASSERT_NE(c, cycle_of.end()) << p.id << " " << p.t;
    const bool bad = corrupted.contains({p.id, c->second});
    if (bad) {
      ++bad_fixes;
      bad_flagged += p.status == "inconsistent";
      if (p.status != "ok") continue;
      ++bad_ok;
      const Vec3 truth = s.devices[static_cast<std::size_t>(s.find_device(p.id))].trajectory->position(p.t);
      const double q = solve::position_nees(Vec3(p.x, p.y, p.z) - truth, unpack_cov(p.cov), 2);
      worst_ok_nees = std::max(worst_ok_nees, q);
      bad_ok_outside += q > ellipse;
    } else {
      ++good;
      good_flagged += p.status == "inconsistent";
    }
  }
  std::printf("[ flagged  ] %zu corrupted cycles: %zu fixes written, %zu flagged inconsistent, %zu ok (%zu of them "
              "outside their 99.7 %% ellipse, worst NEES %.1f); %zu of %zu clean fixes flagged\n",
              corrupted.size(), bad_fixes, bad_flagged, bad_ok, bad_ok_outside, worst_ok_nees, good_flagged, good);
  EXPECT_EQ(bad_ok_outside, 0u);                    // an ok fix's covariance covers its error
  EXPECT_GT(bad_flagged, 2 * bad_ok);               // flagged, mostly
  EXPECT_GT(bad_flagged, corrupted.size() / 2);     // and not only dropped
  EXPECT_LT(static_cast<double>(good_flagged), 0.01 * static_cast<double>(good));
}

// consistency_alpha = 0 turns the test off: the same corrupted cycles then come out ok or are
// rejected by the gross residual gate, and no fix is flagged.
TEST(DtdoaConsistency, TheTestCanBeTurnedOffAndItsRateIsValidated) {
  const sim::Scenario s = lab_grid(3, 34);
  const std::vector<Record> recs = test_sim::simulate(s);
  DtdoaOptions o;
  o.consistency_alpha = 0;
  for (const PositionRecord& p : positions(s, recs, o)) EXPECT_EQ(p.status, "ok");
  o.consistency_alpha = 1;
  EXPECT_THROW(DtdoaEngine(test_sim::site_of(s), o), std::invalid_argument);
  o.consistency_alpha = -0.1;
  EXPECT_THROW(DtdoaEngine(test_sim::site_of(s), o), std::invalid_argument);
}

TEST(DtdoaConsistency, StatusNamesAndUsability) {
  for (auto st : {SolveStatus::kStalled, SolveStatus::kInconsistent}) {
    SolveStatus back;
    ASSERT_TRUE(parse_status(to_string(st), back));
    EXPECT_EQ(back, st);
    EXPECT_FALSE(usable(st));
  }
  EXPECT_EQ(to_string(SolveStatus::kStalled), "stalled");
  EXPECT_EQ(to_string(SolveStatus::kInconsistent), "inconsistent");
}

// The NEES arithmetic the demo and the trackers score with.
TEST(DtdoaConsistency, NeesOfKnownErrors) {
  Mat3 cov = Mat3::Zero();
  cov.diagonal() << 0.04, 0.01, 0.25;
  const Vec3 e(0.2, -0.1, 1.0);
  EXPECT_NEAR(solve::position_nees(e, cov, 1), 1.0, 1e-12);
  EXPECT_NEAR(solve::position_nees(e, cov, 2), 2.0, 1e-12);
  EXPECT_NEAR(solve::position_nees(e, cov, 3), 6.0, 1e-12);
  EXPECT_TRUE(std::isinf(solve::position_nees(e, Mat3::Zero(), 2)));
  const std::vector<double> v{1, 2, 3, 12};
  const solve::NeesStats st = solve::nees_stats(v, 2);
  EXPECT_NEAR(st.threshold, -2 * std::log(0.003), 1e-9);  // 11.62
  EXPECT_NEAR(st.mean, 4.5, 1e-12);
  EXPECT_NEAR(st.outside, 0.25, 1e-12);
  EXPECT_NEAR(solve::nees_stats(v, 1).threshold, 8.8075, 1e-3);   // chi-square quantiles of 0.997
  EXPECT_NEAR(solve::nees_stats(v, 3).threshold, 13.9314, 1e-3);
}

}  // namespace
}  // namespace uwb::sync
