// solve::Locator (locator.hpp): noise-free truth, the range model, flush, push order, the
// consistency flag, counters, unknown anchors, tdoa records; EpochCutter against group_epochs;
// the shared solver choice (solver_kind.hpp).
#include "uwb/solve/locator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <tuple>

#include "uwb/core/random.hpp"
#include "uwb/solve/dop.hpp"
#include "uwb/solve/range_tracker.hpp"

namespace uwb::solve {
namespace locator_test {

constexpr double kExact_m = 1e-9;

std::uint64_t announced_seed(std::uint64_t seed) {
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  return seed;
}

// Six anchors of a 12 x 9 x 3 m room at varied heights (a well-posed 3-D geometry).
Site room() {
  Site s;
  const std::vector<std::pair<const char*, Vec3>> a = {
      {"M", {0.3, 0.3, 2.6}},   {"A1", {4.1, 4.5, 0.5}}, {"A2", {7.8, 8.7, 2.6}},
      {"A3", {9.5, 3.0, 1.0}},  {"A4", {0.3, 7.7, 1.2}}, {"A5", {3.9, 0.3, 0.8}}};
  for (const auto& [id, p] : a) {
    Anchor an;
    an.id = id;
    an.p_world = p;
    s.anchors.push_back(an);
  }
  return s;
}

RangeRecord range_of(const std::string& tag, const Anchor& a, const Vec3& p, double t) {
  RangeRecord r;
  r.t = t;
  r.tag = tag;
  r.anchor = a.id;
  r.range_m = (p - a.p_world).norm();
  return r;
}

// One round of ranges of `tag` at `p`: anchors in site order, 5 ms apart from t0.
std::vector<RangeRecord> round_of(const Site& s, const std::string& tag, const Vec3& p, double t0) {
  std::vector<RangeRecord> out;
  for (std::size_t i = 0; i < s.anchors.size(); ++i)
    out.push_back(range_of(tag, s.anchors[i], p, t0 + 0.005 * static_cast<double>(i)));
  return out;
}

std::vector<PositionRecord> push_all(Locator& loc, const std::vector<Record>& recs, bool flush = true) {
  std::vector<PositionRecord> out;
  for (const Record& r : recs) loc.push(r, out);
  if (flush) loc.flush(out);
  return out;
}

Vec3 at(const PositionRecord& p) { return {p.x, p.y, p.z}; }

TEST(SolverKind, NamesRoundTripAndTrackerSharesTheType) {
  for (std::size_t i = 0; i < kSolverKindNames.size(); ++i) {
    const auto k = static_cast<SolverKind>(i);
    EXPECT_EQ(solver_name(k), kSolverKindNames[i]);
    ASSERT_TRUE(parse_solver_kind(kSolverKindNames[i]));
    EXPECT_EQ(*parse_solver_kind(kSolverKindNames[i]), k);
  }
  EXPECT_EQ(parse_solver_kind("linear"), SolverKind::kLinear);
  EXPECT_FALSE(parse_solver_kind("GN"));
  EXPECT_FALSE(parse_solver_kind(""));
  static_assert(std::is_same_v<TrackerSolver, SolverKind>);
  RangeTrackerOptions t;
  LocatorOptions l;
  EXPECT_EQ(t.solver, l.solver);  // one default for both processors
}

TEST(Locator, NoiseFreeRangesGiveTheTagForEverySolver) {
  const Site s = room();
  const Vec3 p(5.2, 3.7, 1.2);
  for (const std::string_view name : kSolverKindNames) {
    SCOPED_TRACE(std::string(name));
    LocatorOptions o;
    o.solver = *parse_solver_kind(name);
    Locator loc(s, o);
    std::vector<Record> recs;
    for (const auto& r : round_of(s, "T", p, 1.0)) recs.emplace_back(r);
    const auto fixes = push_all(loc, recs);
    ASSERT_EQ(fixes.size(), 1u);
    EXPECT_EQ(fixes[0].status, "ok");
    EXPECT_EQ(fixes[0].id, "T");
    EXPECT_NEAR(fixes[0].t, 1.0125, 1e-12);  // mean of the six record times
    EXPECT_LT((at(fixes[0]) - p).norm(), kExact_m);
    EXPECT_EQ(fixes[0].n_used, 6);
    // PDoP of the six anchors at the fix; the covariance is the solver's (not zero).
    std::vector<Vec3> anchors;
    for (const auto& a : s.anchors) anchors.push_back(a.p_world);
    ASSERT_TRUE(fixes[0].pdop);
    EXPECT_NEAR(*fixes[0].pdop, range_dop(anchors, p).pdop, 1e-9);
    EXPECT_GT(fixes[0].cov[0], 0);
    EXPECT_GT(fixes[0].cov[5], 0);
  }
}

TEST(Locator, SiteBiasAndAnchorModelsAreRemovedThroughTheRangeModel) {
  Site s = room();
  s.anchors[1].bias_m = 0.25;
  s.anchors[4].bias_m = -0.1;
  const Vec3 p(2.5, 6.0, 1.4);
  LocatorOptions o;
  // A3 has an affine model (b1 != 0): measured = b0 + (1 + b1) d, inverted by RangeModel.
  model::RangeModel affine;
  affine.bias = {0.04, 0.02};
  o.anchor_models["A3"] = affine;
  Locator loc(s, o);
  std::vector<Record> recs;
  for (auto r : round_of(s, "T", p, 0)) {
    const int k = s.find(r.anchor);
    r.range_m += s.anchors[static_cast<std::size_t>(k)].bias_m.value_or(0);
    if (r.anchor == "A3") r.range_m = affine.bias(r.range_m) + r.range_m;
    recs.emplace_back(r);
  }
  const auto fixes = push_all(loc, recs);
  ASSERT_EQ(fixes.size(), 1u);
  EXPECT_EQ(fixes[0].status, "ok");
  EXPECT_LT((at(fixes[0]) - p).norm(), kExact_m);
}

TEST(Locator, SigmaScalesTheCovarianceAndTheRecordSigmaWins) {
  const Site s = room();
  const Vec3 p(5, 4, 1);
  auto cov_xx = [&](double model_sigma, std::optional<double> record_sigma) {
    LocatorOptions o;
    o.range_model.sigma.s0_m = model_sigma;
    Locator loc(s, o);
    std::vector<Record> recs;
    for (auto r : round_of(s, "T", p, 0)) {
      r.sigma_m = record_sigma;
      recs.emplace_back(r);
    }
    return push_all(loc, recs).at(0).cov[0];
  };
  const double c1 = cov_xx(0.1, std::nullopt);
  EXPECT_NEAR(cov_xx(0.2, std::nullopt) / c1, 4.0, 1e-9);  // cov ~ sigma^2 (eq. (3.13))
  EXPECT_NEAR(cov_xx(0.7, 0.2) / c1, 4.0, 1e-9);           // the record's sigma_m is used
}

TEST(Locator, FlushClosesTheLastEpoch) {
  const Site s = room();
  Locator loc(s, {});
  std::vector<PositionRecord> out;
  const std::vector<Vec3> path = {{2, 2, 1}, {2.1, 2, 1}, {2.2, 2, 1}};
  for (std::size_t k = 0; k < path.size(); ++k)
    for (const auto& r : round_of(s, "T", path[k], 0.1 * static_cast<double>(k))) loc.push(r, out);
  // Each round is closed by the next round's first record; the last one waits for flush.
  ASSERT_EQ(out.size(), 2u);
  EXPECT_LT((at(out[1]) - path[1]).norm(), kExact_m);
  loc.flush(out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_LT((at(out[2]) - path[2]).norm(), kExact_m);
  loc.flush(out);  // nothing left
  EXPECT_EQ(out.size(), 3u);
  EXPECT_EQ(loc.counters().range_epochs, 3u);
}

TEST(Locator, InterleavingOfTagsAndKindsDoesNotChangeTheFixes) {
  const Site s = room();
  std::vector<RangeRecord> a, b;
  for (int k = 0; k < 20; ++k) {
    const double t = 0.1 * k;
    for (const auto& r : round_of(s, "TA", Vec3(2 + 0.05 * k, 3, 1.2), t)) a.push_back(r);
    for (const auto& r : round_of(s, "TB", Vec3(8, 6 - 0.05 * k, 1.0), t + 0.002)) b.push_back(r);
  }
  // Tag after tag, and merged in time order (both time ordered within each tag).
  std::vector<Record> sequential, merged;
  for (const auto& r : a) sequential.emplace_back(r);
  for (const auto& r : b) sequential.emplace_back(r);
  std::vector<RangeRecord> m = a;
  m.insert(m.end(), b.begin(), b.end());
  std::stable_sort(m.begin(), m.end(), [](const auto& x, const auto& y) { return x.t < y.t; });
  for (const auto& r : m) merged.emplace_back(r);
  auto key = [](const PositionRecord& p) { return std::tie(p.id, p.t); };
  auto sorted = [&](std::vector<PositionRecord> v) {
    std::sort(v.begin(), v.end(), [&](const auto& x, const auto& y) { return key(x) < key(y); });
    return v;
  };
  Locator l1(s, {}), l2(s, {});
  const auto f1 = sorted(push_all(l1, sequential)), f2 = sorted(push_all(l2, merged));
  ASSERT_EQ(f1.size(), 40u);
  ASSERT_EQ(f2.size(), f1.size());
  for (std::size_t i = 0; i < f1.size(); ++i) {
    EXPECT_EQ(f1[i].id, f2[i].id);
    EXPECT_EQ(f1[i].t, f2[i].t);  // bit for bit: the same records in the same order per epoch
    EXPECT_EQ(f1[i].x, f2[i].x);
    EXPECT_EQ(f1[i].y, f2[i].y);
    EXPECT_EQ(f1[i].z, f2[i].z);
    EXPECT_EQ(f1[i].cov, f2[i].cov);
  }
  // The batch form gives the same fixes, sorted by time.
  const LocateResult batch = locate_records(s, merged, {});
  EXPECT_EQ(sorted(batch.fixes).size(), f1.size());
  const auto fb = sorted(batch.fixes);
  for (std::size_t i = 0; i < f1.size(); ++i) {
    EXPECT_EQ(fb[i].t, f1[i].t);
    EXPECT_EQ(fb[i].x, f1[i].x);
  }
  EXPECT_TRUE(std::is_sorted(batch.fixes.begin(), batch.fixes.end(),
                             [](const auto& x, const auto& y) { return x.t < y.t; }));
}

TEST(Locator, AnOutlierMakesAPlainFixInconsistentAndTheRobustOneRejectsIt) {
  const Site s = room();
  const Vec3 p(6, 5, 1.3);
  auto rec = round_of(s, "T", p, 0);
  rec[2].range_m += 2.0;  // 20 sigma long (NLoS-like)
  std::vector<Record> recs(rec.begin(), rec.end());
  {
    Locator loc(s, {});  // gn, consistency test at 0.9999
    const auto f = push_all(loc, recs);
    ASSERT_EQ(f.size(), 1u);
    EXPECT_EQ(f[0].status, "inconsistent");
    for (double c : f[0].cov) EXPECT_EQ(c, 0.0);  // not to be used
    EXPECT_EQ(loc.counters().by_status.at("inconsistent"), 1u);
  }
  {
    LocatorOptions o;
    o.consistency_probability = 1;  // no test
    Locator loc(s, o);
    EXPECT_EQ(push_all(loc, recs).at(0).status, "ok");
  }
  {
    LocatorOptions o;
    o.solver = SolverKind::kRobust;
    Locator loc(s, o);
    const auto f = push_all(loc, recs);
    EXPECT_EQ(f.at(0).status, "ok");
    EXPECT_EQ(f[0].n_used, 5);
    EXPECT_LT((at(f[0]) - p).norm(), 1e-6);
  }
  {
    rec[2].range_m -= 2.0 - 0.05;  // half a sigma: consistent
    Locator loc(s, {});
    EXPECT_EQ(push_all(loc, std::vector<Record>(rec.begin(), rec.end())).at(0).status, "ok");
  }
}

TEST(Locator, CountsEpochsStatusesIgnoredUnknownAndLateRecords) {
  const Site s = room();
  Locator loc(s, {});
  std::vector<Record> recs;
  for (const auto& r : round_of(s, "T", Vec3(3, 3, 1), 0)) recs.emplace_back(r);
  recs.emplace_back(TruthRecord{0.01, "T", 3, 3, 1, {}});
  recs.emplace_back(TruthRecord{0.02, "T", 3, 3, 1, {}});
  recs.emplace_back(ImuRecord{});
  RangeRecord ghost = range_of("T", s.anchors[0], Vec3(3, 3, 1), 0.2);
  ghost.anchor = "ZZ";  // not in the site: skipped, and alone it leaves its epoch empty
  recs.emplace_back(ghost);
  RangeRecord late = range_of("T", s.anchors[1], Vec3(3, 3, 1), 0.1);  // older than the ghost
  recs.emplace_back(late);
  const auto f = push_all(loc, recs);
  const LocatorCounters& c = loc.counters();
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].status, "too-few-measurements");
  EXPECT_EQ(c.range_epochs, 2u);
  EXPECT_EQ(c.diff_epochs, 0u);
  EXPECT_EQ(c.fixes, 2u);
  EXPECT_EQ(c.by_status.at("ok"), 1u);
  EXPECT_EQ(c.by_status.at("too-few-measurements"), 1u);
  EXPECT_EQ(c.ignored.at("truth"), 2u);
  EXPECT_EQ(c.ignored.at("imu"), 1u);
  EXPECT_EQ(c.unknown_anchor, 1u);
  EXPECT_EQ(c.late, 1u);
}

TEST(Locator, AnUnknownAnchorIsSkippedAndTheRestStillFix) {
  const Site s = room();
  const Vec3 p(4, 6, 1.1);
  auto rec = round_of(s, "T", p, 0);
  rec[3].anchor = "nowhere";
  rec[3].range_m = 100;  // would wreck the fix if it were used
  Locator loc(s, {});
  const auto f = push_all(loc, std::vector<Record>(rec.begin(), rec.end()));
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].status, "ok");
  EXPECT_EQ(f[0].n_used, 5);
  EXPECT_LT((at(f[0]) - p).norm(), kExact_m);
  EXPECT_EQ(loc.counters().unknown_anchor, 1u);
  // The batch form does the same.
  const LocateResult b = locate_records(s, std::vector<Record>(rec.begin(), rec.end()), {});
  EXPECT_EQ(b.counters.unknown_anchor, 1u);
  EXPECT_LT((at(b.fixes.at(0)) - p).norm(), kExact_m);
}

std::vector<TdoaRecord> diffs_of(const Site& s, const std::string& tag, const Vec3& p, double t0,
                                 std::optional<double> sigma_m) {
  std::vector<TdoaRecord> out;
  const Anchor& ref = s.anchors[0];
  for (std::size_t i = 1; i < s.anchors.size(); ++i) {
    TdoaRecord d;
    d.t = t0 + 0.003 * static_cast<double>(i);
    d.tag = tag;
    d.anchor_a = ref.id;
    d.anchor_b = s.anchors[i].id;
    d.ddiff_m = (p - s.anchors[i].p_world).norm() - (p - ref.p_world).norm();
    d.sigma_m = sigma_m;
    out.push_back(d);
  }
  return out;
}

TEST(Locator, NoiseFreeTdoaGivesTheTagWithAndWithoutRecordSigmas) {
  Site s = room();
  s.anchors[0].bias_m = 0.3;  // biases of both ends cancel as b0_b - b0_a
  s.anchors[2].bias_m = 0.1;
  const Vec3 p(7, 2.5, 1.5);
  for (const std::optional<double> sigma : {std::optional<double>{}, std::optional<double>{0.2}}) {
    for (const SolverKind k : {SolverKind::kLinear, SolverKind::kGaussNewton, SolverKind::kRobust}) {
      SCOPED_TRACE(std::string(solver_name(k)) + (sigma ? " with sigma" : ""));
      LocatorOptions o;
      o.solver = k;
      Locator loc(s, o);
      std::vector<Record> recs;
      for (auto d : diffs_of(s, "T", p, 2.0, sigma)) {
        const double bias = s.find(d.anchor_b) == 2 ? 0.1 : 0.0;
        d.ddiff_m += bias - 0.3;  // measured with the biases of b and of the reference a
        recs.emplace_back(d);
      }
      const auto f = push_all(loc, recs);
      ASSERT_EQ(f.size(), 1u);
      EXPECT_EQ(f[0].status, "ok");
      EXPECT_LT((at(f[0]) - p).norm(), 1e-7);
      EXPECT_TRUE(f[0].pdop);
      EXPECT_EQ(loc.counters().diff_epochs, 1u);
      EXPECT_EQ(loc.counters().range_epochs, 0u);
    }
  }
}

TEST(Locator, RangeAndTdoaEpochsOfOneTagAreCutApart) {
  const Site s = room();
  const Vec3 p(5, 5, 1);
  std::vector<Record> recs;
  for (const auto& r : round_of(s, "T", p, 0)) recs.emplace_back(r);
  for (const auto& d : diffs_of(s, "T", p, 0.001, std::nullopt)) recs.emplace_back(d);
  std::stable_sort(recs.begin(), recs.end(), [](const Record& x, const Record& y) {
    return std::visit([](const auto& r) { return r.t; }, x) < std::visit([](const auto& r) { return r.t; }, y);
  });
  Locator loc(s, {});
  const auto f = push_all(loc, recs);
  ASSERT_EQ(f.size(), 2u);
  for (const auto& x : f) EXPECT_LT((at(x) - p).norm(), 1e-7);
  EXPECT_EQ(loc.counters().range_epochs, 1u);
  EXPECT_EQ(loc.counters().diff_epochs, 1u);
}

TEST(Locator, KnownHeightSolvesTwoD) {
  const Site s = room();
  const Vec3 p(3.3, 4.4, 1.2);
  LocatorOptions o;
  o.solve.dim = 2;
  o.solve.known_height_m = 1.2;
  Locator loc(s, o);
  std::vector<Record> recs;
  for (const auto& r : round_of(s, "T", p, 0)) recs.emplace_back(r);
  const auto f = push_all(loc, recs);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_LT((at(f[0]) - p).norm(), kExact_m);
  EXPECT_EQ(f[0].cov[5], 0.0);  // z is not solved
}

TEST(Locator, OptionsAreValidated) {
  LocatorOptions o;
  o.epochs.sliding = true;
  EXPECT_NE(o.validate().find("epochs.sliding"), std::string::npos);
  o = {};
  o.range_model.sigma.floor_m = 0;
  EXPECT_NE(o.validate().find("range_model.sigma"), std::string::npos);
  o = {};
  o.anchor_models["A1"].bias.b1 = -1;
  EXPECT_NE(o.validate().find("anchor_models[A1].bias"), std::string::npos);
  o = {};
  o.consistency_probability = 0;
  EXPECT_NE(o.validate().find("consistency_probability"), std::string::npos);
  o = {};
  o.solve.dim = 4;
  EXPECT_THROW(Locator(room(), o), std::invalid_argument);
  EXPECT_TRUE(LocatorOptions{}.validate().empty());
}

// EpochCutter against group_epochs on a long stream of a steady period with jittered times and
// dropped records: once the tag's period is known (after its first rounds) they cut the same
// epochs; the first rounds are compared too when no record of them is dropped.
TEST(EpochCutter, CutsTheEpochsOfGroupEpochsOnASteadyStream) {
  Rng rng(announced_seed(20261223));
  const Site s = room();
  std::vector<RangeRecord> recs;
  for (int k = 0; k < 400; ++k)
    for (const std::string tag : {"T1", "T2"}) {
      const double t0 = 0.1 * k + (tag == "T2" ? 0.031 : 0.0);
      for (std::size_t i = 0; i < s.anchors.size(); ++i) {
        if (k >= 3 && rng.uniform() < 0.1) continue;  // 10 % lost after the first rounds
        RangeRecord r = range_of(tag, s.anchors[i], Vec3(5, 5, 1), t0 + 0.005 * static_cast<double>(i));
        r.t += rng.uniform(-5e-4, 5e-4);
        recs.push_back(r);
      }
    }
  std::stable_sort(recs.begin(), recs.end(), [](const auto& x, const auto& y) { return x.t < y.t; });
  for (const Repeats rep : {Repeats::kClose, Repeats::kLatest, Repeats::kAll}) {
    SCOPED_TRACE(static_cast<int>(rep));
    const EpochOptions eo{.window_s = 0.09, .repeats = rep};
    const auto batch = group_epochs<RangeRecord>(recs, eo);
    EpochCutter<RangeRecord> cut(eo);
    std::vector<CutEpoch<RangeRecord>> live;
    for (const auto& r : recs) ASSERT_TRUE(cut.push(r, live));
    EXPECT_EQ(cut.open_epochs(), 2u);
    cut.flush(live);
    EXPECT_EQ(cut.open_epochs(), 0u);
    ASSERT_EQ(live.size(), batch.size());
    // Both in (t_open, tag) order once sorted alike.
    std::stable_sort(live.begin(), live.end(), [](const auto& x, const auto& y) {
      return std::tie(x.t_open, x.tag) < std::tie(y.t_open, y.tag);
    });
    for (std::size_t i = 0; i < batch.size(); ++i) {
      ASSERT_EQ(live[i].tag, batch[i].tag) << i;
      ASSERT_EQ(live[i].records.size(), batch[i].indices.size()) << i;
      for (std::size_t j = 0; j < live[i].records.size(); ++j)
        EXPECT_EQ(live[i].records[j].t, recs[batch[i].indices[j]].t);
      EXPECT_EQ(live[i].t, batch[i].t);
      EXPECT_EQ(live[i].t_last, batch[i].t_last);
    }
  }
}

TEST(EpochCutter, RefusesARecordOlderThanItsTagsPrevious) {
  EpochCutter<RangeRecord> cut;
  std::vector<CutEpoch<RangeRecord>> out;
  RangeRecord r;
  r.tag = "T";
  r.anchor = "A";
  r.t = 1.0;
  EXPECT_TRUE(cut.push(r, out));
  r.t = 0.5;
  EXPECT_FALSE(cut.push(r, out));
  r.tag = "U";  // another tag has its own clock of records
  EXPECT_TRUE(cut.push(r, out));
  EXPECT_TRUE(out.empty());
}

}  // namespace locator_test
}  // namespace uwb::solve
