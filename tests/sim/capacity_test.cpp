// Capacity laws of the three access schemes (uwb/sim/capacity.hpp) in closed form, the schedules
// derived from the airtimes, the saturation points against the laws they invert, the counters on
// hand-made receptions, and the scalability table (uwb/sim/scalability.hpp): simulated rows on
// their laws where the schedule is deterministic, the grid and NaN conventions of the rows.
#include "uwb/sim/capacity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "uwb/core/constants.hpp"
#include "uwb/sim/scalability.hpp"

namespace uwb::sim {
namespace {

constexpr double kLawTol = 1e-12;   // relative: the laws are a few flops

CapacityOptions lab_capacity() {
  CapacityOptions o;
  o.master = "M";
  o.anchors = {"A1", "A2", "A3", "A4", "A5"};
  o.max_flight_m = std::hypot(12.0, 9.0, 3.0);
  return o;
}

TEST(Capacity, LabScheduleFromTheAirtimes) {
  const CapacityOptions o = lab_capacity();
  const CapacitySetup s = make_capacity_setup(o);
  EXPECT_EQ(s.receivers, 6);
  EXPECT_DOUBLE_EQ(s.dtdoa_air_s, frame_airtime_s(o.phy, 32));
  // At 6.8 Mb/s the thesis's 3 ms / 1.1 ms hold frames of ~0.2 ms: not widened.
  EXPECT_DOUBLE_EQ(s.dtdoa.slot_s, 3e-3);
  EXPECT_DOUBLE_EQ(s.dtdoa.pair_gap_s, 1.1e-3);
  EXPECT_DOUBLE_EQ(s.dtdoa_cycle_s, 6 * 3e-3);
  EXPECT_EQ(s.dtdoa.master, "M");
  EXPECT_EQ(s.dtdoa.order.size(), 5u);
  // TWR slot: SHR + 2 replies + final + two flights + guard, rounded up to whole microseconds.
  const double exchange_s = shr_s(o.phy) + 2 * 300e-6 + frame_airtime_s(o.phy, 24) +
                            2 * o.max_flight_m / kSpeedOfLight_mps + 20e-6;
  EXPECT_NEAR(s.twr.slot_s, std::ceil(exchange_s * 1e6) * 1e-6, 1e-15);
  EXPECT_GE(s.twr.slot_s, exchange_s);
  EXPECT_LT(s.twr.slot_s, exchange_s + 1e-6);
  EXPECT_DOUBLE_EQ(s.twr.reply_s, 300e-6);
  EXPECT_FALSE(s.twr.emit_twr);
  EXPECT_TRUE(s.twr.emit_range);
  EXPECT_TRUE(s.utdoa.poisson);
  EXPECT_DOUBLE_EQ(s.blink_air_s, frame_airtime_s(o.phy, 12));
}

TEST(Capacity, SlowPhyWidensTheSchedule) {
  CapacityOptions o = lab_capacity();
  o.phy.data_rate = DataRate::k110k;
  o.phy.preamble_symbols = 1024;
  const CapacitySetup s = make_capacity_setup(o);
  // A 32-byte frame at 110 kb/s is ~3.5 ms: the 1.1 ms pair gap and 3 ms slot cannot hold it.
  ASSERT_GT(s.dtdoa_air_s, 1.1e-3);
  EXPECT_DOUBLE_EQ(s.dtdoa.pair_gap_s, s.dtdoa_air_s + o.guard_s);
  EXPECT_DOUBLE_EQ(s.dtdoa.slot_s, s.dtdoa.pair_gap_s + s.dtdoa_air_s + o.guard_s);
  EXPECT_DOUBLE_EQ(s.dtdoa_cycle_s, 6 * s.dtdoa.slot_s);
  // A reply waits for the longer of poll and response to end.
  EXPECT_DOUBLE_EQ(s.twr.reply_s, std::max(s.poll_air_s, s.resp_air_s) + o.guard_s);
}

TEST(Capacity, LawsInClosedForm) {
  const CapacitySetup s = make_capacity_setup(lab_capacity());
  const double r = s.blink_rate_hz, tb = s.blink_air_s;
  for (double n : {1.0, 3.0, 100.0, 1e4}) {
    SCOPED_TRACE(n);
    EXPECT_NEAR(analytic_rate_hz(s, AccessScheme::kDtdoa, n), 1 / s.dtdoa_cycle_s, kLawTol);
    EXPECT_NEAR(analytic_occupancy(s, AccessScheme::kDtdoa, n), 12 * s.dtdoa_air_s / s.dtdoa_cycle_s,
                kLawTol);
    EXPECT_NEAR(offered_load(s, n), n * r * tb, kLawTol * n);
    EXPECT_NEAR(analytic_rate_hz(s, AccessScheme::kUtdoa, n), r * std::exp(-2 * (n - 1) * r * tb),
                kLawTol * r);
    EXPECT_NEAR(analytic_occupancy(s, AccessScheme::kUtdoa, n), n * r * tb, kLawTol * n);
    EXPECT_NEAR(analytic_rate_hz(s, AccessScheme::kTwr, n) * n * 6 * s.twr.slot_s, 1, kLawTol);
    EXPECT_NEAR(analytic_occupancy(s, AccessScheme::kTwr, n),
                (s.poll_air_s + s.resp_air_s + s.final_air_s) / s.twr.slot_s, kLawTol);
  }
  // A lone tag never collides: its useful rate is the blink rate.
  EXPECT_DOUBLE_EQ(analytic_rate_hz(s, AccessScheme::kUtdoa, 1), r);
}

TEST(Capacity, SaturationInvertsTheLaws) {
  const CapacitySetup s = make_capacity_setup(lab_capacity());
  const Saturation z = saturation(s);
  EXPECT_NEAR(std::exp(-2 * offered_load(s, z.utdoa_half_n)), 0.5, 1e-12);
  EXPECT_NEAR(offered_load(s, z.utdoa_peak_n), 0.5, 1e-12);
  EXPECT_NEAR(offered_load(s, z.utdoa_full_n), 1.0, 1e-12);
  // N r e^{-2 N r T} is largest at G = 1/2: a step either side is lower.
  const auto throughput = [&](double n) { return n * std::exp(-2 * offered_load(s, n)); };
  EXPECT_GT(throughput(z.utdoa_peak_n), throughput(z.utdoa_peak_n * 1.01));
  EXPECT_GT(throughput(z.utdoa_peak_n), throughput(z.utdoa_peak_n * 0.99));
  EXPECT_NEAR(analytic_rate_hz(s, AccessScheme::kTwr, z.twr_dtdoa_n),
              analytic_rate_hz(s, AccessScheme::kDtdoa, 1), 1e-9);
  EXPECT_NEAR(analytic_rate_hz(s, AccessScheme::kTwr, z.twr_blink_n), s.blink_rate_hz, 1e-9);
  EXPECT_NEAR(analytic_rate_hz(s, AccessScheme::kTwr, z.twr_1hz_n), 1.0, 1e-12);
}

TEST(Capacity, ValidateNamesTheField) {
  const auto message = [](CapacityOptions o) {
    try {
      make_capacity_setup(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CapacityOptions o = lab_capacity();
  o.blink_rate_hz = 0;
  EXPECT_EQ(message(o).rfind("blink_rate_hz:", 0), 0u) << message(o);
  o = lab_capacity();
  o.anchors.clear();
  EXPECT_EQ(message(o).rfind("anchors:", 0), 0u) << message(o);
  o = lab_capacity();
  o.anchors.assign(16, "A");
  EXPECT_EQ(message(o).rfind("anchors:", 0), 0u) << message(o);
  o = lab_capacity();
  o.phy.preamble_symbols = 100;
  EXPECT_EQ(message(o).rfind("preamble_symbols", 0), 0u) << message(o);
}

RxEvent cap_rx(int rx, int tx, std::int64_t seq) {
  RxEvent e;
  e.rx = rx;
  e.tx = tx;
  e.seq = seq;
  return e;
}

TEST(CapacityCounters, DtdoaCountsOnlyCompleteCycles) {
  // 3 receivers (devices 0..2), tags at devices 3 and 4.
  DtdoaCycleCounter c(3, 2);
  for (int tx = 0; tx < 3; ++tx)
    for (int j = 0; j < 2; ++j) {
      c.on_rx(cap_rx(3, tx, j));                // tag 0, cycle 0: all six frames
      if (tx != 2 || j != 1) c.on_rx(cap_rx(4, tx, j));   // tag 1 misses one
    }
  c.on_rx(cap_rx(3, 0, 2));                     // tag 0, cycle 1: only the master's first
  c.on_rx(cap_rx(1, 0, 0));                     // an anchor's reception: not a tag's
  c.on_rx(cap_rx(3, 4, 0));                     // from a tag: not infrastructure
  const auto& done = c.complete();
  ASSERT_EQ(done.size(), 2u);
  EXPECT_EQ(done[0], 1);
  EXPECT_EQ(done[1], 0);
}

TEST(CapacityCounters, UtdoaCountsFixAndAll) {
  UtdoaBlinkCounter c(6, 2);   // tags at devices 6 and 7
  for (int rx = 0; rx < 6; ++rx) c.on_rx(cap_rx(rx, 6, 0));   // heard by all 6
  for (int rx = 0; rx < 4; ++rx) c.on_rx(cap_rx(rx, 7, 0));   // by 4: a fix
  for (int rx = 0; rx < 3; ++rx) c.on_rx(cap_rx(rx, 6, 1));   // by 3: nothing
  c.on_rx(cap_rx(6, 0, 0));                                   // an anchor's frame: ignored
  c.finish();
  EXPECT_EQ(c.fix(), (std::vector<std::int64_t>{1, 1}));
  EXPECT_EQ(c.all(), (std::vector<std::int64_t>{1, 0}));
}

TEST(CapacityCounters, TwrCountsCompleteSets) {
  Scenario s;
  for (const char* id : {"A0", "A1", "T0", "T1"}) {
    Device d;
    d.id = id;
    d.role = id[0] == 'A' ? Role::kAnchor : Role::kTag;
    s.devices.push_back(d);
  }
  TwrSetCounter c(s, 2);
  const auto range = [&](const char* tag, const char* anchor) {
    RangeRecord r;
    r.tag = tag;
    r.anchor = anchor;
    c.on_record(r);
  };
  range("T0", "A0");
  range("T0", "A0");
  range("T0", "A1");
  range("T1", "A0");
  range("T1", "nobody");
  range("A0", "A1");   // not a tag
  EXPECT_EQ(c.complete(), (std::vector<std::int64_t>{1, 0}));
}

// ---- the scalability table ----------------------------------------------------------------

TEST(Scalability, OneThreeSteps) {
  EXPECT_EQ(one_three_steps(100), (std::vector<double>{1, 3, 10, 30, 100}));
  EXPECT_EQ(one_three_steps(5), (std::vector<double>{1, 3, 5}));
  EXPECT_EQ(one_three_steps(1), (std::vector<double>{1}));
  EXPECT_EQ(one_three_steps(1e6).size(), 13u);
}

TEST(Scalability, TagPositionsInsideTheRoomAndSeeded) {
  ScalabilityOptions o;
  o.seed = 7;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const auto p = tag_positions(o, 500);
  ASSERT_EQ(p.size(), 500u);
  for (const Vec3& v : p) {
    EXPECT_GE(v.x(), 0.5);
    EXPECT_LE(v.x(), 11.5);
    EXPECT_GE(v.y(), 0.5);
    EXPECT_LE(v.y(), 8.5);
    EXPECT_GE(v.z(), 0.5);
    EXPECT_LE(v.z(), 2.0);
  }
  EXPECT_EQ(tag_positions(o, 500), p);
  // The first n of a longer draw are the n-tag draw (the study simulates prefixes).
  EXPECT_EQ(tag_positions(o, 10), std::vector<Vec3>(p.begin(), p.begin() + 10));
  o.seed = 8;
  EXPECT_NE(tag_positions(o, 500), p);
}

TEST(Scalability, SimulatedRowsMeetTheirLaws) {
  ScalabilityOptions o;
  o.seed = 3;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const CapacitySetup su = make_capacity_setup(o);
  const auto tags = tag_positions(o, 3);
  // DTDoA and TWR are deterministic schedules on an ideal channel: nothing is lost, so the
  // measured rates are the laws (to the last cycle / round, which the durations make whole).
  const ScalabilityRow d = simulate_scalability_point(o, su, AccessScheme::kDtdoa, tags, 3);
  EXPECT_TRUE(d.simulated);
  EXPECT_EQ(d.collisions, 0u);
  EXPECT_NEAR(d.rate_hz, 1 / su.dtdoa_cycle_s, 1e-9);
  EXPECT_NEAR(d.min_tag_rate_hz, 1 / su.dtdoa_cycle_s, 1e-9);
  EXPECT_NEAR(d.occupancy, d.analytic_occupancy, 1e-2 * d.analytic_occupancy);
  const ScalabilityRow t = simulate_scalability_point(o, su, AccessScheme::kTwr, tags, 3);
  EXPECT_NEAR(t.rate_hz, analytic_rate_hz(su, AccessScheme::kTwr, 3), 1e-9);
  EXPECT_NEAR(t.occupancy, t.analytic_occupancy, 1e-2 * t.analytic_occupancy);
  EXPECT_TRUE(std::isnan(d.rate_nocapture_hz));
  // UTDoA, one tag: no collision possible, every blink heard by all six; the rate is the
  // Poisson count over 1000 s (10^4 blinks expected: sd 1 %), so within 5 %.
  const ScalabilityRow u = simulate_scalability_point(o, su, AccessScheme::kUtdoa, tags, 1);
  EXPECT_EQ(u.collisions, 0u);
  EXPECT_NEAR(u.rate_hz, o.blink_rate_hz, 0.05 * o.blink_rate_hz);
  EXPECT_DOUBLE_EQ(u.rate_all_hz, u.rate_hz);
  EXPECT_DOUBLE_EQ(u.rate_nocapture_hz, u.rate_hz);
  EXPECT_THROW(simulate_scalability_point(o, su, AccessScheme::kTwr, tags, 4), std::invalid_argument);
}

TEST(Scalability, TableGridAndProgress) {
  ScalabilityOptions o;
  o.max_sim_tags = 3;
  o.max_tags = 100;
  o.seed = 5;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  std::size_t calls = 0, last_total = 0;
  const ScalabilityTable t = scalability_study(o, [&](const ScalabilityRow& r, std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_TRUE(r.simulated);
    EXPECT_EQ(done, calls);
    last_total = total;
  });
  EXPECT_EQ(calls, 6u);
  EXPECT_EQ(last_total, 6u);
  EXPECT_EQ(t.simulated_n, (std::vector<double>{1, 3}));
  ASSERT_EQ(t.rows.size(), 15u);   // N = 1, 3, 10, 30, 100 x three schemes
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const ScalabilityRow& r = t.rows[i];
    EXPECT_EQ(r.scheme, kAccessSchemes[i % 3]);
    EXPECT_EQ(r.simulated, r.n_tags <= 3) << r.n_tags;
    EXPECT_EQ(std::isnan(r.rate_hz), !r.simulated);
    EXPECT_DOUBLE_EQ(r.analytic_rate_hz, analytic_rate_hz(t.setup, r.scheme, r.n_tags));
    EXPECT_DOUBLE_EQ(r.analytic_occupancy, analytic_occupancy(t.setup, r.scheme, r.n_tags));
  }
  EXPECT_DOUBLE_EQ(t.saturation.twr_1hz_n, saturation(t.setup).twr_1hz_n);
  // Deterministic for a seed.
  const ScalabilityTable again = scalability_study(o);
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (t.rows[i].simulated) {
      EXPECT_EQ(again.rows[i].frames, t.rows[i].frames);
    }
}

TEST(Scalability, ValidateNamesTheField) {
  ScalabilityOptions o;
  o.max_sim_tags = 0;
  EXPECT_THROW(make_capacity_setup(o), std::invalid_argument);
  o = ScalabilityOptions{};
  o.site.anchors[2].p_world = Vec3(20, 0, 0);
  try {
    make_capacity_setup(o);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("site.anchors[2]:", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace uwb::sim
