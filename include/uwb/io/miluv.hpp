/// @file miluv.hpp
/// Reader for the MILUV multi-robot UWB dataset (Shalaby et al. 2024, Univ. Toronto DECAR;
/// `../shared/data/miluv`, see its README and docs/validation.md): the DS-TWR ranges with their
/// raw stamps, the passive-listening stamps, the motion-capture poses and the devkit's anchor and
/// tag-lever-arm configuration; and per-epoch distance matrices of the ranges with their truth.
///
/// Layout: `<experiment>/ifo00{1,2,3}/` (one folder per robot) and `devkit/config/` beside the
/// experiments. What the columns hold (checked against the data, docs/validation.md):
/// - `uwb_passive.csv`, one row per (listener, overheard DS-TWR exchange): `my_id` the
///   listening tag P, `from_id` the initiator I, `to_id` the responder R (a tag or an anchor
///   0-5); `rx1 rx2 rx3` P's receive times of msg 1 (I's poll) and msgs 2, 3 (R's two
///   replies), ns on P's clock, antenna-delay calibrated (`rx*_raw` before), from a 32-bit
///   on-air counter (2^32 ticks = 67.2 ms) that the devkit unwrapped, sometimes with a spurious
///   extra wrap (intervals must be taken modulo the period); `skew1..3` P's carrier-frequency
///   offset readings on the three receptions (ppm, P's rate minus the transmitter's);
///   `tx1_n rx1_n tx2_n rx2_n tx3_n rx3_n` the exchange's own stamps (ns; tx1, rx2, rx3 on I's
///   clock, rx1, tx2, tx3 on R's), `skew1_n` R's CFO on msg 1, `skew2_n` I's on msg 2,
///   `range_n` the calibrated DS-TWR range, `gt_range_n` its mocap truth, `timestamp` (the
///   listener's ROS record time) and `timestamp_n` (the exchange's), seconds since the epoch
///   of `timeshift.yaml`; predict at `timestamp_n`. A row is written into the
///   folder of every robot that carries I or R, so an exchange between two robots appears
///   twice: read_experiment keeps one.
/// - `uwb_range.csv`, one row per DS-TWR exchange between initiator `from_id` I (always a tag)
///   and responder `to_id` R (a tag of another robot or an anchor 0-5): `tx1 rx1 tx2 rx2 tx3 rx3`
///   (ns, antenna-delay calibrated; tx1, rx2, rx3 on I's clock, rx1, tx2, tx3 on R's), `range`
///   (m) = the DS-TWR time of flight from those stamps times 299702547 m/s (to 3e-9 m: the
///   calibration is in the stamps, not in the range), `gt_range` (the mocap range, lever arms
///   included), `bias` = range - gt_range, `std`, `fpp1 fpp2`, `skew1 skew2` (copied into
///   uwb_passive.csv as `skew1_n skew2_n`), the `*_raw` (uncalibrated) versions, the robots'
///   mocap poses as "[x y z]" strings, `pair` as a quoted "(I, R)" (the one quoted cell, with a
///   comma inside), and `timestamp` (s, the exchange's record time: the mocap there reproduces
///   `gt_range`). An exchange between two robots is in both robots' folders, with identical
///   cells: read_experiment keeps one (123 of the 440 rows of cirObstacles_3_random_0).
/// - `mocap.csv`: `timestamp` (s), `pose.position.x,y,z` (m, world), `pose.orientation.x,y,z,w`
///   (the body-to-world rotation: a tag is at p + R(q) arm, which reproduces `gt_range` of
///   uwb_range.csv to 1e-7 m).
/// - `devkit/config/uwb/anchors.yaml`: per constellation, anchor id -> "[x, y, z]" (m, world);
///   `tags.yaml`: robot -> tag id -> "[x, y, z]" lever arm (m, body); `experiments.csv` names
///   each experiment's constellation.
///
/// Every malformed cell throws InputError naming file, 1-based line, column and rule (or,
/// lenient, is skipped and counted in a ReadReport).
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "uwb/core/constants.hpp"
#include "uwb/core/types.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io::miluv {

/// Speed of light the devkit turns a time of flight into `range` with (its calibration package
/// pyuwbcalib): 299702547 m/s, the in-air value c / 1.0003. Checked: `range` = tof * this to
/// 3e-9 m on every row of cirObstacles_3_random_0; with the vacuum value (kSpeedOfLight_mps) the
/// recomputed range is 0.03 % longer (0.3 to 2.3 mm there).
inline constexpr double kDevkitSpeedOfLight_mps = 299'702'547.0;

/// Period of the 32-bit on-air DW1000 stamps, in ns: 2^32 ticks of 15.65 ps = 67.2 ms.
inline constexpr double kOnAirPeriod_ns = static_cast<double>(kDwOnAirModulus) * kDwTick_s * 1e9;

/// The six stamps of one three-message DS-TWR exchange (ns): msg 1 I -> R (tx1 on I's clock,
/// rx1 on R's), msgs 2 and 3 R -> I (tx2, tx3 on R's clock, rx2, rx3 on I's).
struct DsTwrStamps {
  double tx1_ns = 0, rx1_ns = 0, tx2_ns = 0, rx2_ns = 0, tx3_ns = 0, rx3_ns = 0;
};

/// The recomputed exchange.
struct DsTwrRange {
  double tof_ns = 0;   ///< time of flight on I's clock
  double range_m = 0;  ///< tof * c
  /// Whole on-air periods removed from the four intervals Ra1 = rx2 - tx1, Ra2 = rx3 - rx2,
  /// Db1 = tx2 - rx1, Db2 = tx3 - tx2 (sum of |k| over them; 0 for a clean row).
  int wraps = 0;
  bool ok = true;      ///< false when Db2 is 0 after unwrapping (no rate ratio): range_m is 0
};

/// DS-TWR time of flight from the raw stamps with the data README's formula
/// `tof = (Ra1 - Ra2 / Db2 * Db1) / 2` (the double-responder-reply scheme: Ra2 / Db2 is I's
/// clock rate over R's), each interval first reduced modulo `period_ns` into [0, period_ns), which
/// removes any whole number of 32-bit wraps between two stamps of the exchange (every interval of
/// an exchange is ~0.3-1.5 ms, far below one period).
DsTwrRange ds_twr_range(const DsTwrStamps& s, double c_mps = kDevkitSpeedOfLight_mps,
                        double period_ns = kOnAirPeriod_ns);

/// One row of uwb_range.csv (see the header comment).
struct RangeRow {
  std::size_t line = 0;  ///< 1-based line in `file`
  std::string file;
  std::string robot;     ///< the robot folder it was read from (e.g. "ifo001")
  double t_s = 0;        ///< `timestamp`: the exchange's record time [s]
  int initiator = 0;     ///< `from_id` (I)
  int responder = 0;     ///< `to_id` (R)
  DsTwrStamps stamps;    ///< `tx1 rx1 tx2 rx2 tx3 rx3` [ns]
  double range_m = 0;    ///< `range`: calibrated DS-TWR range
  // Optional (no pipeline needs them): empty or non-finite cells are read as missing, counted.
  std::optional<double> gt_range_m;   ///< `gt_range`: mocap truth between the two antennas
  std::optional<double> bias_m;       ///< `bias` = range - gt_range
  std::optional<double> range_raw_m;  ///< `range_raw`: from the uncalibrated stamps
  std::optional<double> std_m;        ///< `std`: the devkit's standard deviation of the range
  std::optional<double> fpp1_dbm, fpp2_dbm;  ///< first-path power
  std::optional<double> skew1_ppm, skew2_ppm;
};

/// Reads one uwb_range.csv (`robot` names the folder in the rows). Ids must be non-negative
/// integers and differ; `timestamp`, `range` and the six stamps are required (finite);
/// `gt_range bias range_raw std fpp1 fpp2 skew1 skew2` are optional (an empty or non-finite
/// cell is std::nullopt, counted in ReadReport::missing_optional). Quoted cells ("(11, 2)") may
/// hold commas. A last row cut short (no final newline) is skipped, kind "truncated".
std::vector<RangeRow> read_ranges(const std::filesystem::path& path, const std::string& robot = {},
                                  const ReadOptions& opts = {}, ReadReport* report = nullptr);

/// One row of uwb_passive.csv (ns stamps as in the file: see the header comment).
struct PassiveRow {
  std::size_t line = 0;        ///< 1-based line in `file`
  std::string file;
  double t_s = 0;              ///< `timestamp`: the listener's record time [s]
  /// `timestamp_n`: the exchange's record time [s]. This is the time of the exchange: the
  /// mocap at it reproduces `gt_range_n` to < 1e-5 m, while `timestamp` lags it by 0.13 s
  /// (median; up to 3.3 s) and is off by up to 0.5 m.
  double t_exchange_s = 0;
  int listener = 0;            ///< `my_id` (P)
  int initiator = 0;           ///< `from_id` (I)
  int responder = 0;           ///< `to_id` (R)
  double p1_ns = 0, p2_ns = 0, p3_ns = 0;           ///< `rx1 rx2 rx3`, P's clock
  double tx1_ns = 0, rx2_ns = 0, rx3_ns = 0;        ///< `tx1_n rx2_n rx3_n`, I's clock
  double rx1_ns = 0, tx2_ns = 0, tx3_ns = 0;        ///< `rx1_n tx2_n tx3_n`, R's clock
  double cfo1_ppm = 0, cfo2_ppm = 0, cfo3_ppm = 0;  ///< `skew1..3`: P's CFO on msgs 1-3
  double cfo_r1_ppm = 0;       ///< `skew1_n`: R's CFO on msg 1
  double cfo_i2_ppm = 0;       ///< `skew2_n`: I's CFO on msg 2
  // Optional (no pipeline needs them): empty or non-finite cells are read as missing, counted.
  std::optional<double> fpp1_dbm, fpp2_dbm, fpp3_dbm;  ///< P's first-path power on msgs 1-3
  std::optional<double> range_ir_m;     ///< `range_n`: the exchange's calibrated DS-TWR range
  std::optional<double> gt_range_ir_m;  ///< `gt_range_n`
};

/// Reads one uwb_passive.csv. Ids must be non-negative integers; the times, the nine stamps and
/// the CFO readings (`skew1..3`, `skew1_n`, `skew2_n`: `miluv passive --skew cfo` uses them)
/// are required (finite); `fpp1..3`, `range_n`, `gt_range_n` are optional (empty or non-finite:
/// std::nullopt, counted in ReadReport::missing_optional). A last row cut short is skipped,
/// kind "truncated".
std::vector<PassiveRow> read_passive(const std::filesystem::path& path,
                                     const ReadOptions& opts = {}, ReadReport* report = nullptr);

/// One motion-capture sample.
struct Pose {
  double t_s = 0;
  Vec3 p_world = Vec3::Zero();
  Eigen::Quaterniond world_q_body = Eigen::Quaterniond::Identity();  ///< normalised
};

/// Reads mocap.csv; the times must increase (InputError otherwise) and the quaternion must
/// have a norm within 1e-3 of 1 (it is then normalised).
std::vector<Pose> read_mocap(const std::filesystem::path& path, const ReadOptions& opts = {},
                             ReadReport* report = nullptr);

/// Pose at `t_s` by linear interpolation of the position and slerp of the attitude; empty
/// outside the samples or across a gap longer than `max_gap_s`.
std::optional<Pose> pose_at(const std::vector<Pose>& poses, double t_s, double max_gap_s = 0.1);

/// Anchor id -> position of one constellation of anchors.yaml. Throws InputError (with the
/// YAML line) for a missing constellation or a value that is not "[x, y, z]".
std::map<int, Vec3> read_anchors(const std::filesystem::path& path, const std::string& constellation);

/// Tag lever arms of tags.yaml: tag id -> (robot, body-frame arm).
struct TagArm {
  std::string robot;
  Vec3 body_p_tag = Vec3::Zero();
};
std::map<int, TagArm> read_tags(const std::filesystem::path& path);

/// The anchor constellation of `experiment` in experiments.csv.
std::string read_constellation(const std::filesystem::path& experiments_csv,
                               const std::string& experiment);

/// Anchors whose links are NLoS in `experiment` (a fact of the dataset, not in its files): in
/// cirObstacles_3_random_0, anchors 1, 3 and 4 stood behind obstacles (styrofoam, plastic,
/// wood; the data README, miluv section). Empty for any other experiment: we do not know its
/// set (experiments.csv only says whether it had obstacles).
std::set<int> nlos_anchors(const std::string& experiment);

/// A whole experiment folder, with the devkit configuration.
struct Experiment {
  std::filesystem::path dir;
  std::string name;            ///< the folder's name (e.g. cirObstacles_3_random_0)
  std::string constellation;
  std::map<int, Vec3> anchors;
  std::set<int> nlos_anchors;  ///< nlos_anchors(name)
  std::map<int, TagArm> tags;
  std::map<std::string, std::vector<Pose>> mocap;  ///< robot -> poses
  /// Every robot's file, one row per (listener, exchange), sorted by t_exchange_s.
  std::vector<PassiveRow> passive;
  std::size_t passive_duplicates = 0;  ///< rows dropped as already read from another robot
  /// Every robot's uwb_range.csv, one row per exchange (the copy in a second robot's folder
  /// dropped, keyed by I, R, tx1, rx2), sorted by t_s.
  std::vector<RangeRow> ranges;
  std::size_t range_duplicates = 0;
};

/// Reads `dir` (e.g. .../miluv/cirObstacles_3_random_0): the robots are the sub-folders that
/// hold a uwb_passive.csv or a uwb_range.csv (each read when present; mocap.csv is required);
/// the configuration comes from `devkit_config` (default: `dir/../devkit/config`). Throws
/// InputError (line 0) for a missing file. The report sums every file read.
Experiment read_experiment(const std::filesystem::path& dir,
                           const std::optional<std::filesystem::path>& devkit_config = {},
                           const ReadOptions& opts = {}, ReadReport* report = nullptr);

/// World position of tag `id` at `t_s` (robot pose + R(q) lever arm), or of anchor `id`;
/// empty when the id is unknown or the mocap has no pose then (pose_at with `max_gap_s`).
std::optional<Vec3> node_position(const Experiment& e, int id, double t_s,
                                  double max_gap_s = 0.1);

/// What kind of link joins two nodes of an experiment, in print order.
enum class LinkClass {
  kAnchorAnchor,   ///< two anchors (never ranged in MILUV: the anchors only respond)
  kTagAnchorLos,   ///< a tag and an anchor not in Experiment::nlos_anchors
  kTagAnchorNlos,  ///< a tag and an anchor behind an obstacle
  kTagTagRobots,   ///< tags of two robots
  kTagTagSame,     ///< the two tags of one robot (never ranged: a fixed lever-arm distance)
};
inline constexpr LinkClass kLinkClasses[] = {LinkClass::kAnchorAnchor, LinkClass::kTagAnchorLos,
                                             LinkClass::kTagAnchorNlos, LinkClass::kTagTagRobots,
                                             LinkClass::kTagTagSame};

/// The class of the link between nodes `a` and `b` (anchor or tag ids of `e`).
LinkClass link_class(const Experiment& e, int a, int b);

/// A printable name: "anchor-anchor", "tag-anchor LOS (0,2,5)" (the experiment's LoS and NLoS
/// anchor ids in brackets), "tag-anchor NLOS (1,3,4)", "tag-tag, two robots",
/// "tag-tag, same robot".
std::string link_name(const Experiment& e, LinkClass c);

/// The anchor ids of `e` in or out of its NLoS set, as "1,3,4".
std::string anchor_list(const Experiment& e, bool nlos);

/// The rigid distance between the two antennas of one robot, from the lever arms of tags.yaml
/// (|body_p_a - body_p_b|), or empty when `a`, `b` are not tags of the same robot.
std::optional<double> lever_arm_distance_m(const Experiment& e, int a, int b);

/// The surveyed distance between two anchors of the constellation, or empty when `a` or `b` is
/// not one.
std::optional<double> anchor_distance_m(const Experiment& e, int a, int b);

/// How build_distance_matrices cuts the run and reduces a window's ranges.
struct MatrixOptions {
  /// Epoch length [s]: epoch k covers [t0 + k epoch_s, t0 + (k + 1) epoch_s); the epochs run
  /// to the last range, empty ones included.
  double epoch_s = 0.5;
  /// Start of epoch 0 [s, the files' time base]; empty: the first range's time. Ranges before
  /// it are left out (DistanceMatrices::ranges_before_t0).
  std::optional<double> t0_s;
  /// Median of a pair's ranges in the window (default: robust to one NLOS or wrong-frame range;
  /// for one or two ranges it is the mean) or the mean.
  enum class Reduce { kMedian, kMean } reduce = Reduce::kMedian;
  /// Largest mocap gap a truth position is interpolated across [s] (as pose_at).
  double max_mocap_gap_s = 0.1;
  /// Empty when valid, else "field: rule".
  std::string validate() const;
};

/// The distance matrices of one epoch; node i is DistanceMatrices::nodes[i].
struct EpochMatrices {
  double t_begin_s = 0, t_end_s = 0;
  double t_mid_s = 0;                   ///< the epoch's centre: where the truth is taken
  Eigen::MatrixXd measured_m;           ///< reduced range per pair, symmetric; 0 where !mask
  Eigen::MatrixXi n_ranges;             ///< ranges of the pair in the window (either direction)
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> mask;  ///< n_ranges > 0; diagonal false
  Eigen::Matrix3Xd truth_p_world;       ///< node positions at t_mid_s (tag: p + R(q) arm)
  Eigen::Matrix<bool, Eigen::Dynamic, 1> truth_valid;  ///< false: no mocap pose at t_mid_s
  Eigen::MatrixXd truth_m;              ///< |p_i - p_j| where both valid, else 0
  std::size_t links() const { return static_cast<std::size_t>(mask.count()) / 2; }
};

/// Per-epoch distance matrices of an experiment.
struct DistanceMatrices {
  /// Node ids in matrix order: the anchors (ascending), then the tags (ascending).
  std::vector<int> nodes;
  std::size_t n_anchors = 0;  ///< nodes[0 .. n_anchors) are anchors
  MatrixOptions options;
  std::vector<EpochMatrices> epochs;
  /// Ranges left out because an end is neither an anchor nor a tag of the configuration.
  std::size_t unknown_node_ranges = 0;
  std::size_t ranges_before_t0 = 0;  ///< ranges left out as earlier than MatrixOptions::t0_s
  /// Index of `id` in nodes, or -1.
  int index_of(int id) const;
};

/// Cuts e.ranges into epochs and reduces each pair's ranges (the file's calibrated `range`).
/// Precondition: o.validate() is empty (UWB_CHECK).
DistanceMatrices build_distance_matrices(const Experiment& e, const MatrixOptions& o = {});

/// Which known distances (facts of the set-up, not ranges) an epoch's graph adds to its
/// measured links.
struct KnownLinks {
  bool lever_arms = true;        ///< the two tags of each robot (lever_arm_distance_m)
  bool anchor_anchor = false;    ///< the surveyed anchor-anchor distances (anchor_distance_m)
};

/// One epoch's graph for a relative map: the measured links plus the known ones where no
/// range was measured; node i is DistanceMatrices::nodes[i].
struct EpochGraph {
  Eigen::MatrixXd range_m;       ///< symmetric; 0 where weight is 0
  Eigen::MatrixXd weight;        ///< 1 = link present, 0 = missing
  int links_measured = 0;        ///< pairs with a range (EpochMatrices::links())
  int links_added = 0;           ///< pairs filled from KnownLinks
  std::vector<bool> is_tag;      ///< per node: a tag (else an anchor)
};

/// The graph of epoch `ep` of `dm` (built from `e`) with the `known` distances added.
EpochGraph epoch_graph(const Experiment& e, const DistanceMatrices& dm, const EpochMatrices& ep,
                       const KnownLinks& known = {});

}  // namespace uwb::io::miluv
