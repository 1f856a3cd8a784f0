// What the simulator writes, read back through the record codecs: a JSONL and CSV round trip
// that loses nothing, a 60 s DTDoA run whose 40-bit stamps wrap three times and unwrap to a
// monotonic clock. (The simulator's golden output is tests/golden/simulate, compared by
// tests/golden/golden.py with stated tolerances.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "uwb/io/csv.hpp"
#include "uwb/io/jsonl.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwb {
namespace {

std::vector<Record> run(const sim::Scenario& s) {
  std::vector<Record> out;
  sim::RecordSink sink(s, [&](const Record& r) { out.push_back(r); });
  sim::simulate(s, sink);
  return out;
}

sim::Scenario small_dtdoa(double duration_s) {
  return io::parse_scenario(R"(
name: wraps
duration_s: )" + std::to_string(duration_s) + R"(
seed: 3
site: {bounds: {min: [0, 0, 0], max: [10, 10, 3]}}
channel: {preset: hanyang}
clock_defaults: {skew_ppm: random, offset_s: random}
anchors:
  - {id: M, role: master, position: [0, 0, 2.5]}
  - {id: A1, position: [10, 0, 2.5]}
  - {id: A2, position: [0, 10, 2.5]}
tags:
  - {id: T, position: [4, 3, 1]}
protocol: {type: dtdoa, master: M}
outputs: {truth_rate_hz: 1}
)", "wraps.yaml");
}

TEST(SimOutput, JsonlRoundTripLosesNothing) {
  const std::vector<Record> recs = run(small_dtdoa(0.2));
  std::stringstream text;
  for (const Record& r : recs) io::write_jsonl(text, r);
  const std::vector<Record> back = io::read_jsonl(text, "sim.jsonl");
  ASSERT_EQ(back.size(), recs.size());
  for (std::size_t i = 0; i < recs.size(); ++i) EXPECT_EQ(io::to_jsonl(back[i]), io::to_jsonl(recs[i]));
  // Every kind the scenario emits is there: receptions at the tag and at the anchors, truth.
  std::size_t rx_tag = 0, rx_anchor = 0, truth = 0, relayed = 0;
  for (const Record& r : back) {
    if (const auto* x = std::get_if<RxRecord>(&r)) {
      (x->rx == "T" ? rx_tag : rx_anchor)++;
      relayed += x->payload.count("m_rx1");
    }
    truth += std::holds_alternative<TruthRecord>(r);
  }
  EXPECT_GT(rx_tag, 50u);
  EXPECT_GT(rx_anchor, 50u);
  EXPECT_GT(relayed, 0u);
  EXPECT_EQ(truth, 4u);  // static devices once at t = 0
}

TEST(SimOutput, CsvRoundTripKeepsPayloadColumns) {
  const sim::Scenario s = small_dtdoa(0.1);
  const std::vector<Record> recs = run(s);
  std::stringstream text;
  io::CsvWriter w(text, "rx", sim::payload_keys(s));
  std::vector<const RxRecord*> rx;
  for (const Record& r : recs)
    if (const auto* x = std::get_if<RxRecord>(&r)) {
      w.write(r);
      rx.push_back(x);
    }
  const std::vector<Record> back = io::read_csv(text, "rx.csv", "rx");
  ASSERT_EQ(back.size(), rx.size());
  for (std::size_t i = 0; i < rx.size(); ++i) {
    const auto& b = std::get<RxRecord>(back[i]);
    EXPECT_EQ(b.rx_ticks, rx[i]->rx_ticks);
    EXPECT_EQ(b.tx_ticks, rx[i]->tx_ticks);
    EXPECT_EQ(b.payload, rx[i]->payload);
  }
}

TEST(SimOutput, ReportPowerAddsRssiAndFirstPathToRx) {
  sim::Scenario s = small_dtdoa(0.05);
  s.channel.report_power = true;
  const sim::Channel ch(s.channel, s.site.obstacles);
  std::size_t n = 0;
  for (const Record& r : run(s)) {
    const auto* x = std::get_if<RxRecord>(&r);
    if (!x) continue;
    ASSERT_TRUE(x->payload.count("rssi_dbm") && x->payload.count("fp_dbm"));
    const Vec3 a = s.devices[static_cast<std::size_t>(s.find_device(x->tx))].trajectory->position(0);
    const Vec3 b = s.devices[static_cast<std::size_t>(s.find_device(x->rx))].trajectory->position(0);
    EXPECT_NEAR(x->payload.at("rssi_dbm"), ch.mean_rx_dbm(a, b), 1e-4);  // stored as float
    EXPECT_NEAR(x->payload.at("rssi_dbm") - x->payload.at("fp_dbm"), s.channel.fp_los_offset_db, 1e-4);
    ++n;
  }
  EXPECT_GT(n, 10u);
  const auto keys = sim::payload_keys(s);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "rssi_dbm"), keys.end());
}

// 60 s is three and a half 40-bit periods (17.2 s): the master's stamps read back at the tag
// must unwrap to a clock that only moves forward, at the rate of simulated time.
TEST(SimOutput, SixtySecondsCrossThreeWrapsAndUnwrapMonotonic) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "uwbkit_sim_wraps.jsonl";
  {
    std::ofstream out(file);
    sim::Scenario s = small_dtdoa(60);
    sim::RecordSink sink(s, [&](const Record& r) { io::write_jsonl(out, r); });
    sim::simulate(s, sink);
  }
  const std::vector<Record> back = io::read_jsonl(file);
  std::filesystem::remove(file);
  std::int64_t prev = -1, unwrapped_prev = -1, wraps = 0;
  double t0 = -1;
  std::int64_t u0 = 0;
  std::size_t n = 0;
  double t_last = 0;
  std::int64_t u_last = 0;
  for (const Record& r : back) {
    const auto* x = std::get_if<RxRecord>(&r);
    if (!x || x->rx != "T" || x->tx != "M") continue;
    if (prev >= 0 && x->rx_ticks < prev) ++wraps;
    prev = x->rx_ticks;
    const std::int64_t u = x->rx_ticks + wraps * static_cast<std::int64_t>(kDwCounterModulus);
    EXPECT_GT(u, unwrapped_prev);
    unwrapped_prev = u;
    if (t0 < 0) {
      t0 = x->t;
      u0 = u;
    }
    t_last = x->t;
    u_last = u;
    ++n;
  }
  EXPECT_GE(wraps, 3);
  EXPECT_GT(n, 5000u);
  // Unwrapped ticks advance with true time at the tag's rate (within +-10 ppm).
  const double rate = static_cast<double>(u_last - u0) * kDwTick_s / (t_last - t0);
  EXPECT_NEAR(rate, 1.0, 11e-6);
}

}  // namespace
}  // namespace uwb
