// MILUV reader (miluv.hpp) on the real cirObstacles_3_random_0 files; skips with a message when
// ../shared/data/miluv is absent. The malformed-row tests and the synthetic DS-TWR exchanges use
// files and stamps they make themselves.
#include "uwb/io/miluv.hpp"
#include "uwb/io/miluv_eval.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;
using namespace uwb;
using namespace uwb::io::miluv;

namespace {

const fs::path kMiluv = fs::path(UWB_DATA_DIR) / "miluv";
const fs::path kExp = kMiluv / "cirObstacles_3_random_0";

#define SKIP_WITHOUT_DATA()                                                              \
  do {                                                                                   \
    if (!fs::is_directory(kExp))                                                         \
      GTEST_SKIP() << "MILUV dataset not found at " << kExp                              \
                   << " (expected ../shared/data/miluv next to the repository)";         \
  } while (false)

TEST(MiluvReader, ReadsThePassiveFileOfOneRobot) {
  SKIP_WITHOUT_DATA();
  uwb::io::ReadReport rep;
  const auto rows = read_passive(kExp / "ifo001" / "uwb_passive.csv", {}, &rep);
  ASSERT_GT(rows.size(), 0u);
  EXPECT_EQ(rep.skipped, 0u);
  EXPECT_EQ(rep.records, rows.size());
  const std::set<int> tags = {10, 11, 20, 21, 30, 31};
  for (const PassiveRow& r : rows) {
    EXPECT_TRUE(tags.count(r.listener)) << "line " << r.line;   // listeners are tags
    EXPECT_TRUE(tags.count(r.initiator)) << "line " << r.line;  // initiators are tags
    EXPECT_TRUE(tags.count(r.responder) || (r.responder >= 0 && r.responder <= 5));
    // ifo001's file holds the exchanges of its own tags 10 and 11.
    EXPECT_TRUE(r.initiator / 10 == 1 || r.responder / 10 == 1) << "line " << r.line;
  }
  // First data row, as in the file.
  EXPECT_EQ(rows[0].line, 2u);
  EXPECT_EQ(rows[0].listener, 20);
  EXPECT_EQ(rows[0].initiator, 11);
  EXPECT_EQ(rows[0].responder, 2);
  EXPECT_NEAR(*rows[0].range_ir_m, 4.70151979958137, 1e-12);
}

TEST(MiluvReader, ReadsTheExperimentAndItsConfiguration) {
  SKIP_WITHOUT_DATA();
  const Experiment e = read_experiment(kExp);
  EXPECT_EQ(e.constellation, "0");
  ASSERT_EQ(e.anchors.size(), 6u);
  EXPECT_NEAR(e.anchors.at(0).x(), 3.273827392578125, 1e-12);
  ASSERT_EQ(e.tags.size(), 6u);
  EXPECT_EQ(e.tags.at(20).robot, "ifo002");
  EXPECT_NEAR(e.tags.at(31).body_p_tag.z(), -0.05164, 1e-12);
  EXPECT_EQ(e.mocap.size(), 3u);
  EXPECT_GT(e.passive.size(), 500u);
  EXPECT_GT(e.passive_duplicates, 0u);  // inter-robot exchanges are in two robots' files
  // The lever-arm convention (p + R(q) arm) reproduces the exchange's own mocap range.
  int checked = 0;
  for (const PassiveRow& r : e.passive) {
    const auto a = node_position(e, r.initiator, r.t_exchange_s),
               b = node_position(e, r.responder, r.t_exchange_s);
    if (!a || !b) continue;
    EXPECT_NEAR((*a - *b).norm(), *r.gt_range_ir_m, 1e-4) << r.file << ":" << r.line;
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

const char* kHeader =
    "my_id,from_id,to_id,rx1,rx2,rx3,fpp1,fpp2,fpp3,skew1,skew2,skew3,skew1_n,skew2_n,"
    "timestamp,tx1_n,rx1_n,tx2_n,rx2_n,tx3_n,rx3_n,range_n,gt_range_n,timestamp_n\n";

TEST(MiluvReader, MalformedCellNamesFileLineAndColumn) {
  const fs::path p = write_file("uwbkit_miluv_bad.csv",
                                std::string(kHeader) +
                                    "20,11,2,1,2,3,-80,-80,-80,0,0,0,0,0,0.5,1,2,3,4,5,6,4.7,4.7,0.5\n"
                                    "20,11,2,1,x2,3,-80,-80,-80,0,0,0,0,0,0.6,1,2,3,4,5,6,4.7,4.7,0.5\n"
                                    "20,20,2,1,2,3,-80,-80,-80,0,0,0,0,0,0.7,1,2,3,4,5,6,4.7,4.7,0.5\n");
  try {
    read_passive(p);
    FAIL() << "expected an InputError";
  } catch (const uwb::io::InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "rx2");
    EXPECT_NE(std::string(e.what()).find("must be a number"), std::string::npos) << e.what();
  }
  uwb::io::ReadReport rep;
  const auto rows = read_passive(p, uwb::io::ReadOptions{.lenient = true}, &rep);
  EXPECT_EQ(rows.size(), 1u);
  EXPECT_EQ(rep.skipped, 2u);
  EXPECT_EQ(rep.skipped_by_kind["inconsistent"], 1u);  // listener == initiator
  fs::remove(p);
}

TEST(MiluvReader, MissingColumnAndBadYamlVector) {
  const fs::path p = write_file("uwbkit_miluv_nocol.csv", "my_id,from_id\n1,2\n");
  EXPECT_THROW(read_passive(p), uwb::io::InputError);
  fs::remove(p);
  const fs::path y = write_file("uwbkit_miluv_anchors.yaml", "\"0\":\n  \"0\": \"[1, 2]\"\n");
  try {
    read_anchors(y, "0");
    FAIL() << "expected an InputError";
  } catch (const uwb::io::InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.field(), "0.0");
  }
  EXPECT_THROW(read_anchors(y, "7"), uwb::io::InputError);
  fs::remove(y);
}

// --- DS-TWR ranges (uwb_range.csv) and the per-epoch distance matrices ---

/// The acceptance of issue 6: the recomputed range within 5 mm of the file's `range`.
constexpr double kRecomputeTol_m = 5e-3;

TEST(MiluvRanges, ReadsEveryRobotAndDropsTheSecondCopyOfAnExchange) {
  SKIP_WITHOUT_DATA();
  std::size_t rows = 0;
  for (const char* r : {"ifo001", "ifo002", "ifo003"}) {
    uwb::io::ReadReport rep;
    const auto v = read_ranges(kExp / r / "uwb_range.csv", r, {}, &rep);
    EXPECT_EQ(rep.skipped, 0u) << r;
    EXPECT_EQ(rep.records, v.size()) << r;
    rows += v.size();
  }
  EXPECT_EQ(rows, 440u);
  const Experiment e = read_experiment(kExp);
  EXPECT_EQ(e.ranges.size(), 317u);
  EXPECT_EQ(e.range_duplicates, 123u);
  EXPECT_EQ(e.ranges.size() + e.range_duplicates, rows);
  // First row of ifo001, as in the file (the quoted "(11, 2)" cell must not shift the columns
  // after it: std and timestamp are the last two).
  const auto first = read_ranges(kExp / "ifo001" / "uwb_range.csv", "ifo001");
  EXPECT_EQ(first[0].line, 2u);
  EXPECT_EQ(first[0].initiator, 11);
  EXPECT_EQ(first[0].responder, 2);
  EXPECT_NEAR(first[0].range_m, 4.70151979958137, 1e-12);
  EXPECT_NEAR(*first[0].gt_range_m, 4.757016391751552, 1e-12);
  EXPECT_NEAR(*first[0].std_m, 0.1931097675351352, 1e-12);
  EXPECT_NEAR(first[0].t_s, 0.7092134952545166, 1e-12);
  EXPECT_NEAR(first[0].stamps.rx3_ns, 58166397.082762174, 1e-6);
  std::set<std::tuple<int, int, double, double>> keys;
  for (const RangeRow& r : e.ranges) {
    EXPECT_TRUE(keys.emplace(r.initiator, r.responder, r.stamps.tx1_ns, r.stamps.rx2_ns).second);
    EXPECT_NEAR(*r.bias_m, r.range_m - *r.gt_range_m, 1e-9) << r.file << ":" << r.line;
  }
  EXPECT_TRUE(std::is_sorted(e.ranges.begin(), e.ranges.end(),
                             [](const RangeRow& a, const RangeRow& b) { return a.t_s < b.t_s; }));
}

TEST(MiluvRanges, RecomputedFromTheRawStampsWithin5mmOnEveryRow) {
  SKIP_WITHOUT_DATA();
  const Experiment e = read_experiment(kExp);
  ASSERT_EQ(e.ranges.size(), 317u);
  std::vector<std::string> wrapped;
  double worst = 0;
  for (const RangeRow& r : e.ranges) {
    const DsTwrRange x = ds_twr_range(r.stamps);
    ASSERT_TRUE(x.ok) << r.file << ":" << r.line;
    EXPECT_NEAR(x.range_m, r.range_m, kRecomputeTol_m) << r.file << ":" << r.line;
    worst = std::max(worst, std::abs(x.range_m - r.range_m));
    if (x.wraps) {
      EXPECT_EQ(x.wraps, 1) << r.file << ":" << r.line;
      std::string w = r.robot;
      w += ':';
      w += std::to_string(r.line);
      wrapped.push_back(w);
    }
  }
  // The data README: three ifo003 rows hold a wrapped stamp (tx3 one period short each).
  std::sort(wrapped.begin(), wrapped.end());
  EXPECT_EQ(wrapped, (std::vector<std::string>{"ifo003:135", "ifo003:15", "ifo003:9"}));
  // `range` is the formula with the devkit's c in air, to floating point; with the vacuum c it
  // is 0.03 % short (still within 5 mm here).
  EXPECT_LT(worst, 1e-5);
  std::printf("max |recomputed - range| = %.3g mm over %zu rows\n", 1e3 * worst, e.ranges.size());
}

/// Stamps of a DS-TWR exchange between I and R at distance d, with clock rates (1 + e_I),
/// (1 + e_R) and offsets, unwrapped (the ns of a long-running clock).
DsTwrStamps synthetic_exchange(double d_m, double e_i, double e_r, double t_i0_ns,
                               double t_r0_ns) {
  const double tof_ns = d_m / kDevkitSpeedOfLight_mps * 1e9;
  const double reply1_ns = 300e3, reply2_ns = 1.5e6;  // R's reply delays, true time
  const double t1 = 0, t2 = t1 + tof_ns, t3 = t2 + reply1_ns, t4 = t3 + tof_ns,
               t5 = t3 + reply2_ns, t6 = t5 + tof_ns;  // true times of the six events
  auto on_i = [&](double t) { return t_i0_ns + (1 + e_i) * t; };
  auto on_r = [&](double t) { return t_r0_ns + (1 + e_r) * t; };
  return DsTwrStamps{on_i(t1), on_r(t2), on_r(t3), on_i(t4), on_r(t5), on_i(t6)};
}

TEST(MiluvRanges, SyntheticExchangeRecoveredAcrossWraps) {
  const double d = 3.21, e_i = 12e-6, e_r = -7e-6;
  // Clean exchange: tof on I's clock is (1 + e_I) d / c exactly (the formula removes the skew).
  const DsTwrStamps s = synthetic_exchange(d, e_i, e_r, 5.0e9, 1.0e8);
  const DsTwrRange clean = ds_twr_range(s);
  ASSERT_TRUE(clean.ok);
  EXPECT_EQ(clean.wraps, 0);
  EXPECT_NEAR(clean.range_m, (1 + e_i) * d, 1e-6);
  // tx3 written one period short (the ifo003 case), rx2 with a spurious extra wrap, rx1 two
  // periods ahead: four whole periods removed, the same range.
  DsTwrStamps w = s;
  w.tx3_ns -= kOnAirPeriod_ns;
  w.rx2_ns += kOnAirPeriod_ns;
  w.rx1_ns += 2 * kOnAirPeriod_ns;
  const DsTwrRange x = ds_twr_range(w);
  ASSERT_TRUE(x.ok);
  // Db2 (tx3), Ra1 and Ra2 (rx2: +1 and -1), Db1 (rx1: -2).
  EXPECT_EQ(x.wraps, 1 + 1 + 1 + 2);
  EXPECT_NEAR(x.range_m, clean.range_m, 1e-6);
  // Not unwrapped, the formula is off by kilometres.
  const DsTwrRange no_unwrap = ds_twr_range(w, kDevkitSpeedOfLight_mps, 1e30);
  EXPECT_GT(std::abs(no_unwrap.range_m - d), 1e3);
  // An exchange that straddles the counter's wrap in raw 32-bit form (stamps reduced modulo the
  // period, as a DW1000 would put them on air).
  DsTwrStamps raw = synthetic_exchange(d, e_i, e_r, kOnAirPeriod_ns - 0.5e6, 0.2e6);
  for (double DsTwrStamps::*f : {&DsTwrStamps::tx1_ns, &DsTwrStamps::rx1_ns, &DsTwrStamps::tx2_ns,
                                 &DsTwrStamps::rx2_ns, &DsTwrStamps::tx3_ns, &DsTwrStamps::rx3_ns})
    raw.*f = std::fmod(raw.*f, kOnAirPeriod_ns);
  const DsTwrRange y = ds_twr_range(raw);
  EXPECT_GE(y.wraps, 1);
  EXPECT_NEAR(y.range_m, (1 + e_i) * d, 1e-6);
  // Db2 of zero: no rate ratio, reported, not a NaN.
  DsTwrStamps z = s;
  z.tx3_ns = z.tx2_ns;
  const DsTwrRange bad = ds_twr_range(z);
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(bad.range_m, 0.0);
}

const char* kRangeHeader =
    "range,from_id,to_id,tx1,rx1,tx2,rx2,tx3,rx3,fpp1,fpp2,skew1,skew2,gt_range,bias,pair,"
    "range_raw,std,timestamp\n";

TEST(MiluvRanges, MalformedRowsNameFileLineAndColumn) {
  const std::string good =
      "4.70,11,2,100,200,300,400,500,600,-86,-86,-6,5,4.75,-0.05,\"(11, 2)\",4.8,0.19,0.71\n";
  const fs::path p = write_file(
      "uwbkit_miluv_range_bad.csv",
      std::string(kRangeHeader) + good +
          "4.70,11,2,100,200,3x0,400,500,600,-86,-86,-6,5,4.75,-0.05,\"(11, 2)\",4.8,0.19,0.8\n"
          "4.70,11,11,100,200,300,400,500,600,-86,-86,-6,5,4.75,-0.05,\"(11, 11)\",4.8,0.19,0.9\n"
          "4.70,11,2,100,200,300,400,500,600,-86,-86,-6,5,4.75,-0.05,\"(11, 2),4.8,0.19,1.0\n"
          "4.70,11,2,100,200,300,400,500,600,-86,-86,-6,5,4.75,-0.05,\"(11, 2)\",4.8,0.19\n"
          "4.70,-1,2,100,200,300,400,500,600,-86,-86,-6,5,4.75,-0.05,\"(11, 2)\",4.8,0.19,1.2\n");
  try {
    read_ranges(p);
    FAIL() << "expected an InputError";
  } catch (const uwb::io::InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "tx2");
    EXPECT_NE(std::string(e.what()).find("must be a number"), std::string::npos) << e.what();
  }
  uwb::io::ReadReport rep;
  const auto rows = read_ranges(p, "ifo001", uwb::io::ReadOptions{.lenient = true}, &rep);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].robot, "ifo001");
  EXPECT_NEAR(rows[0].t_s, 0.71, 1e-12);  // after the quoted cell: not shifted
  EXPECT_NEAR(*rows[0].std_m, 0.19, 1e-12);
  EXPECT_EQ(rep.skipped, 5u);
  EXPECT_EQ(rep.skipped_by_kind["inconsistent"], 1u);   // from_id == to_id (line 4)
  EXPECT_EQ(rep.skipped_by_kind["malformed"], 2u);      // tx2 (line 3), the open quote (line 5)
  EXPECT_EQ(rep.skipped_by_kind["missing-field"], 1u);  // no timestamp cell (line 6)
  EXPECT_EQ(rep.skipped_by_kind["bad-value"], 1u);      // negative id (line 7)
  ASSERT_GE(rep.first_errors.size(), 5u);
  EXPECT_NE(rep.first_errors[2].find(":5:"), std::string::npos) << rep.first_errors[2];
  EXPECT_NE(rep.first_errors[2].find("unterminated quote"), std::string::npos);
  EXPECT_NE(rep.first_errors[3].find("timestamp"), std::string::npos) << rep.first_errors[3];
  fs::remove(p);
  const fs::path q = write_file("uwbkit_miluv_range_nocol.csv", "range,from_id,to_id\n1,2,3\n");
  try {
    read_ranges(q);
    FAIL() << "expected an InputError";
  } catch (const uwb::io::InputError& e) {
    EXPECT_EQ(e.line(), 1u);
    EXPECT_EQ(e.kind(), "missing-field");
  }
  fs::remove(q);
}

// Issue 22 part 2: first-path power, the devkit's std, bias, raw range, skews and the mocap
// truth of uwb_range.csv are optional (no pipeline needs them); a non-finite or empty one is
// read as missing and counted per file and column, and the row is kept. Before the fix the
// first row threw "fpp1: must be finite".
TEST(MiluvRanges, NonFiniteOrEmptyOptionalCellsAreMissingAndCounted) {
  const fs::path p = write_file(
      "uwbkit_miluv_range_power.csv",
      std::string(kRangeHeader) +
          "4.70,11,2,100,200,300,400,500,600,-inf,,nan,5,inf,-nan,\"(11, 2)\",,-inf,0.71\n"
          "4.71,11,2,100,200,300,400,500,600,-86,-87,-6,5,4.75,-0.04,\"(11, 2)\",4.8,0.19,0.81\n"
          "inf,11,2,100,200,300,400,500,600,-86,-87,-6,5,4.75,-0.04,\"(11, 2)\",4.8,0.19,0.91\n");
  try {
    read_ranges(p);
    FAIL() << "a non-finite range must throw";
  } catch (const uwb::io::InputError& e) {
    EXPECT_EQ(e.line(), 4u);
    EXPECT_EQ(e.field(), "range");
    EXPECT_EQ(e.kind(), "non-finite");
  }
  uwb::io::ReadReport rep;
  const auto rows = read_ranges(p, "ifo001", uwb::io::ReadOptions{.lenient = true}, &rep);
  ASSERT_EQ(rows.size(), 2u);
  const RangeRow& r = rows[0];
  EXPECT_NEAR(r.range_m, 4.70, 1e-12);
  EXPECT_NEAR(r.t_s, 0.71, 1e-12);
  EXPECT_FALSE(r.fpp1_dbm || r.fpp2_dbm || r.skew1_ppm || r.gt_range_m || r.bias_m ||
               r.range_raw_m || r.std_m);
  EXPECT_NEAR(*r.skew2_ppm, 5, 1e-12);
  EXPECT_NEAR(*rows[1].fpp2_dbm, -87, 1e-12);
  EXPECT_NEAR(*rows[1].gt_range_m, 4.75, 1e-12);
  for (const char* c : {"fpp1", "fpp2", "skew1", "gt_range", "bias", "range_raw", "std"})
    EXPECT_EQ(rep.missing(p.string(), c), 1u) << c;
  EXPECT_EQ(rep.missing_total(), 7u);
  EXPECT_EQ(rep.skipped, 1u);
  fs::remove(p);
}

// The passive file: first-path power, the exchange's own range and its truth are optional;
// the stamps, ids, times and CFO readings are required.
TEST(MiluvReader, PassivePowerAndTruthNonFiniteAreMissing) {
  const fs::path p = write_file(
      "uwbkit_miluv_passive_power.csv",
      std::string(kHeader) +
          "20,11,2,1,2,3,-inf,nan,,0,0,0,0,0,0.5,1,2,3,4,5,6,nan,,0.5\n"
          "20,11,2,1,2,3,-80,-81,-82,0,0,0,0,0,0.6,1,2,3,4,5,6,4.7,4.71,0.6\n"
          "20,11,2,1,2,3,-80,-81,-82,0,-inf,0,0,0,0.7,1,2,3,4,5,6,4.7,4.71,0.7\n");
  uwb::io::ReadReport rep;
  const auto rows = read_passive(p, uwb::io::ReadOptions{.lenient = true}, &rep);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].fpp1_dbm || rows[0].fpp2_dbm || rows[0].fpp3_dbm || rows[0].range_ir_m ||
               rows[0].gt_range_ir_m);
  EXPECT_NEAR(*rows[1].fpp3_dbm, -82, 1e-12);
  EXPECT_NEAR(*rows[1].gt_range_ir_m, 4.71, 1e-12);
  EXPECT_EQ(rep.missing_total(), 5u);
  EXPECT_EQ(rep.skipped, 1u);  // skew2 (a CFO reading) is required
  EXPECT_EQ(rep.skipped_by_kind["non-finite"], 1u);
  fs::remove(p);
}

// A truncated last row (no final newline) of a MILUV file is dropped and counted, strict too;
// read_experiment's report sums the per-file counts.
TEST(MiluvReader, TruncatedLastRowIsDroppedAndCounted) {
  const fs::path p = write_file("uwbkit_miluv_passive_cut.csv",
                                std::string(kHeader) +
                                    "20,11,2,1,2,3,-80,-81,-82,0,0,0,0,0,0.6,1,2,3,4,5,6,4.7,4.71,0.6\r\n"
                                    "20,11,2,1,2,3,-80,-81,-82,0,0,0,0,0,0.7,1,2,3,4");
  uwb::io::ReadReport rep;
  const auto rows = read_passive(p, {}, &rep);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rep.skipped_by_kind["truncated"], 1u);
  EXPECT_NE(rep.summary().find("1 truncated"), std::string::npos) << rep.summary();
  fs::remove(p);
}

TEST(MiluvMatrices, OptionsValidateNamesTheField) {
  MatrixOptions o;
  EXPECT_EQ(o.validate(), "");
  o.epoch_s = 0;
  EXPECT_EQ(o.validate().rfind("epoch_s:", 0), 0u);
  o = {};
  o.t0_s = NAN;
  EXPECT_EQ(o.validate().rfind("t0_s:", 0), 0u);
}

// A range logged on the bins' grid lands in the bin its time names, whatever the division's
// rounding: (0.3 - 0) / 0.1 is 2.9999999999999996 in doubles (issue 22, 1).
TEST(MiluvMatrices, RangesOnTheBinGridLandInTheirOwnBin) {
  Experiment e;
  e.anchors = {{0, Vec3::Zero()}, {1, Vec3(3, 4, 0)}};
  for (int k = 0; k < 10; ++k) {
    RangeRow r;
    r.t_s = k / 10.0;
    r.initiator = 0;
    r.responder = 1;
    r.range_m = 5.0 + k;  // the bin's number rides in the range
    e.ranges.push_back(r);
  }
  MatrixOptions o;
  o.epoch_s = 0.1;
  o.t0_s = 0.0;
  const DistanceMatrices m = build_distance_matrices(e, o);
  ASSERT_EQ(m.epochs.size(), 10u);
  for (std::size_t k = 0; k < m.epochs.size(); ++k) {
    EXPECT_EQ(m.epochs[k].n_ranges(0, 1), 1) << "bin " << k;
    EXPECT_EQ(m.epochs[k].measured_m(0, 1), 5.0 + static_cast<double>(k)) << "bin " << k;
  }
}

TEST(MiluvMatrices, SymmetricConsistentAndTruthReproducesGtRange) {
  SKIP_WITHOUT_DATA();
  const Experiment e = read_experiment(kExp);
  MatrixOptions o;
  o.epoch_s = 0.5;
  const DistanceMatrices m = build_distance_matrices(e, o);
  EXPECT_EQ(m.nodes, (std::vector<int>{0, 1, 2, 3, 4, 5, 10, 11, 20, 21, 30, 31}));
  EXPECT_EQ(m.n_anchors, 6u);
  EXPECT_EQ(m.unknown_node_ranges, 0u);
  EXPECT_EQ(m.ranges_before_t0, 0u);
  ASSERT_EQ(m.epochs.size(), 156u);  // 0.709 s to 78.63 s
  const Eigen::Index n = 12;
  // Brute force: each range in the epoch its time falls in.
  std::vector<std::map<std::pair<int, int>, std::vector<double>>> want(m.epochs.size());
  for (const RangeRow& r : e.ranges) {
    const auto k = static_cast<std::size_t>((r.t_s - m.epochs[0].t_begin_s) / o.epoch_s);
    const int a = m.index_of(r.initiator), b = m.index_of(r.responder);
    want[std::min(k, m.epochs.size() - 1)][{std::min(a, b), std::max(a, b)}].push_back(r.range_m);
  }
  std::size_t ranges = 0;
  for (std::size_t k = 0; k < m.epochs.size(); ++k) {
    const EpochMatrices& ep = m.epochs[k];
    ASSERT_EQ(ep.measured_m.rows(), n);
    EXPECT_NEAR(ep.t_mid_s, 0.5 * (ep.t_begin_s + ep.t_end_s), 1e-12);
    EXPECT_TRUE(ep.measured_m.isApprox(ep.measured_m.transpose(), 0)) << "epoch " << k;
    EXPECT_TRUE(ep.truth_m.isApprox(ep.truth_m.transpose(), 0)) << "epoch " << k;
    EXPECT_EQ(ep.n_ranges, ep.n_ranges.transpose()) << "epoch " << k;
    for (Eigen::Index i = 0; i < n; ++i) {
      EXPECT_FALSE(ep.mask(i, i));
      for (Eigen::Index j = 0; j < n; ++j) {
        EXPECT_EQ(ep.mask(i, j), ep.n_ranges(i, j) > 0);
        if (!ep.mask(i, j)) {
          EXPECT_EQ(ep.measured_m(i, j), 0.0);
        }
        if (ep.truth_valid(i) && ep.truth_valid(j)) {
          EXPECT_NEAR(ep.truth_m(i, j),
                      (ep.truth_p_world.col(i) - ep.truth_p_world.col(j)).norm(), 1e-12);
        }
        if (i < 6 && j < 6) {
          EXPECT_FALSE(ep.mask(i, j));  // anchors do not range with each other
          EXPECT_NEAR(ep.truth_m(i, j), (e.anchors.at(static_cast<int>(i)) -
                                         e.anchors.at(static_cast<int>(j))).norm(), 1e-12);
        }
      }
    }
    for (auto& [ij, v] : want[k]) {
      std::sort(v.begin(), v.end());
      const std::size_t h = v.size() / 2;
      const double med = v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
      EXPECT_EQ(ep.n_ranges(ij.first, ij.second), static_cast<int>(v.size()));
      EXPECT_NEAR(ep.measured_m(ij.first, ij.second), med, 1e-12);
      ranges += v.size();
    }
    EXPECT_EQ(static_cast<std::size_t>(ep.n_ranges.sum()) / 2,
              [&] {
                std::size_t c = 0;
                for (const auto& [ij, v] : want[k]) c += v.size();
                return c;
              }());
  }
  EXPECT_EQ(ranges, e.ranges.size());
  // The truth machinery against the file's own mocap range: one epoch, longer than the run and
  // centred on a range's time (t0 = t - epoch/2), holds the pair's truth at that time.
  int checked = 0;
  double worst = 0;
  for (const RangeRow& r : e.ranges) {
    MatrixOptions c;
    c.epoch_s = 200;
    c.t0_s = r.t_s - 0.5 * c.epoch_s;
    const DistanceMatrices one = build_distance_matrices(e, c);
    ASSERT_EQ(one.epochs.size(), 1u);
    const EpochMatrices& ep = one.epochs[0];
    EXPECT_NEAR(ep.t_mid_s, r.t_s, 1e-9);
    const int a = one.index_of(r.initiator), b = one.index_of(r.responder);
    ASSERT_TRUE(ep.mask(a, b));
    ASSERT_TRUE(ep.truth_valid(a) && ep.truth_valid(b)) << r.file << ":" << r.line;
    EXPECT_NEAR(ep.truth_m(a, b), *r.gt_range_m, 1e-3) << r.file << ":" << r.line;
    worst = std::max(worst, std::abs(ep.truth_m(a, b) - *r.gt_range_m));
    ++checked;
  }
  EXPECT_EQ(checked, 317);
  std::printf("max |truth - gt_range| = %.3g m over %d ranges\n", worst, checked);
}

TEST(MiluvMatrices, MeanReduceAndEmptyEpochs) {
  SKIP_WITHOUT_DATA();
  const Experiment e = read_experiment(kExp);
  MatrixOptions o;
  o.epoch_s = 20;
  o.reduce = MatrixOptions::Reduce::kMean;
  const DistanceMatrices m = build_distance_matrices(e, o);
  ASSERT_EQ(m.epochs.size(), 4u);
  // A pair's entry is the mean of its ranges in the window.
  const EpochMatrices& ep = m.epochs[0];
  const int a = m.index_of(10), b = m.index_of(20);
  double sum = 0;
  int cnt = 0;
  for (const RangeRow& r : e.ranges)
    if (r.t_s < ep.t_end_s && std::set<int>{r.initiator, r.responder} == std::set<int>{10, 20}) {
      sum += r.range_m;
      ++cnt;
    }
  ASSERT_GT(cnt, 0);
  EXPECT_EQ(ep.n_ranges(a, b), cnt);
  EXPECT_NEAR(ep.measured_m(a, b), sum / cnt, 1e-12);
  // t0 after the last range: no epochs, every range counted as before it.
  o.t0_s = 1e4;
  const DistanceMatrices none = build_distance_matrices(e, o);
  EXPECT_TRUE(none.epochs.empty());
  EXPECT_EQ(none.ranges_before_t0, e.ranges.size());
}

// The dataset's facts (io::miluv): the NLoS anchors, link classes, lever arms and the known
// distances an epoch's graph adds.
Experiment synthetic_experiment() {
  Experiment e;
  e.name = "cirObstacles_3_random_0";
  e.nlos_anchors = nlos_anchors(e.name);
  for (int k = 0; k < 6; ++k) e.anchors[k] = Vec3(k, 0, 1);
  e.tags[10] = {"ifo001", Vec3(0.2, 0, 0)};
  e.tags[11] = {"ifo001", Vec3(-0.1, 0, 0)};
  e.tags[20] = {"ifo002", Vec3(0.2, 0, 0)};
  return e;
}

TEST(MiluvFacts, NlosAnchorsAndLinkClasses) {
  EXPECT_EQ(nlos_anchors("cirObstacles_3_random_0"), (std::set<int>{1, 3, 4}));
  EXPECT_TRUE(nlos_anchors("default_3_zigzag_0").empty());  // not known: none assumed
  const Experiment e = synthetic_experiment();
  EXPECT_EQ(link_class(e, 0, 5), LinkClass::kAnchorAnchor);
  EXPECT_EQ(link_class(e, 10, 2), LinkClass::kTagAnchorLos);
  EXPECT_EQ(link_class(e, 3, 20), LinkClass::kTagAnchorNlos);
  EXPECT_EQ(link_class(e, 10, 11), LinkClass::kTagTagSame);
  EXPECT_EQ(link_class(e, 11, 20), LinkClass::kTagTagRobots);
  EXPECT_EQ(anchor_list(e, false), "0,2,5");
  EXPECT_EQ(anchor_list(e, true), "1,3,4");
  EXPECT_EQ(link_name(e, LinkClass::kTagAnchorLos), "tag-anchor LOS (0,2,5)");
  EXPECT_EQ(link_name(e, LinkClass::kTagAnchorNlos), "tag-anchor NLOS (1,3,4)");
  EXPECT_EQ(link_name(e, LinkClass::kTagTagSame), "tag-tag, same robot");
}

TEST(MiluvFacts, LeverArmAndAnchorDistances) {
  const Experiment e = synthetic_experiment();
  ASSERT_TRUE(lever_arm_distance_m(e, 10, 11).has_value());
  EXPECT_NEAR(*lever_arm_distance_m(e, 10, 11), 0.3, 1e-15);
  EXPECT_FALSE(lever_arm_distance_m(e, 10, 20).has_value());   // two robots
  EXPECT_FALSE(lever_arm_distance_m(e, 10, 1).has_value());    // an anchor
  EXPECT_NEAR(*anchor_distance_m(e, 1, 4), 3.0, 1e-15);
  EXPECT_FALSE(anchor_distance_m(e, 1, 10).has_value());
}

TEST(MiluvFacts, EpochGraphAddsOnlyTheAskedKnownDistances) {
  const Experiment e = synthetic_experiment();
  DistanceMatrices dm;
  dm.nodes = {0, 1, 2, 10, 11, 20};
  dm.n_anchors = 3;
  EpochMatrices ep;
  const int n = 6;
  ep.measured_m = Eigen::MatrixXd::Zero(n, n);
  ep.mask = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(n, n, false);
  ep.measured_m(0, 3) = ep.measured_m(3, 0) = 2.5;  // anchor 0 - tag 10, measured
  ep.mask(0, 3) = ep.mask(3, 0) = true;
  const EpochGraph none = epoch_graph(e, dm, ep, {.lever_arms = false, .anchor_anchor = false});
  EXPECT_EQ(none.links_measured, 1);
  EXPECT_EQ(none.links_added, 0);
  EXPECT_EQ(none.weight.sum(), 2.0);
  EXPECT_EQ(none.is_tag, (std::vector<bool>{false, false, false, true, true, true}));
  const EpochGraph lever = epoch_graph(e, dm, ep);  // default: lever arms only
  EXPECT_EQ(lever.links_added, 1);
  EXPECT_EQ(lever.weight(3, 4), 1.0);
  EXPECT_NEAR(lever.range_m(4, 3), *lever_arm_distance_m(e, 10, 11), 1e-15);
  EXPECT_EQ(lever.weight(3, 5), 0.0);  // tags of two robots: no known distance
  const EpochGraph both = epoch_graph(e, dm, ep, {.lever_arms = true, .anchor_anchor = true});
  EXPECT_EQ(both.links_added, 4);  // 3 anchor pairs + 1 lever arm
  EXPECT_NEAR(both.range_m(0, 2), 2.0, 1e-15);
  EXPECT_EQ(both.range_m(0, 3), 2.5);  // a measured link is never overwritten
}

TEST(MiluvFacts, RealExperimentCarriesItsNlosSet) {
  SKIP_WITHOUT_DATA();
  const Experiment e = read_experiment(kExp);
  EXPECT_EQ(e.name, "cirObstacles_3_random_0");
  EXPECT_EQ(e.nlos_anchors, (std::set<int>{1, 3, 4}));
  // The lever arms of tags.yaml: each robot's two tags are a fixed distance apart.
  for (const auto& [a, b] : {std::pair{10, 11}, std::pair{20, 21}, std::pair{30, 31}}) {
    const auto d = lever_arm_distance_m(e, a, b);
    ASSERT_TRUE(d.has_value()) << a;
    EXPECT_GT(*d, 0.1) << a;
    EXPECT_LT(*d, 1.0) << a;
  }
}

// The evaluation against the mocap (miluv_eval.hpp).
TEST(MiluvEval, ErrorSummaryIsRobust) {
  // 10 errors of -0.05 m, 9 of 0.15 m and one 10 m outlier.
  std::vector<double> e;
  for (int k = 0; k < 19; ++k) e.push_back(0.05 + (k % 2 ? 0.1 : -0.1));
  e.push_back(10.0);
  const ErrorSummary s = summarize_errors(e, 3);
  EXPECT_EQ(s.n, 20u);
  EXPECT_EQ(s.gated, 3u);
  EXPECT_EQ(s.outliers, 1u);
  EXPECT_NEAR(s.median, 0.05, 1e-12);        // type 7: between the 10th (-0.05) and 11th (0.15)
  EXPECT_NEAR(s.rsigma, 1.4826 * 0.1, 1e-12);  // every inlier 0.1 from the median
  EXPECT_NEAR(s.bias_in, 0.85 / 19, 1e-12);
  EXPECT_GT(s.sigma, 2.0);
  const ErrorSummary t = summarize_errors(std::vector<double>{1, 2, 3, 4, 100});
  EXPECT_NEAR(t.median, 3, 1e-12);
  EXPECT_NEAR(t.rsigma, 1.4826, 1e-12);  // |x - 3| = 2 1 0 1 97: MAD 1
  EXPECT_EQ(t.outliers, 1u);
  EXPECT_NEAR(t.bias_in, 2.5, 1e-12);
  EXPECT_EQ(summarize_errors(std::vector<double>{}).n, 0u);
}

TEST(MiluvEval, PassiveGroupsPartitionTheMeasurements) {
  SKIP_WITHOUT_DATA();
  const Experiment e = read_experiment(kExp);
  const PassiveEvaluation ev = evaluate_passive(e);
  ASSERT_EQ(ev.rows.size(), e.passive.size());
  ASSERT_EQ(ev.groups.back(), "all");
  std::size_t anchors = 0, n_ok = 0, n_truth = 0;
  for (const std::string& g : ev.groups)
    if (g.rfind("anchor ", 0) == 0 && ev.error_m.count(g)) anchors += ev.error_m.at(g).size();
  const auto size = [&](const std::string& g) {
    return ev.error_m.count(g) ? ev.error_m.at(g).size() : std::size_t{0};
  };
  EXPECT_EQ(anchors, size("LOS anchors (0,2,5)") + size("NLOS anchors (1,3,4)"));
  EXPECT_EQ(size("all"), anchors + size("tag responders"));
  for (std::size_t k = 0; k < ev.rows.size(); ++k) {
    const PassiveEval& p = ev.rows[k];
    n_truth += p.truth;
    if (p.truth && p.m.status == uwb::sync::PassiveTdoaStatus::kOk) ++n_ok;
  }
  EXPECT_EQ(size("all"), n_ok);
  EXPECT_EQ(n_truth + ev.no_truth, e.passive.size());
  std::size_t statuses = 0;
  for (const auto& [name, count] : ev.by_status) statuses += count;
  EXPECT_EQ(statuses, e.passive.size());
  EXPECT_EQ(ev.lag_s.size(), e.passive.size());
}

TEST(MiluvEval, RangesRecomputedAndCoverageConsistent) {
  SKIP_WITHOUT_DATA();
  const Experiment e = read_experiment(kExp);
  const RangeRecomputation rc = recompute_ranges(e, 5e-3);
  EXPECT_EQ(rc.within, e.ranges.size());
  EXPECT_EQ(rc.dev_mm.size() + rc.not_ok, e.ranges.size());
  EXPECT_EQ(rc.wrapped_rows.size(), 3u);  // the three ifo003 rows (MiluvRanges above)
  const RangeErrors re = range_errors(e);
  std::size_t by_class = 0;
  for (const auto& [c, v] : re.error_m) by_class += v.size();
  EXPECT_EQ(by_class, re.all_m.size());
  EXPECT_EQ(re.all_m.size() + re.no_truth, e.ranges.size());
  EXPECT_LT(re.gt_dev_max_m, 1e-4);
  const DistanceMatrices dm = build_distance_matrices(e, {});
  const MatrixCoverage c = matrix_coverage(e, dm);
  std::size_t possible = 0, present = 0, links = 0;
  for (const auto& [k, v] : c.possible) possible += v;
  for (const auto& [k, v] : c.present_sum) present += v;
  for (const EpochMatrices& ep : dm.epochs) links += ep.links();
  EXPECT_EQ(possible, dm.nodes.size() * (dm.nodes.size() - 1) / 2);
  EXPECT_EQ(present, links);
  EXPECT_EQ(c.measured.count(LinkClass::kAnchorAnchor), 0u);  // anchors never range
  EXPECT_LE(c.connected, c.nonempty);
}

}  // namespace
