// Hanyang dataset reader and the authors' evaluation protocol. Tests on the real data skip with
// a message when ../shared/data/hanyang is absent; the malformed-row and summary-row tests use
// files they write themselves.
#include "uwb/io/hanyang.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "uwb/filter/fix_tracker.hpp"
#include "uwb/filter/range_track.hpp"
#include "uwb/model/channel_defaults.hpp"
#include "uwb/solve/epochs.hpp"
#include "uwb/solve/range_tracker.hpp"
#include "uwb/solve/track_error.hpp"

namespace fs = std::filesystem;
using namespace uwb;
using namespace uwb::io::hanyang;

namespace {

const fs::path kHanyang = fs::path(UWB_DATA_DIR) / "hanyang";
const fs::path kLos = kHanyang / "Dynamic_measurements" / "LOS";

#define SKIP_WITHOUT_DATA()                                                                \
  do {                                                                                     \
    if (!fs::is_directory(kHanyang))                                                       \
      GTEST_SKIP() << "Hanyang dataset not found at " << kHanyang                          \
                   << " (expected ../shared/data/hanyang next to the repository)";         \
  } while (false)

// The 1 mm tolerance of the issue: our protocol must give the authors' figure to 1 mm.
constexpr double kPublishedTol_m = 1e-3;
// Tag antenna above the RTK reference point: the authors' script adds 1 m to the truth z
// before its 3-D error (`estimated_z + 1`), which is how their 3-D figures reproduce.
constexpr double kAuthorsTruthZOffset_m = 1.0;

struct Scored {
  double ls_2d, eskf_2d, ls_3d, eskf_3d;
};

Scored score_published(const DynamicCase& c) {
  const auto w = protocol_window(c.truth, c.trajectory);
  EXPECT_TRUE(w.has_value());
  const auto truth = protocol_truth(c.truth, *w);
  solve::TrackErrorOptions o;
  o.truth_z_offset_m = kAuthorsTruthZOffset_m;
  const auto ls = solve::track_error(truth, in_window(c.ls, *w), o);
  const auto eskf = solve::track_error(truth, in_window(c.eskf, *w), o);
  return {ls.stats_2d.rmse, eskf.stats_2d.rmse, ls.stats_3d.rmse, eskf.stats_3d.rmse};
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("uwb_hanyang_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

}  // namespace

TEST(HanyangProtocol, ReproducesPublishedLsRmse2dCase1To1mm) {
  SKIP_WITHOUT_DATA();
  const DynamicCase c = read_dynamic_case(kLos / "Trajectory_A" / "Case_1");
  const auto w = protocol_window(c.truth, c.trajectory);
  ASSERT_TRUE(w.has_value());
  const auto err = solve::track_error(protocol_truth(c.truth, *w), in_window(c.ls, *w));
  // RMSD_results.txt: "LS RMSE_2d: 1.0383547322536963"
  EXPECT_NEAR(err.stats_2d.rmse, 1.0383547322536963, kPublishedTol_m);
  EXPECT_EQ(err.stats_2d.n, 1352u);
}

TEST(HanyangProtocol, ReproducesEveryPublishedFigureOfEveryLosCase) {
  SKIP_WITHOUT_DATA();
  for (const char* name : {"Trajectory_A/Case_1", "Trajectory_A/Case_2", "Trajectory_B/Case_3",
                           "Trajectory_B/Case_4"}) {
    SCOPED_TRACE(name);
    const DynamicCase c = read_dynamic_case(kLos / name);
    const PublishedRmse pub = read_rmsd_results(kLos / name / "RMSD_results.txt");
    ASSERT_TRUE(pub.ls_2d && pub.eskf_2d && pub.ls_3d && pub.eskf_3d);
    const Scored s = score_published(c);
    EXPECT_NEAR(s.ls_2d, *pub.ls_2d, kPublishedTol_m);
    EXPECT_NEAR(s.eskf_2d, *pub.eskf_2d, kPublishedTol_m);
    EXPECT_NEAR(s.ls_3d, *pub.ls_3d, kPublishedTol_m);
    EXPECT_NEAR(s.eskf_3d, *pub.eskf_3d, kPublishedTol_m);
  }
}

TEST(HanyangProtocol, WindowRuleOnSyntheticTruth) {
  std::vector<TruthRecord> tr;
  auto add = [&](double t, double x, double y) { tr.push_back({t, "tag", x, y, 0.0, {}}); };
  add(0, 0, 0);
  add(1, 49.0, 0);     // not yet x > 49.3
  add(2, 49.5, -4.9);  // start (A)
  add(3, 30, 4);
  add(4, 11.9, 3.5);   // end (A)
  add(5, 11.0, 3.6);
  const auto w = protocol_window(tr, Trajectory::kA);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->t_start, 2);
  EXPECT_EQ(w->t_end, 4);
  EXPECT_FALSE(protocol_window(tr, Trajectory::kB).has_value());
  tr[3].z = 0.5;  // |z| >= 0.5 is dropped
  EXPECT_EQ(protocol_truth(tr, *w).size(), 2u);
}

TEST(HanyangReader, CaseHasFourAnchorsWithPositionsFromTheFiles) {
  SKIP_WITHOUT_DATA();
  const DynamicCase c = read_dynamic_case(kLos / "Trajectory_A" / "Case_1");
  ASSERT_EQ(c.site.anchors.size(), 4u);
  EXPECT_EQ(c.site.anchors[0].id, "A3");
  EXPECT_EQ(c.site.anchors[3].id, "A12");
  EXPECT_EQ(c.site.anchors[3].p_world, Vec3(0.69, 0.87, 0.5));
  EXPECT_EQ(c.trajectory, Trajectory::kA);
  EXPECT_EQ(c.ranges.size(), 1917u + 2134u + 2194u + 2160u);
  for (std::size_t i = 1; i < c.ranges.size(); ++i) ASSERT_LE(c.ranges[i - 1].t, c.ranges[i].t);
  EXPECT_EQ(c.truth.size(), 1881u);
  EXPECT_EQ(c.ls.size(), 2235u);  // CRLF line ends handled
}

TEST(HanyangReader, MalformedRangeRowNamesFileLineAndColumn) {
  const fs::path p = temp_dir("malformed") / "A3.csv";
  write(p,
        "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,field.rssi_fp\n"
        "1734501485317590607,1734501485317395687,3,2.5775,0.87,1.97,7.30,-79.71,-80.75\n"
        "1734501485417273454,1734501485416840553,3,2.5775,0.87,1.97,7.3x1,-79.45,-80.72\n");
  try {
    read_anchor_file(p);
    FAIL() << "a malformed range cell must throw";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "field.distanceFromTag");
    EXPECT_NE(std::string(e.what()).find("7.3x1"), std::string::npos) << e.what();
  }
  // Lenient: the bad row is skipped and counted, the good one kept.
  io::ReadReport rep;
  const AnchorRanges a = read_anchor_file(p, io::ReadOptions{.lenient = true}, &rep);
  EXPECT_EQ(a.ranges.size(), 1u);
  EXPECT_EQ(rep.skipped, 1u);
}

TEST(HanyangReader, AnchorThatMovesWithinAFileIsRejected) {
  const fs::path p = temp_dir("moving") / "A5.csv";
  write(p,
        "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,field.rssi_fp\n"
        "1,1,5,2.5,0.8,1.9,7.3,-79,-80\n"
        "2,2,5,2.6,0.8,1.9,7.3,-79,-80\n");
  try {
    read_anchor_file(p);
    FAIL() << "a moving anchor must throw";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "field.x");
  }
}

TEST(HanyangReader, TruncatedRowMissingColumnNamesTheColumn) {
  const fs::path p = temp_dir("short") / "trajectory.csv";
  write(p, "timestamp,x,y,z,heading_degrees\n1.7e18,1,2,0,0\n1.8e18,1,2\n");
  try {
    read_trajectory(p);
    FAIL() << "a short row must throw";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "z");
  }
}

// Issue 22 part 2: devices log `-inf`, `nan`, `inf` or nothing for a power reading when the
// frame's power register reads zero. field.rssi / field.rssi_fp are optional (no pipeline uses
// them): such a cell is read as missing, counted per file and field, and the range is kept.
// On the code before the fix the first row threw "field.rssi: must be finite".
TEST(HanyangReader, NonFiniteOrEmptyPowerIsMissingCountedAndTheRangeKept) {
  const fs::path p = temp_dir("power") / "A5.csv";
  write(p,
        "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,field.rssi_fp\n"
        "1,1000000000,5,2.5775,-0.87,1.97,6.15,-inf,-80.97\n"
        "2,1100000000,5,2.5775,-0.87,1.97,6.16,nan,-inf\n"
        "3,1200000000,5,2.5775,-0.87,1.97,6.17,inf,\n"
        "4,1300000000,5,2.5775,-0.87,1.97,6.18,,-nan\n"
        "5,1400000000,5,2.5775,-0.87,1.97,6.19,-79.85,-80.66\n");
  io::ReadReport rep;
  const AnchorRanges a = read_anchor_file(p, {}, &rep);  // strict: nothing to stop on
  ASSERT_EQ(a.ranges.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(a.ranges[i].range_m, 6.15 + 0.01 * double(i), 1e-12);
  EXPECT_FALSE(a.ranges[0].rssi_dbm.has_value());
  EXPECT_DOUBLE_EQ(*a.ranges[0].fp_dbm, -80.97);
  EXPECT_FALSE(a.ranges[1].rssi_dbm || a.ranges[1].fp_dbm);
  EXPECT_FALSE(a.ranges[2].rssi_dbm || a.ranges[2].fp_dbm);
  EXPECT_FALSE(a.ranges[3].rssi_dbm || a.ranges[3].fp_dbm);
  EXPECT_DOUBLE_EQ(*a.ranges[4].rssi_dbm, -79.85);
  EXPECT_EQ(rep.records, 5u);
  EXPECT_EQ(rep.skipped, 0u);
  EXPECT_EQ(rep.missing(p.string(), "field.rssi"), 4u);
  EXPECT_EQ(rep.missing(p.string(), "field.rssi_fp"), 3u);
  EXPECT_EQ(rep.missing_total(), 7u);
  EXPECT_NE(rep.summary().find("4 field.rssi, 3 field.rssi_fp in " + p.string()), std::string::npos)
      << rep.summary();
  // A corrupt power cell is still an error: it is not a reading at all.
  write(p,
        "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,field.rssi_fp\n"
        "1,1000000000,5,2.5775,-0.87,1.97,6.15,-8x0,-80.97\n");
  try {
    read_anchor_file(p);
    FAIL() << "a corrupt rssi cell must throw";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.field(), "field.rssi");
  }
}

// The range is required: a non-finite or empty one is still an error naming file, line, field
// and rule, or (lenient) skipped and counted; its row's power cells are then not counted.
TEST(HanyangReader, NonFiniteRangeIsStillAnErrorOrSkippedLenient) {
  const fs::path p = temp_dir("bad_range") / "A9.csv";
  write(p,
        "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,field.rssi_fp\n"
        "1,1000000000,9,2.5775,-0.87,1.97,6.15,-79,-80\n"
        "2,1100000000,9,2.5775,-0.87,1.97,-inf,-inf,-80\n"
        "3,1200000000,9,2.5775,-0.87,1.97,,-79,-80\n"
        "4,1300000000,9,2.5775,-0.87,1.97,6.18,-79,-80\n");
  try {
    read_anchor_file(p);
    FAIL() << "a non-finite range must throw";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "field.distanceFromTag");
    EXPECT_EQ(e.kind(), "non-finite");
  }
  io::ReadReport rep;
  const AnchorRanges a = read_anchor_file(p, {.lenient = true}, &rep);
  EXPECT_EQ(a.ranges.size(), 2u);
  EXPECT_EQ(rep.skipped, 2u);
  EXPECT_EQ(rep.missing_total(), 0u);  // the -inf rssi of the skipped row is not counted
}

// CRLF line ends and a last row cut short by the recorder (no final newline): the row is
// dropped and counted as "truncated" even in strict mode; the rows before it are kept.
TEST(HanyangReader, CrlfAndTruncatedLastRowAreHandledAndCounted) {
  const fs::path p = temp_dir("crlf_cut") / "A3.csv";
  write(p,
        "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,field.rssi_fp\r\n"
        "1,1000000000,3,2.5775,0.87,1.97,7.30,-79.71,-80.75\r\n"
        "2,1100000000,3,2.5775,0.87,1.97,7.31,-79.45,\r\n"
        "3,1200000000,3,2.5775,0.87,1.9");
  io::ReadReport rep;
  const AnchorRanges a = read_anchor_file(p, {}, &rep);
  ASSERT_EQ(a.ranges.size(), 2u);
  EXPECT_DOUBLE_EQ(*a.ranges[0].fp_dbm, -80.75);  // no '\r' left in the last cell
  EXPECT_FALSE(a.ranges[1].fp_dbm.has_value());
  EXPECT_EQ(rep.missing(p.string(), "field.rssi_fp"), 1u);
  EXPECT_EQ(rep.skipped, 1u);
  EXPECT_EQ(rep.skipped_by_kind["truncated"], 1u);
  ASSERT_EQ(rep.first_errors.size(), 1u);
  EXPECT_NE(rep.first_errors[0].find(p.string() + ":4:"), std::string::npos) << rep.first_errors[0];
  // The same cut row in the middle of a file (newline-terminated) is an ordinary error.
  write(p,
        "%time,field.stamp,field.id,field.x,field.y,field.z,field.distanceFromTag,field.rssi,field.rssi_fp\n"
        "3,1200000000,3,2.5775,0.87,1.9\n"
        "1,1000000000,3,2.5775,0.87,1.97,7.30,-79.71,-80.75\n");
  EXPECT_THROW(read_anchor_file(p), io::InputError);
}

// heading_degrees (-> yaw_rad) is optional in the truth; x, y, z and the time are required.
TEST(HanyangReader, TruthHeadingIsOptionalPositionIsRequired) {
  const fs::path p = temp_dir("truth_nan") / "trajectory.csv";
  write(p, "timestamp,x,y,z,heading_degrees\n1.7e18,1,2,0,nan\n1.8e18,1,2,0,\n1.9e18,1,2,0,90\n");
  io::ReadReport rep;
  const auto tr = read_trajectory(p, {}, &rep);
  ASSERT_EQ(tr.size(), 3u);
  EXPECT_FALSE(tr[0].yaw_rad || tr[1].yaw_rad);
  EXPECT_NEAR(*tr[2].yaw_rad, 1.5707963267948966, 1e-12);
  EXPECT_EQ(rep.missing(p.string(), "heading_degrees"), 2u);
  write(p, "timestamp,x,y,z,heading_degrees\n1.7e18,1,nan,0,0\n");
  EXPECT_THROW(read_trajectory(p), io::InputError);
}

namespace {
const char* kStaticHeader =
    "timestamp,Transmission #,Reception #,maxNoise,Distance,Channel,FirstPathAmp1,FirstPathAmp2,"
    "FirstPathAmp3,Max Growth CIR,Rx Preamble Count,Standard Noise,RSSI(dBm),RSSI_fp(dBm),rtd_init,"
    "rtd_resp,resp_rx_ts,poll_tx_ts,resp_tx_ts,poll_rx_ts,anchor_id\r\n";
std::string static_row(double d) {
  return "1723714442.1,6642,6640,1236.0," + std::to_string(d) +
         ",5.0,14808.0,14198.0,9559.0,6759,230.0,48.0,-79.5,-81.03,72110257.0,72105904.0,"
         "-1482294179.0,-1554404436.0,-1156469637.0,-1228575541.0,12.0\r\n";
}
}  // namespace

TEST(HanyangStatic, StopsAtSummaryRowsAndTakesTruthFromThePath) {
  const fs::path p = temp_dir("static") / "LOS" / "height_62.5cm" / "10m.csv";
  write(p, std::string(kStaticHeader) + static_row(10.05) + static_row(10.07) + static_row(10.09) +
               "Distance Mean,10.07\r\nDistance Std,0.0163\r\nRSSI(dBm) Mean,-79.5\r\n"
               "RSSI(dBm) Std,0.0\r\nRSSI_fp(dBm) Mean,-81.03\r\nRSSI_fp(dBm) Std,0.0\r\n");
  const StaticFile f = read_static_file(p);
  ASSERT_EQ(f.range_m.size(), 3u);
  EXPECT_DOUBLE_EQ(f.range_m[2], 10.09);
  EXPECT_TRUE(f.had_summary);
  EXPECT_DOUBLE_EQ(*f.summary_mean_m, 10.07);
  EXPECT_DOUBLE_EQ(*f.summary_std_m, 0.0163);
  EXPECT_TRUE(f.los);
  EXPECT_DOUBLE_EQ(f.height_m, 0.625);
  EXPECT_DOUBLE_EQ(f.true_distance_m, 10.0);
}

TEST(HanyangStatic, CorruptAnchorCellIsAnErrorStrictAndCountedLenient) {
  const fs::path p = temp_dir("static_bad") / "NLOS" / "height_100.0cm" / "46m.csv";
  std::string bad = static_row(46.3);
  bad.replace(bad.rfind("12.0"), 4, "12anchor_id: 12");
  write(p, std::string(kStaticHeader) + static_row(46.2) + bad + "Distance Mean,46.2\r\n");
  try {
    read_static_file(p);
    FAIL() << "corrupt anchor_id must throw";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), "anchor_id");
  }
  io::ReadReport rep;
  const StaticFile f = read_static_file(p, io::ReadOptions{.lenient = true}, &rep);
  EXPECT_EQ(f.range_m.size(), 1u);
  EXPECT_EQ(rep.skipped, 1u);
  EXPECT_FALSE(f.los);
}

// The static files' RSSI(dBm) / RSSI_fp(dBm) are optional like the dynamic files' power.
TEST(HanyangStatic, NonFinitePowerIsMissingAndCounted) {
  const fs::path p = temp_dir("static_power") / "LOS" / "height_62.5cm" / "20m.csv";
  std::string row = static_row(20.1);
  row.replace(row.find("-79.5,-81.03"), 12, "-inf,");
  write(p, std::string(kStaticHeader) + static_row(20.0) + row + "Distance Mean,20.05\r\n");
  io::ReadReport rep;
  const StaticFile f = read_static_file(p, {}, &rep);
  ASSERT_EQ(f.range_m.size(), 2u);
  EXPECT_DOUBLE_EQ(f.range_m[1], 20.1);
  ASSERT_EQ(f.rssi_dbm.size(), 2u);
  EXPECT_DOUBLE_EQ(*f.rssi_dbm[0], -79.5);
  EXPECT_FALSE(f.rssi_dbm[1].has_value());
  EXPECT_FALSE(f.fp_dbm[1].has_value());
  EXPECT_EQ(rep.missing(p.string(), "RSSI(dBm)"), 1u);
  EXPECT_EQ(rep.missing(p.string(), "RSSI_fp(dBm)"), 1u);
}

TEST(HanyangStatic, RealFileMeanMatchesItsOwnSummaryRow) {
  SKIP_WITHOUT_DATA();
  const StaticFile f =
      read_static_file(kHanyang / "Static_measurements" / "LOS" / "height_100.0cm" / "10m.csv");
  ASSERT_TRUE(f.had_summary);
  ASSERT_GT(f.range_m.size(), 50u);
  double sum = 0;
  for (double r : f.range_m) sum += r;
  EXPECT_NEAR(sum / static_cast<double>(f.range_m.size()), *f.summary_mean_m, 1e-9);
}

// Regression: our ranges-only pipeline with the documented gating (the wiring of
// `uwbkit hanyang run --gated`: 0.1 s epochs, latest range per anchor, LOS channel model, 2-D
// with the tag height known, Gauss-Newton, range-jump + position-jump gates) must beat the
// authors' published LS 2-D RMSE on every LOS case, scored with their protocol.
// The LOS cases' fixes with the pipeline of docs/validation.md: 2-D at the known tag height,
// the LOS bias model, the given gates; the scored errors and the in-window epoch count.
struct LosRun {
  PublishedRmse pub;
  solve::TrackError err;
  std::size_t epochs_in = 0;
};

template <class Post>
LosRun run_los_case(const char* name, const solve::RangeTrackerOptions& t, Post post) {
  LosRun out;
  const DynamicCase c = read_dynamic_case(kLos / name);
  out.pub = read_rmsd_results(kLos / name / "RMSD_results.txt");
  solve::EpochOptions eo;
  eo.window_s = kEpochWindow_s;
  eo.repeats = solve::Repeats::kLatest;
  solve::RangeTracker tracker(c.site, t);
  std::vector<double> epoch_t;
  const std::vector<PositionRecord> est = post(solve::track_epochs(tracker, c.ranges, eo, &epoch_t));
  const auto w = protocol_window(c.truth, c.trajectory);
  EXPECT_TRUE(w.has_value());
  if (!w) return out;
  out.err = solve::track_error(protocol_truth(c.truth, *w), in_window(est, *w));
  for (double te : epoch_t) out.epochs_in += (te >= w->t_start && te <= w->t_end) ? 1 : 0;
  return out;
}

solve::RangeTrackerOptions los_options() {
  solve::RangeTrackerOptions t;
  t.solve.dim = 2;
  t.solve.known_height_m = kTagAntennaHeight_m;
  t.bias = model::kHanyangLosBias;
  t.sigma = model::kHanyangLosSigma;
  return t;
}

constexpr const char* kLosCases[] = {"Trajectory_A/Case_1", "Trajectory_A/Case_2", "Trajectory_B/Case_3",
                                     "Trajectory_B/Case_4"};

TEST(HanyangPipeline, GatedRangesOnlyBeatsPublishedLsOnEveryLosCase) {
  SKIP_WITHOUT_DATA();
  solve::RangeTrackerOptions t = los_options();
  t.range_jump_m = kRangeJumpGate_m;
  t.position_jump_m = kPositionJumpGate_m;
  t.max_speed_mps = kMaxWalkSpeed_mps;
  t.reopen_after = kGateReopenAfter;
  for (const char* name : kLosCases) {
    SCOPED_TRACE(name);
    const LosRun r = run_los_case(name, t, [](std::vector<PositionRecord> v) { return v; });
    ASSERT_TRUE(r.pub.ls_2d.has_value());
    // At least 70 % of the in-window epochs must give a scored fix (no winning by silence).
    EXPECT_GE(static_cast<double>(r.err.stats_2d.n), 0.7 * static_cast<double>(r.epochs_in));
    EXPECT_LT(r.err.stats_2d.rmse, *r.pub.ls_2d) << "ours " << r.err.stats_2d.rmse << " m vs LS "
                                                 << *r.pub.ls_2d << " m";
  }
}

// Issue 5 section 4: the per-epoch fixes (no range or position gates) through the tracking
// filter (filter::FixTracker, constant velocity, q = 1, its chi-square gate) beat the published
// ESKF, which used an IMU, on every LOS case with ranges only, and keep >= 75 % of the epochs.
TEST(HanyangPipeline, TrackedRangesOnlyBeatPublishedEskfOnEveryLosCase) {
  SKIP_WITHOUT_DATA();
  const auto tracked = [](std::vector<PositionRecord> fixes) {
    filter::FixTracker<2> kf;
    for (PositionRecord& f : fixes) {
      const auto e = kf.push(f.t, Eigen::Vector2d(f.x, f.y), unpack_cov(f.cov).topLeftCorner<2, 2>());
      f.x = e.p.x();
      f.y = e.p.y();
    }
    return fixes;
  };
  for (const char* name : kLosCases) {
    SCOPED_TRACE(name);
    const LosRun r = run_los_case(name, los_options(), tracked);
    ASSERT_TRUE(r.pub.eskf_2d.has_value());
    std::printf("%s: tracked RMSE %.3f m over %zu fixes (%.1f %% of epochs), published ESKF %.3f m\n", name,
                r.err.stats_2d.rmse, r.err.stats_2d.n,
                100.0 * static_cast<double>(r.err.stats_2d.n) / static_cast<double>(r.epochs_in), *r.pub.eskf_2d);
    EXPECT_GE(static_cast<double>(r.err.stats_2d.n), 0.75 * static_cast<double>(r.epochs_in));
    EXPECT_LT(r.err.stats_2d.rmse, *r.pub.eskf_2d);
  }
}

// ---- issue 22 part 4: held scoring at the authors' LS instants; part 6: NEES ----------------

// The instants of the held score: the authors' LS timestamps inside the protocol window.
std::vector<double> ls_instants(const DynamicCase& c, const EvalWindow& w) {
  std::vector<double> t;
  for (const auto& p : in_window(c.ls, w)) t.push_back(p.t);
  return t;
}

// The held score on published tracks alone (an oracle independent of our pipelines): LS held
// at its own instants is LS's own published figure, and the ESKF held at the LS instants gives
// the 1.041 / 0.917 / 0.463 / 0.422 m.
TEST(HanyangHeld, PublishedLsHeldAtItsOwnInstantsIsItsPublishedFigureAndEskfHeldIsKnown) {
  SKIP_WITHOUT_DATA();
  const double eskf_held[] = {1.041, 0.917, 0.463, 0.422};
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(kLosCases[i]);
    const DynamicCase c = read_dynamic_case(kLos / kLosCases[i]);
    const PublishedRmse pub = read_rmsd_results(kLos / kLosCases[i] / "RMSD_results.txt");
    const auto w = protocol_window(c.truth, c.trajectory);
    ASSERT_TRUE(w.has_value());
    const auto truth = protocol_truth(c.truth, *w);
    const auto inst = ls_instants(c, *w);
    const auto ls = solve::held_track_error(truth, c.ls, inst);
    EXPECT_EQ(ls.n_missing, 0u);
    EXPECT_NEAR(ls.err.stats_2d.rmse, *pub.ls_2d, kPublishedTol_m);
    const auto eskf = solve::held_track_error(truth, c.eskf, inst);
    EXPECT_NEAR(eskf.err.stats_2d.rmse, eskf_held[i], 0.5e-3 + 1e-9);
  }
}

// Regression (issue 22 part 4): the pipeline `uwbkit hanyang run` uses by default
// (filter::RangeTrack with the documented constants, ranges only) beats the published LS and
// the published ESKF (with its IMU) on both scores on every LOS case: on its own estimates
// against the published figures, and held at the LS instants against LS and the ESKF held the
// same way. Today's best per-epoch pipeline (--track) fails this held: B3 0.543 > LS 0.522 and
// A2 / B3 above the held ESKF. Also prints the 2-D NEES of its covariances (part 6; target
// mean 2 +/- 20 %, <= 1 % outside the 99.7 % ellipse, not reached on every case: see
// docs/validation.md).
TEST(HanyangPipeline, DefaultRangeTrackBeatsLsAndEskfOnBothScoresOnEveryLosCase) {
  SKIP_WITHOUT_DATA();
  filter::RangeTrackOptions o;
  o.solve.dim = 2;
  o.solve.known_height_m = kTagAntennaHeight_m;
  o.bias = model::kHanyangLosBias;
  o.range_sigma_m = kWalkingRangeSigma_m;
  o.range_delay_s = kRangeAverageDelay_s;
  o.q_m2ps3 = kWalkingAccelDensity_m2ps3;
  o.start_window_s = kEpochWindow_s;
  for (const char* name : kLosCases) {
    SCOPED_TRACE(name);
    const DynamicCase c = read_dynamic_case(kLos / name);
    const PublishedRmse pub = read_rmsd_results(kLos / name / "RMSD_results.txt");
    const auto w = protocol_window(c.truth, c.trajectory);
    ASSERT_TRUE(w.has_value());
    const auto truth = protocol_truth(c.truth, *w);
    filter::RangeTrack track(c.site, o);
    const std::vector<PositionRecord> est = filter::track_ranges(track, c.ranges);
    const auto in = in_window(est, *w);
    const auto own = solve::track_error(truth, in);
    const auto inst = ls_instants(c, *w);
    const auto held = solve::held_track_error(truth, est, inst, {}, kLongHold_s);
    const auto eskf_held = solve::held_track_error(truth, c.eskf, inst);
    const auto nees = solve::nees_2d_stats(truth, in);
    std::printf("%s: own %.3f m, held %.3f m (missing %zu, %.1f %% held > 0.5 s); LS %.3f, ESKF %.3f, "
                "ESKF held %.3f; NEES mean %.2f, %.2f %% outside 99.7 %%\n",
                name, own.stats_2d.rmse, held.err.stats_2d.rmse, held.n_missing,
                100.0 * static_cast<double>(held.n_held_long) / static_cast<double>(held.err.stats_2d.n),
                *pub.ls_2d, *pub.eskf_2d, eskf_held.err.stats_2d.rmse, nees.mean,
                100.0 * nees.outside);
    EXPECT_LT(own.stats_2d.rmse, *pub.ls_2d);
    EXPECT_LT(own.stats_2d.rmse, *pub.eskf_2d);
    EXPECT_LT(held.err.stats_2d.rmse, *pub.ls_2d);
    EXPECT_LT(held.err.stats_2d.rmse, eskf_held.err.stats_2d.rmse);
    // Almost every LS instant is scored: missing only before our first start.
    EXPECT_LE(held.n_missing, inst.size() / 100);
    EXPECT_EQ(held.n_held_long, 0u);
  }
}

// Regression (issue 22 part 6): the consider range biases of filter::RangeTrack (on by default)
// make its covariance honest where the plain EKF's is optimistic. Without them, B4 has 3.7 % of
// its estimates outside their 99.7 % ellipse and B3 / B4 a mean NEES of 3.4 / 3.2; with them
// every case has <= 1 % outside and a mean NEES <= 2.4 (the upper edge of 2 +/- 20 %), at an
// RMSE no more than 3 % above the plain EKF's. The lower edge (1.6) is not reached on the A
// cases (A1 1.45, A2 0.89: there the covariance is pessimistic; docs/validation.md).
TEST(HanyangPipeline, ConsiderBiasesMakeTheRangeTrackCovarianceHonestOnEveryLosCase) {
  SKIP_WITHOUT_DATA();
  filter::RangeTrackOptions o;
  o.solve.dim = 2;
  o.solve.known_height_m = kTagAntennaHeight_m;
  o.bias = model::kHanyangLosBias;
  o.range_sigma_m = kWalkingRangeSigma_m;
  o.range_delay_s = kRangeAverageDelay_s;
  o.q_m2ps3 = kWalkingAccelDensity_m2ps3;
  o.start_window_s = kEpochWindow_s;
  filter::RangeTrackOptions plain = o;
  plain.consider_anchor_sigma_m = 0;
  plain.consider_common_sigma_m = 0;
  bool plain_fails_somewhere = false;
  for (const char* name : kLosCases) {
    SCOPED_TRACE(name);
    const DynamicCase c = read_dynamic_case(kLos / name);
    const auto w = protocol_window(c.truth, c.trajectory);
    ASSERT_TRUE(w.has_value());
    const auto truth = protocol_truth(c.truth, *w);
    const auto run = [&](const filter::RangeTrackOptions& opts) {
      filter::RangeTrack track(c.site, opts);
      return in_window(filter::track_ranges(track, c.ranges), *w);
    };
    const auto with = run(o), without = run(plain);
    const auto n_with = solve::nees_2d_stats(truth, with), n_without = solve::nees_2d_stats(truth, without);
    const double rmse_with = solve::track_error(truth, with).stats_2d.rmse;
    const double rmse_without = solve::track_error(truth, without).stats_2d.rmse;
    std::printf("%s: NEES mean %.2f, %.2f %% outside 99.7 %% (plain EKF %.2f, %.2f %%); RMSE %.3f m "
                "(plain %.3f m)\n", name, n_with.mean, 100.0 * n_with.outside, n_without.mean,
                100.0 * n_without.outside, rmse_with, rmse_without);
    EXPECT_LE(n_with.outside, 0.01);
    EXPECT_LE(n_with.mean, 2.4);
    EXPECT_LE(rmse_with, 1.03 * rmse_without);
    if (n_without.outside > 0.01 || n_without.mean > 2.4) plain_fails_somewhere = true;
  }
  EXPECT_TRUE(plain_fails_somewhere) << "the plain EKF no longer fails: the data or the test changed";
}
