// The DTDoA tag pipeline (thesis 2.5) on simulated networks: noise-free fixes unbiased to 1 mm,
// their error the stamps' quantisation as the uncertainty model predicts;
// the same fixes from 32-bit stamps; duplicates, stale frames, a tag clock jump and an anchor
// reboot detected and recovered from; with 20 % packet loss and a reboot, availability >= 95 %
// and RMSE <= 1.5 x the clean run.
#include "uwb/sync/dtdoa.hpp"

#include "../../src/sync/dtdoa_internal.hpp"  // detail::TagArena

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>

#include "uwb/core/random.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/simulator.hpp"
#include "uwb/sync/dtdoa_uncertainty.hpp"
#include "sim_records.hpp"

namespace uwb::sync {
namespace {

// The thesis lab (scenarios/lab-2.5.yaml's layout) with static tags at three test points, and
// any more anchors given (lines of the anchors list).
sim::Scenario lab(const std::string& channel, double jitter_s, double duration_s,
                  std::uint64_t seed, double packet_loss = 0, const std::string& more_anchors = "") {
  return io::parse_scenario(R"(
name: dtdoa-test
duration_s: )" + std::to_string(duration_s) + R"(
seed: )" + std::to_string(seed) + R"(
site: {bounds: {min: [0, 0, 0], max: [12, 9, 3]}}
channel: {preset: )" + channel + ", packet_loss: " + std::to_string(packet_loss) + R"(}
clock_defaults: {skew_ppm: random, offset_s: random, jitter_s: )" + std::to_string(jitter_s) + R"(}
anchors:
  - {id: M,  role: master, position: [0.300, 0.300, 2.600]}
  - {id: A1, position: [4.135, 4.500, 0.500]}
  - {id: A2, position: [7.753, 8.700, 2.600]}
  - {id: A3, position: [9.500, 2.983, 1.000]}
  - {id: A4, position: [0.300, 7.652, 1.200]}
  - {id: A5, position: [3.926, 0.300, 0.800]}
)" + more_anchors + R"(tags:
  - {id: P1, position: [3.0, 3.0, 1.2]}
  - {id: P2, position: [6.5, 5.0, 1.5]}
  - {id: P3, position: [8.0, 2.0, 0.9]}
protocol: {type: dtdoa, master: M, slot_s: 3e-3, pair_gap_s: 1.1e-3}
outputs: {truth_rate_hz: 1}
)", "dtdoa-test.yaml");
}

using test_sim::site_of;
using test_sim::simulate;

struct Score {
  std::size_t fixes = 0;
  double rmse = 0, worst = 0;
  double worst_bias = 0;  ///< largest |mean error| over the tags
  DtdoaCounters counters;
};

Score run(const sim::Scenario& s, const std::vector<Record>& recs, DtdoaOptions o = {}) {
  const Site site = site_of(s);
  DtdoaEngine engine(site, o);
  std::vector<Record> out;
  for (const Record& r : recs) engine.push(r, out);
  engine.flush(out);
  Score sc;
  double sum2 = 0;
  std::map<std::string, std::pair<Vec3, int>> bias;
  for (const Record& r : out) {
    const auto* p = std::get_if<PositionRecord>(&r);
    if (!p) continue;
    const Vec3 truth = s.devices[static_cast<std::size_t>(s.find_device(p->id))].trajectory->position(p->t);
    const Vec3 d = Vec3(p->x, p->y, p->z) - truth;
    EXPECT_TRUE(p->pdop && *p->pdop > 0 && *p->pdop < 100) << "pdop";
    sum2 += d.squaredNorm();
    sc.worst = std::max(sc.worst, d.norm());
    auto& [sum, n] = bias.try_emplace(p->id, Vec3::Zero(), 0).first->second;
    sum += d;
    ++n;
    ++sc.fixes;
  }
  for (const auto& [id, b] : bias) sc.worst_bias = std::max(sc.worst_bias, (b.first / b.second).norm());
  sc.rmse = sc.fixes ? std::sqrt(sum2 / static_cast<double>(sc.fixes)) : 0;
  sc.counters = engine.totals();
  return sc;
}

constexpr double kCycle_s = 6 * 3e-3;  // master + 5 slots of 3 ms

// No jitter, an ideal channel: what is left is the DW1000's own 15.65 ps stamp (4.7 mm of
// light, floored: sigma 1.35 mm per stamp, four stamps and two clock fits per difference).
// The fixes are unbiased to 1 mm and each within the quantisation's reach.
// decode_frame reads a relay of exactly the five m_* fields in place and any other payload by
// a pass over its fields: both must give the same frame, and a field missing or renamed must
// clear the relay flags, never leave a stale or default stamp marked as present.
TEST(Dtdoa, DecodeFrameReadsEveryPayloadShapeAlike) {
  RxRecord r;
  r.t = 1.5;
  r.rx = "T1";
  r.tx = "A2";
  r.seq = 41;
  r.tx_ticks = 7;
  r.rx_ticks = 9;
  r.payload = {{"m_rx1", 11}, {"m_rx2", 12}, {"m_seq", 40}, {"m_tx1", 13}, {"m_tx2", 14}};
  const DtdoaFrame canonical = decode_frame(r, 3);
  EXPECT_EQ(canonical.tx, 3);
  EXPECT_EQ(canonical.t, 1.5);
  EXPECT_EQ(canonical.seq, 41);
  EXPECT_EQ(canonical.tx_ticks, 7);
  EXPECT_EQ(canonical.rx_ticks, 9);
  EXPECT_TRUE(canonical.relay && canonical.relay2);
  EXPECT_EQ(canonical.m_seq, 40);
  EXPECT_EQ(canonical.m_tx1, 13);
  EXPECT_EQ(canonical.m_rx1, 11);
  EXPECT_EQ(canonical.m_tx2, 14);
  EXPECT_EQ(canonical.m_rx2, 12);
  const auto same_relay = [](const DtdoaFrame& a, const DtdoaFrame& b) {
    return a.relay == b.relay && a.relay2 == b.relay2 && a.m_seq == b.m_seq && a.m_tx1 == b.m_tx1 &&
           a.m_rx1 == b.m_rx1 && a.m_tx2 == b.m_tx2 && a.m_rx2 == b.m_rx2;
  };
  RxRecord extra = r;  // six fields: the general pass, same relay
  extra.payload.emplace("fp_power", -80);
  EXPECT_TRUE(same_relay(decode_frame(extra, 3), canonical));
  RxRecord one = r;  // only the first master frame relayed
  one.payload.erase("m_tx2");
  one.payload.erase("m_rx2");
  const DtdoaFrame f1 = decode_frame(one, 3);
  EXPECT_TRUE(f1.relay);
  EXPECT_FALSE(f1.relay2);
  RxRecord renamed = r;  // five fields, one of them not a relay field
  renamed.payload.erase("m_seq");
  renamed.payload.emplace("m_sex", 40);
  const DtdoaFrame f2 = decode_frame(renamed, 3);
  EXPECT_FALSE(f2.relay);
  EXPECT_FALSE(f2.relay2);
  RxRecord longer = r;  // a key that starts like one
  longer.payload.erase("m_tx1");
  longer.payload.emplace("m_tx10", 13);
  EXPECT_FALSE(decode_frame(longer, 3).relay);
  RxRecord master = r;  // the master's own frame: no relay (decoded without the general pass)
  master.payload.clear();
  const DtdoaFrame fm = decode_frame(master, 0);
  EXPECT_EQ(fm.tx, 0);
  EXPECT_TRUE(fm.t == canonical.t && fm.seq == canonical.seq && fm.tx_ticks == canonical.tx_ticks &&
              fm.rx_ticks == canonical.rx_ticks);  // the record's own stamps, as above
  EXPECT_TRUE(same_relay(fm, DtdoaFrame{}));        // no relay, every relay field zero
}

TEST(Dtdoa, NoiseFreeFixesWithinOneMillimetre) {
  const sim::Scenario s = lab("ideal", 0, 2, 7);
  // The ideal channel has no bias to weight for (sigma_sync_bias_m's and sigma_bias_per_m's
  // defaults are the DWM1001's; with them these fixes are weighted as if there were one:
  // RMSE 6.1 mm, worst 19.8 mm).
  DtdoaOptions o;
  o.sigma_sync_bias_m = 0;
  o.sigma_bias_per_m = 0;
  const Score sc = run(s, simulate(s), o);
  const double cycles = 3 * std::floor((2 - 1e-3) / kCycle_s);
  std::printf("noise-free: %zu fixes of %.0f cycles, mean error (bias) %.2f mm, RMSE %.2f mm, "
              "worst %.2f mm\n", sc.fixes, cycles, sc.worst_bias * 1e3, sc.rmse * 1e3, sc.worst * 1e3);
  EXPECT_GE(static_cast<double>(sc.fixes), cycles - 3 * 4);  // all but the clock fits' warm-up
  EXPECT_LT(sc.worst_bias, 1e-3);
  EXPECT_LT(sc.rmse, 5e-3);
  EXPECT_LT(sc.worst, 15e-3);
  EXPECT_EQ(sc.counters.rejected_fixes, 0u);
}

// A site of more anchors than a tag holds in its own state (eight) keeps their frames on the
// heap instead: the same pipeline, the same accuracy. Ten anchors, noise-free; every frame a
// tag hears is counted once.
TEST(Dtdoa, ASiteOfMoreAnchorsThanHeldInlineGivesTheSameAccuracy) {
  const sim::Scenario s = lab("ideal", 0, 2, 11, 0, R"(  - {id: A6, position: [11.70, 8.700, 0.600]}
  - {id: A7, position: [11.70, 0.300, 2.400]}
  - {id: A8, position: [6.000, 0.300, 2.800]}
  - {id: A9, position: [0.300, 4.500, 2.800]}
)");
  const std::vector<Record> recs = simulate(s);
  std::size_t at_tags = 0;
  for (const Record& r : recs)
    if (const auto* x = std::get_if<RxRecord>(&r); x && x->rx[0] == 'P') ++at_tags;
  const Score sc = run(s, recs);
  const double cycles = 3 * std::floor((2 - 1e-3) / (10 * 3e-3));
  std::printf("ten anchors, noise-free: %zu fixes of %.0f cycles, bias %.2f mm, RMSE %.2f mm, worst %.2f mm; "
              "%llu frames of %zu records at tags\n", sc.fixes, cycles, sc.worst_bias * 1e3, sc.rmse * 1e3,
              sc.worst * 1e3, static_cast<unsigned long long>(sc.counters.frames), at_tags);
  EXPECT_EQ(sc.counters.frames, at_tags);
  EXPECT_GE(static_cast<double>(sc.fixes), cycles - 3 * 4);
  EXPECT_LT(sc.worst_bias, 1e-3);
  EXPECT_LT(sc.rmse, 5e-3);
  EXPECT_LT(sc.worst, 15e-3);
  EXPECT_EQ(sc.counters.rejected_fixes, 0u);
  EXPECT_GT(sc.counters.differences, 8 * sc.fixes);  // nine differences a fix, most cycles
}

// What the noise-free error above is: the stamps' quantisation, which the pipeline cannot
// remove and the uncertainty model predicts. A floored 15.65 ps stamp has sigma tick / sqrt 12
// (4.5 ps, 1.35 mm of light); propagated through the clock fits and the difference of
// eq. (2.46) (dtdoa_difference_variance_m2), that is the sigma of every anchor's difference
// measured here within 25 %, and each anchor's mean error is below 1 mm. No bound of 1 mm on
// every single fix is possible with these stamps: one tick is 4.7 mm of light.
TEST(Dtdoa, NoiseFreeErrorIsTheStampQuantisationTheModelPredicts) {
  const std::uint64_t seed = 7;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const sim::Scenario s = lab("ideal", 0, 6, seed);
  const Site site = site_of(s);
  DtdoaEngine engine(site, DtdoaOptions{});
  std::vector<Record> out;
  for (const Record& r : simulate(s)) engine.push(r, out);
  engine.flush(out);
  std::map<std::string, std::pair<double, double>> sums;  // anchor b: sum, sum of squares
  std::map<std::string, int> count;
  for (const Record& r : out) {
    const auto* d = std::get_if<TdoaRecord>(&r);
    if (!d || d->t < 1.0) continue;  // past the clock fits' 0.5 s window
    ASSERT_EQ(d->anchor_a, "M");
    const Vec3 p = s.devices[static_cast<std::size_t>(s.find_device(d->tag))].trajectory->position(d->t);
    const double truth = (p - site.anchors[static_cast<std::size_t>(site.find(d->anchor_b))].p_world).norm() -
                         (p - site.anchors[static_cast<std::size_t>(site.find("M"))].p_world).norm();
    const double e = d->ddiff_m - truth;
    auto& [sum, sum2] = sums[d->anchor_b];
    sum += e;
    sum2 += e * e;
    ++count[d->anchor_b];
  }
  DtdoaEstimatorSpec spec;
  spec.sigma_master_s = spec.sigma_anchor_s = spec.sigma_tag_s = kDwTick_s / std::sqrt(12.0);
  ASSERT_EQ(sums.size(), 5u);
  for (const auto& [id, m] : sums) {
    const int n = count[id];
    const int slot = id[1] - '0';  // A1 .. A5 send in slots 1 .. 5
    const double mean = m.first / n, sd = std::sqrt(m.second / n - mean * mean);
    const double model = std::sqrt(dtdoa_difference_variance_m2(spec, slot));
    std::printf("noise-free %s: %d differences, mean %+.2f mm, sigma %.2f mm, model %.2f mm (ratio %.2f)\n",
                id.c_str(), n, mean * 1e3, sd * 1e3, model * 1e3, sd / model);
    EXPECT_GT(n, 3 * 250);
    EXPECT_LT(std::abs(mean), 1e-3) << id;
    EXPECT_NEAR(sd / model, 1.0, 0.25) << id;
  }
}

// The tags of a thread share one scratch solver (dtdoa.cpp): engines with other solver options
// (3-D; 3-D solved to a 1 nm step; 2-D with a known height) fed record by record in turn give
// exactly the fixes each gives alone.
TEST(Dtdoa, TagsWithOtherOptionsShareTheThreadsSolverSafely) {
  const sim::Scenario s = lab("hanyang", 0.45e-9, 2, 12);
  const std::vector<Record> recs = simulate(s);
  const Site site = site_of(s);
  std::vector<DtdoaOptions> opts(3);
  opts[1].solver.step_tolerance_m = 1e-9;
  opts[2].solver.dim = 2;
  opts[2].solver.known_height_m = 1.2;
  const auto positions = [](const std::vector<Record>& out) {
    std::vector<Vec3> p;
    for (const Record& r : out)
      if (const auto* x = std::get_if<PositionRecord>(&r)) p.emplace_back(x->x, x->y, x->z);
    return p;
  };
  std::vector<std::vector<Vec3>> alone;
  for (const DtdoaOptions& o : opts) {
    DtdoaEngine e(site, o);
    std::vector<Record> out;
    for (const Record& r : recs) e.push(r, out);
    e.flush(out);
    alone.push_back(positions(out));
  }
  std::vector<DtdoaEngine> engines;
  for (const DtdoaOptions& o : opts) engines.emplace_back(site, o);
  std::vector<std::vector<Record>> outs(opts.size());
  for (const Record& r : recs)
    for (std::size_t k = 0; k < engines.size(); ++k) engines[k].push(r, outs[k]);
  for (std::size_t k = 0; k < engines.size(); ++k) {
    engines[k].flush(outs[k]);
    const std::vector<Vec3> both = positions(outs[k]);
    ASSERT_GT(alone[k].size(), 200u) << k;
    ASSERT_EQ(alone[k].size(), both.size()) << k;
    for (std::size_t i = 0; i < both.size(); ++i) EXPECT_EQ(alone[k][i], both[i]) << k << " " << i;
  }
  // The 1 nm solves differ from the 0.1 mm ones (so a solver left with the other's options
  // would show), and the 2-D fixes keep the known height.
  double moved = 0;
  for (std::size_t i = 0; i < std::min(alone[0].size(), alone[1].size()); ++i)
    moved = std::max(moved, (alone[0][i] - alone[1][i]).norm());
  EXPECT_GT(moved, 0.0);
  for (const Vec3& p : alone[2]) EXPECT_EQ(p.z(), 1.2);
}

// The same stamps truncated to the 32 bits some firmware puts on air give the same fixes.
TEST(Dtdoa, ThirtyTwoBitStampsGiveTheSameFixes) {
  const sim::Scenario s = lab("ideal", 0, 1, 8);
  std::vector<Record> recs = simulate(s);
  const Score a = run(s, recs);
  for (Record& r : recs)
    if (auto* x = std::get_if<RxRecord>(&r)) {
      x->tx_ticks = sim::wrap32(x->tx_ticks);
      x->rx_ticks = sim::wrap32(x->rx_ticks);
      for (auto& [k, v] : x->payload) v = static_cast<double>(sim::wrap32(static_cast<std::int64_t>(v)));
    }
  DtdoaOptions o;
  o.anchor_sync.bits = o.tag_sync.bits = 32;
  const Score b = run(s, recs, o);
  EXPECT_EQ(a.fixes, b.fixes);
  EXPECT_NEAR(b.rmse, a.rmse, 1e-4);
}

TEST(Dtdoa, DuplicatesStaleAndUnknownSendersAreCountedNotUsed) {
  const sim::Scenario s = lab("ideal", 0, 0.5, 9);
  const std::vector<Record> clean = simulate(s);
  std::vector<Record> messy;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    messy.push_back(clean[i]);
    const auto* x = std::get_if<RxRecord>(&clean[i]);
    if (!x) continue;
    if (i % 17 == 0) messy.push_back(clean[i]);            // duplicated
    if (i % 29 == 0 && i > 400) messy.push_back(clean[i - 300]);  // stale (an old cycle)
    if (i % 31 == 0) {
      RxRecord ghost = *x;
      ghost.tx = "X9";
      messy.push_back(ghost);
    }
  }
  const Score a = run(s, clean), b = run(s, messy);
  EXPECT_EQ(a.fixes, b.fixes);
  EXPECT_NEAR(b.rmse, a.rmse, 1e-9);
  EXPECT_GT(b.counters.duplicates, 0u);
  EXPECT_GT(b.counters.stale, 0u);
  EXPECT_GT(b.counters.unknown_sender, 0u);
}

// Shift a device's clock by `jump` ticks from time t0 on: its own stamps and, for an anchor,
// the master stamps it relays as received (m_rx*).
void jump_clock(std::vector<Record>& recs, const std::string& id, double t0, std::int64_t jump) {
  for (Record& r : recs) {
    auto* x = std::get_if<RxRecord>(&r);
    if (!x || x->t < t0) continue;
    if (x->rx == id) x->rx_ticks = sim::wrap40(x->rx_ticks + jump);
    if (x->tx == id) {
      x->tx_ticks = sim::wrap40(x->tx_ticks + jump);
      for (const char* k : {"m_rx1", "m_rx2"})
        if (auto it = x->payload.find(k); it != x->payload.end())
          it->second = static_cast<double>(sim::wrap40(static_cast<std::int64_t>(it->second) + jump));
    }
  }
}

TEST(Dtdoa, TagClockJumpAndAnchorRebootAreDetectedAndRecovered) {
  const sim::Scenario s = lab("ideal", 0, 3, 10);
  std::vector<Record> recs = simulate(s);
  jump_clock(recs, "P1", 1.0, 123456789);    // the tag's counter jumps
  jump_clock(recs, "A3", 2.0, -987654321);   // an anchor reboots with a new counter
  const Score sc = run(s, recs);
  EXPECT_GE(sc.counters.clock_resets, 2u);
  EXPECT_LT(sc.worst, 0.5);  // no wild fix: the cycle of a jump is lost or still right
  const double cycles = 3 * std::floor((3 - 1e-3) / kCycle_s);
  EXPECT_GE(static_cast<double>(sc.fixes), 0.97 * cycles);
}

TEST(Dtdoa, PacketLossAndARebootKeepAvailabilityAndAccuracy) {
  const std::uint64_t seed = 12;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const double duration = 10;
  const sim::Scenario clean_s = lab("hanyang", 0.45e-9, duration, seed);
  const Score clean = run(clean_s, simulate(clean_s));
  const sim::Scenario lossy_s = lab("hanyang", 0.45e-9, duration, seed, 0.2);
  std::vector<Record> recs = simulate(lossy_s);
  jump_clock(recs, "A2", duration / 2, 555555555);
  const Score lossy = run(lossy_s, recs);
  const double cycles = 3 * std::floor((duration - 1e-3) / kCycle_s);
  const double availability = static_cast<double>(lossy.fixes) / cycles;
  std::printf("clean: %zu fixes, RMSE %.3f m; 20 %% loss + reboot: %zu fixes (availability "
              "%.3f), RMSE %.3f m (x%.2f), resets %llu, rejected %llu\n",
              clean.fixes, clean.rmse, lossy.fixes, availability, lossy.rmse,
              lossy.rmse / clean.rmse, static_cast<unsigned long long>(lossy.counters.clock_resets),
              static_cast<unsigned long long>(lossy.counters.rejected_fixes));
  EXPECT_GE(availability, 0.95);
  EXPECT_LE(lossy.rmse, 1.5 * clean.rmse);
  EXPECT_GE(lossy.counters.clock_resets, 1u);
}

// The fast path (decoded frames in, DtdoaFix out) is the record path without the records: the
// same fixes, bit for bit, and the same differences as the tdoa records.
// A cycle of three differences near a degenerate geometry (seed 12 with 20 % loss: tag P3 at
// 0.3 s) solved to a 1 mm step stops 1.7 m off with a PDoP of 25,000, and its residual, height
// and (covariance-widened) speed gates all pass. max_pdop rejects it: without the gate such a
// fix comes out, with it none above the bound does, and the rejection is counted.
TEST(Dtdoa, ANearDegenerateFixIsRejectedByItsPdop) {
  const std::uint64_t seed = 12;
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  const sim::Scenario s = lab("hanyang", 0.45e-9, 10, seed, 0.2);
  std::vector<Record> recs = simulate(s);
  jump_clock(recs, "A2", 5, 555555555);
  const Site site = site_of(s);
  const auto worst_pdop = [&](double max_pdop, DtdoaCounters& totals) {
    DtdoaOptions o;
    o.solver.step_tolerance_m = 1e-3;
    o.max_pdop = max_pdop;
    DtdoaEngine engine(site, o);
    std::vector<Record> out;
    for (const Record& r : recs) engine.push(r, out);
    engine.flush(out);
    double worst = 0;
    for (const Record& r : out)
      if (const auto* p = std::get_if<PositionRecord>(&r)) worst = std::max(worst, p->pdop.value_or(0));
    totals = engine.totals();
    return worst;
  };
  DtdoaCounters open, gated;
  const double ungated = worst_pdop(std::numeric_limits<double>::infinity(), open);
  const double with_gate = worst_pdop(DtdoaOptions{}.max_pdop, gated);
  std::printf("[ pdop     ] worst PDoP %.0f without the gate (%llu fixes), %.1f with it (%llu fixes, %llu rejected)\n",
              ungated, static_cast<unsigned long long>(open.fixes), with_gate,
              static_cast<unsigned long long>(gated.fixes), static_cast<unsigned long long>(gated.rejected_fixes));
  EXPECT_GT(ungated, 1000.0);
  EXPECT_LT(with_gate, DtdoaOptions{}.max_pdop);
  EXPECT_GT(gated.rejected_fixes, open.rejected_fixes);
  EXPECT_LT(gated.fixes, open.fixes);
  EXPECT_THROW(DtdoaEngine(site, DtdoaOptions{.max_pdop = 0}), std::invalid_argument);
}

TEST(Dtdoa, FastPathGivesTheRecordPathsFixesAndDifferences) {
  const std::uint64_t seed = 21;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const sim::Scenario s = lab("hanyang", 0.45e-9, 3, seed);
  const std::vector<Record> recs = simulate(s);
  const Site site = site_of(s);
  DtdoaEngine engine(site, {});
  std::vector<Record> out;
  for (const Record& r : recs) engine.push(r, out);
  engine.flush(out);
  std::map<std::string, DtdoaTag> tags;
  std::vector<std::pair<std::string, DtdoaFix>> fixes;
  std::vector<std::pair<std::string, DtdoaDifference>> diffs;
  const auto take = [&](const std::string& id, DtdoaTag& tag, DtdoaEvent ev, const DtdoaFix& fix) {
    if (ev == DtdoaEvent::kNone) return;
    for (const DtdoaDifference& d : tag.differences()) diffs.emplace_back(id, d);
    if (ev == DtdoaEvent::kFix) fixes.emplace_back(id, fix);
  };
  for (const Record& r : recs) {
    const auto* rx = std::get_if<RxRecord>(&r);
    if (!rx || site.find(rx->rx) >= 0) continue;
    auto it = tags.try_emplace(rx->rx, rx->rx, site, DtdoaOptions{}).first;
    DtdoaFix fix;
    take(rx->rx, it->second, it->second.push(decode_frame(*rx, site), fix), fix);
  }
  for (auto& [id, tag] : tags) {
    DtdoaFix fix;
    take(id, tag, tag.flush(fix), fix);
  }
  // The engine's output, per tag in order (records of different tags interleave differently).
  std::map<std::string, std::vector<const PositionRecord*>> pos;
  std::map<std::string, std::vector<const TdoaRecord*>> td;
  for (const Record& r : out) {
    if (const auto* p = std::get_if<PositionRecord>(&r)) pos[p->id].push_back(p);
    if (const auto* t = std::get_if<TdoaRecord>(&r)) td[t->tag].push_back(t);
  }
  std::map<std::string, std::size_t> next_pos, next_td;
  ASSERT_GT(fixes.size(), 400u);
  for (const auto& [id, f] : fixes) {
    const std::size_t k = next_pos[id]++;
    ASSERT_LT(k, pos[id].size()) << id;
    const PositionRecord& p = *pos[id][k];
    EXPECT_EQ(p.t, f.t);
    EXPECT_EQ(Vec3(p.x, p.y, p.z), f.p_world);
    EXPECT_EQ(p.cov, pack_cov(f.cov));
    EXPECT_EQ(p.n_used, f.n_used);
    EXPECT_EQ(*p.pdop, f.pdop);
  }
  for (const auto& [id, d] : diffs) {
    const std::size_t k = next_td[id]++;
    ASSERT_LT(k, td[id].size()) << id;
    const TdoaRecord& t = *td[id][k];
    EXPECT_EQ(t.anchor_a, site.anchors[static_cast<std::size_t>(d.anchor_a)].id);
    EXPECT_EQ(t.anchor_b, site.anchors[static_cast<std::size_t>(d.anchor_b)].id);
    EXPECT_EQ(t.ddiff_m, d.ddiff_m);
    EXPECT_EQ(*t.sigma_m, d.sigma_m);
  }
  for (const auto& [id, v] : pos) EXPECT_EQ(next_pos[id], v.size()) << id;
  for (const auto& [id, v] : td) EXPECT_EQ(next_td[id], v.size()) << id;
}

// DtdoaEngine routes each record by its receiver, checking first the receiver that followed
// the last one last time: any order of a broadcast's receivers must give every tag the same
// fixes. The stream as simulated (each broadcast heard by every tag in turn), each broadcast's
// receivers shuffled, and every other broadcast's reversed, with tag P3 first heard after 1 s
// (a route added mid-stream) in all three. (Moving a tag's records past another broadcast does
// change fixes, by centimetres while the fits are young: the tags share the anchors' clock
// fits, and each fit takes a relay from whichever tag hears it first.)
TEST(Dtdoa, EngineRoutesEveryArrivalOrderAlike) {
  const std::uint64_t seed = 23;
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  const sim::Scenario s = lab("hanyang", 0.45e-9, 3, seed);
  std::vector<Record> recs;
  for (const Record& r : simulate(s)) {
    const auto* rx = std::get_if<RxRecord>(&r);
    if (!rx || rx->rx != "P3" || rx->t >= 1.0) recs.push_back(r);
  }
  const Site site = site_of(s);
  using Track = std::map<std::string, std::vector<std::array<double, 4>>>;
  const auto run_engine = [&](const std::vector<Record>& in) {
    DtdoaEngine engine(site, {});
    std::vector<Record> out;
    for (const Record& r : in) engine.push(r, out);
    engine.flush(out);
    Track tr;
    for (const Record& r : out)
      if (const auto* p = std::get_if<PositionRecord>(&r)) tr[p->id].push_back({p->t, p->x, p->y, p->z});
    return tr;
  };
  const auto key = [](const Record& r) {
    const auto* rx = std::get_if<RxRecord>(&r);
    return rx ? rx->tx + "/" + std::to_string(rx->seq) : std::string();
  };
  std::vector<Record> shuffled = recs, reversed = recs;
  uwb::Rng rng(seed);
  bool flip = false;
  for (std::size_t i = 0; i < recs.size();) {  // one broadcast: same sender and seq
    std::size_t j = i + 1;
    while (j < recs.size() && !key(recs[i]).empty() && key(recs[j]) == key(recs[i])) ++j;
    const auto b = static_cast<std::ptrdiff_t>(i), e = static_cast<std::ptrdiff_t>(j);
    rng.shuffle(shuffled.begin() + b, shuffled.begin() + e);
    if (j > i + 1 && (flip = !flip)) std::reverse(reversed.begin() + b, reversed.begin() + e);
    i = j;
  }
  const auto receiver = [](const Record& r) {
    const auto* rx = std::get_if<RxRecord>(&r);
    return rx ? rx->rx : std::string();
  };
  std::size_t moved = 0, flipped = 0;  // receivers no longer where the simulator put them
  for (std::size_t i = 0; i < recs.size(); ++i) {
    moved += receiver(shuffled[i]) != receiver(recs[i]);
    flipped += receiver(reversed[i]) != receiver(recs[i]);
  }
  std::printf("[ route    ] %zu records: %zu receivers moved by the shuffle, %zu by the reversal\n", recs.size(),
              moved, flipped);
  ASSERT_GT(moved, recs.size() / 4);
  ASSERT_GT(flipped, recs.size() / 4);
  const Track a = run_engine(recs), b = run_engine(shuffled), c = run_engine(reversed);
  ASSERT_EQ(a.size(), 3u);
  for (const auto& [id, v] : a) std::printf("[ route    ] %s: %zu fixes\n", id.c_str(), v.size());
  EXPECT_GT(a.at("P1").size(), 150u);
  EXPECT_GT(a.at("P3").size(), 90u);  // heard for two of the three seconds
  EXPECT_LT(a.at("P3").size(), a.at("P1").size());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
}

// A DtdoaEngine keeps its tags' state in its own arena (detail::TagArena), taken in chunks that
// grow from 64 kB: 300 tags of about 3.8 kB span five chunks. Each engine tag must give exactly the fixes a tag
// of its own gives from the same records, at the chunks' first and last tags as at the others;
// and the arena hands out 64-byte aligned slots a fixed stride apart, never overlapping.
TEST(Dtdoa, AnEnginesTagsInItsArenaGiveTheFixesOfTagsOfTheirOwn) {
  const std::uint64_t seed = 29;
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  const sim::Scenario s = lab("hanyang", 0.45e-9, 1.0, seed);
  const Site site = site_of(s);
  const std::vector<Record> recs = simulate(s);
  constexpr int kCopies = 100;  // of each of the three tags
  std::vector<Record> many;
  for (const Record& r : recs) {
    const auto* rx = std::get_if<RxRecord>(&r);
    if (!rx || rx->rx.empty() || rx->rx[0] != 'P') {
      many.push_back(r);
      continue;
    }
    for (int k = 0; k < kCopies; ++k) {
      RxRecord c = *rx;
      c.rx += "_" + std::to_string(k);
      many.emplace_back(std::move(c));
    }
  }
  DtdoaEngine engine(site, {});
  std::vector<Record> out;
  for (const Record& r : many) engine.push(r, out);
  engine.flush(out);
  ASSERT_EQ(engine.tag_count(), 3u * kCopies);
  // A fix as compared: every field but the id.
  using Fix = std::tuple<double, double, double, double, std::vector<double>, std::string, int, std::optional<double>>;
  const auto fix_of = [](const PositionRecord& p) {
    return Fix{p.t, p.x, p.y, p.z, std::vector<double>(p.cov.data(), p.cov.data() + p.cov.size()), p.status, p.n_used, p.pdop};
  };
  std::map<std::string, std::vector<Fix>> own;  // by original tag
  for (const char* id : {"P1", "P2", "P3"}) {
    DtdoaTag tag(id, site, {});
    std::vector<Record> o;
    for (const Record& r : recs)
      if (const auto* rx = std::get_if<RxRecord>(&r); rx && rx->rx == id) tag.push(*rx, o);
    tag.flush(o);
    for (const Record& r : o)
      if (const auto* p = std::get_if<PositionRecord>(&r)) own[id].push_back(fix_of(*p));
    ASSERT_GT(own[id].size(), 40u) << id;
  }
  std::map<std::string, std::vector<Fix>> got;  // by engine tag
  for (const Record& r : out)
    if (const auto* p = std::get_if<PositionRecord>(&r)) got[p->id].push_back(fix_of(*p));
  ASSERT_EQ(got.size(), 3u * kCopies);
  for (const auto& [id, v] : got) ASSERT_EQ(v, own.at(id.substr(0, 2))) << id;

  detail::TagArena arena;
  std::vector<std::uintptr_t> at;
  for (int i = 0; i < 300; ++i) at.push_back(reinterpret_cast<std::uintptr_t>(arena.take(3000)));
  int jumps = 0;  // to a new chunk
  for (std::size_t i = 0; i < at.size(); ++i) {
    ASSERT_EQ(at[i] % 64, 0u) << i;
    if (i > 0 && at[i] - at[i - 1] != 3008) ++jumps;
    for (std::size_t j = 0; j < i; ++j) ASSERT_TRUE(at[i] >= at[j] + 3008 || at[j] >= at[i] + 3008) << i << " " << j;
  }
  // 64 kB holds 21 slots, 128 kB 43, 256 kB 87, 512 kB 174: the 300th is in the fourth chunk.
  EXPECT_EQ(jumps, 3);
  EXPECT_EQ(arena.chunk_bytes(), (std::size_t{64} + 128 + 256 + 512) << 10);
}

// A warm start from the last fix can land in the wrong basin (in 3-D under this array, the
// mirror branch below the floor). Those cycles are solved again from the closed form. Many
// static tags in 3-D with the hanyang channel, over six seeds: such cycles are rare (seed 24
// holds one), so a broken restart shows as no cold start at all; and no seed loses more than
// 0.5 % of its fixes to the gates. (Seeds 1-6 until the fixes were weighted with the channel's
// bias (DtdoaOptions::sigma_sync_bias_m, sigma_bias_per_m): seed 4's one cycle in A4's corner
// then stays in the right basin, and seeds 1-23 have none.)
TEST(Dtdoa, AWarmStartInTheWrongBasinIsRetriedFromTheClosedForm) {
  std::uint64_t cold = 0;
  for (std::uint64_t seed = 19; seed <= 24; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    sim::Scenario s = lab("hanyang", 0.45e-9, 2, seed);
    sim::Rng rng(seed, "tags");
    for (int i = 0; i < 40; ++i) {
      sim::Device d = s.devices[static_cast<std::size_t>(s.find_device("P1"))];
      d.id = std::string("Q").append(std::to_string(i));
      const double x = rng.uniform(1, 11), y = rng.uniform(1, 8), z = rng.uniform(0.8, 2);
      d.trajectory = sim::make_static(Vec3(x, y, z));
      s.devices.push_back(d);
    }
    const Score sc = run(s, simulate(s));
    std::printf("seed %llu, 43 tags, 3-D: %zu fixes, %llu cold starts, %llu rejected, RMSE %.3f m\n",
                static_cast<unsigned long long>(seed), sc.fixes,
                static_cast<unsigned long long>(sc.counters.cold_starts),
                static_cast<unsigned long long>(sc.counters.rejected_fixes), sc.rmse);
    EXPECT_LE(sc.counters.rejected_fixes, sc.fixes / 200);
    cold += sc.counters.cold_starts;
  }
  EXPECT_GE(cold, 1u);
}

// The tracking filter (options track): on tags walking a figure-8, a line and a Z at 1-1.2 m/s in
// 2-D with the hanyang channel it lowers the RMSE against the raw fixes of the same records
// (0.049 -> 0.036 m: the random part goes, the channel's range bias, about 0.05 m here, stays;
// with q from 0.3 to 10 the figure is the same), and its gate is rarely hit.
TEST(Dtdoa, TrackingFilterLowersTheErrorOfWalkingTags) {
  const std::uint64_t seed = 41;
  SCOPED_TRACE("seed " + std::to_string(seed));
  sim::Scenario s = lab("hanyang", 0.45e-9, 10, seed);
  s.devices[static_cast<std::size_t>(s.find_device("P1"))].trajectory =
      sim::make_figure8(Vec3(6, 4.5, 1.2), 3.5, 2.5, 20);
  s.devices[static_cast<std::size_t>(s.find_device("P2"))].trajectory =
      sim::make_line(Vec3(2, 2, 1.2), Vec3(10, 7, 1.2), 1.0, true);
  s.devices[static_cast<std::size_t>(s.find_device("P3"))].trajectory =
      sim::make_zshape(Vec3(6, 4.5, 1.2), 4, 3, 1.2);
  const std::vector<Record> recs = simulate(s);
  DtdoaOptions raw;
  raw.solver.dim = 2;
  raw.solver.known_height_m = 1.2;
  raw.solver.step_tolerance_m = 1e-5;
  DtdoaOptions tracked = raw;
  tracked.track.enabled = true;
  const Score a = run(s, recs, raw), b = run(s, recs, tracked);
  std::printf("2-D, walking tags: raw fixes RMSE %.3f m, tracked %.3f m (%zu fixes; gated %llu, re-opened %llu)\n",
              a.rmse, b.rmse, b.fixes, static_cast<unsigned long long>(b.counters.track_gated),
              static_cast<unsigned long long>(b.counters.track_reopened));
  EXPECT_EQ(a.fixes, b.fixes);
  EXPECT_LT(b.rmse, 0.9 * a.rmse);
  EXPECT_LT(static_cast<double>(b.counters.track_gated), 0.01 * static_cast<double>(b.fixes));
}

}  // namespace
}  // namespace uwb::sync
