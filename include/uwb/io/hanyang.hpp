/// @file hanyang.hpp
/// Reader for the Hanyang outdoor UWB dataset (cucudasluv/UWB-dataset, Scientific Data 2025;
/// `../shared/data/hanyang`, see its README and docs/hanyang.md) and the authors' evaluation
/// protocol (their `localization_error_analysis.py`, in words in data/README.md).
///
/// Dynamic cases (`Dynamic_measurements/LOS/Trajectory_{A,B}/Case_<n>/`):
/// - `A3.csv A5.csv A9.csv A12.csv`: ROS `rostopic echo -p` dumps, one per anchor. Each row
///   carries the anchor's position (`field.x,y,z`, metres, constant within a file; a change is an
///   InputError) and one range (`field.distanceFromTag`, metres). The record time is
///   `field.stamp` (ns) converted to seconds.
/// - `trajectory.csv`: RTK-GNSS truth `timestamp` (ns, written as a float), `x,y,z`, heading.
/// - `LS.csv`, `ESKF.csv`: the authors' estimates `timestamp,x,y,z` (CRLF line ends).
///
/// Static files (`Static_measurements/{LOS,NLOS}/height_<h>cm/<d>m.csv`): about 90 ranging rows
/// at the true distance `d` given by the file name, then summary rows (`Distance Mean,...`,
/// `Distance Std,...`, `RSSI(dBm) Mean,...`) at which the reader stops. Some files in the
/// published set hold only a header (no range obtained at that distance), some have CRLF line
/// ends, a few rows have a corrupt `anchor_id` cell (`12anchor_id: 12`) and one file ends in NUL
/// padding: those rows are InputErrors in strict mode and skipped-and-counted in lenient mode.
///
/// Times are seconds (double) since the Unix epoch as in the files; a double keeps 0.24 us at
/// that magnitude, far below the 0.1 s ranging period. Every malformed cell throws InputError
/// naming file, 1-based line, column name and rule (or, lenient, is counted in a ReadReport).
///
/// Required and optional columns (docs/formats.md, "Dataset readers"): the power readings
/// (`field.rssi`, `field.rssi_fp`; static `RSSI(dBm)`, `RSSI_fp(dBm)`) and the truth's
/// `heading_degrees` are optional: an empty or non-finite cell (`-inf`, `nan`, `inf`, as the
/// devices log when a frame's power register reads zero) is read as std::nullopt and counted in
/// ReadReport::missing_optional per file and column; the row is kept. Every other column a
/// reader uses is required. CRLF line ends are read as LF; a last row cut short (no final
/// newline) is skipped and counted as kind "truncated", in strict mode too. The readers add to
/// the ReadReport they are given (one report describes a whole case).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io::hanyang {

/// The two walking routes; they differ only in the evaluation window rule.
enum class Trajectory { kA, kB };

/// The tag id the reader gives every range, truth and estimate record of a dynamic case.
inline constexpr const char* kTagId = "tag";

/// One anchor file: the anchor (id "A<field.id>", position from the file) and its ranges.
struct AnchorRanges {
  Anchor anchor;
  std::vector<RangeRecord> ranges;  ///< file order; rssi_dbm / fp_dbm from field.rssi(_fp), optional
};

/// Reads one `A<n>.csv`. Throws InputError for a malformed row, a missing column, a non-finite
/// or negative range, or an anchor position that changes within the file.
AnchorRanges read_anchor_file(const std::filesystem::path& path, const ReadOptions& opts = {},
                              ReadReport* report = nullptr);

/// Reads `trajectory.csv` (truth, id kTagId, yaw_rad from heading_degrees, which is optional).
std::vector<TruthRecord> read_trajectory(const std::filesystem::path& path,
                                         const ReadOptions& opts = {},
                                         ReadReport* report = nullptr);

/// Reads `LS.csv` / `ESKF.csv` (positions with status "ok", zero covariance, id kTagId).
std::vector<PositionRecord> read_estimates(const std::filesystem::path& path,
                                           const ReadOptions& opts = {},
                                           ReadReport* report = nullptr);

/// A whole dynamic case folder.
struct DynamicCase {
  std::filesystem::path dir;
  Trajectory trajectory = Trajectory::kA;  ///< from the parent folder name Trajectory_{A,B}
  Site site;                               ///< A3, A5, A9, A12 in that order
  std::vector<RangeRecord> ranges;         ///< all anchors, sorted by t (stable)
  std::vector<TruthRecord> truth;
  std::vector<PositionRecord> ls;          ///< empty when LS.csv is absent
  std::vector<PositionRecord> eskf;        ///< empty when ESKF.csv is absent
};

/// The anchor files of a case, in site order.
inline constexpr const char* kAnchorFiles[] = {"A3.csv", "A5.csv", "A9.csv", "A12.csv"};

/// Reads a case folder. The trajectory type comes from the folder's parent name
/// (`Trajectory_A` / `Trajectory_B`) unless `trajectory` is given. Throws InputError (line 0)
/// when a required file is missing or the type cannot be told.
DynamicCase read_dynamic_case(const std::filesystem::path& dir,
                              std::optional<Trajectory> trajectory = {},
                              const ReadOptions& opts = {}, ReadReport* report = nullptr);

/// The published RMSE figures of a case (`RMSD_results.txt`); absent lines stay empty.
struct PublishedRmse {
  std::optional<double> ls_3d, ls_2d, eskf_3d, eskf_2d;
};
PublishedRmse read_rmsd_results(const std::filesystem::path& path);

// ---- the authors' evaluation protocol ------------------------------------------------------

/// Time window of the evaluation (seconds, inclusive at both ends).
struct EvalWindow {
  double t_start = 0;
  double t_end = 0;
};

/// The window rule of `localization_error_analysis.py`, applied to the truth in file order:
/// A starts at the first point with x > 49.3 and y > -5 and ends at the first later point with
/// x <= 12 and y > 3.4; B starts at the first point with x < 8.6 and y < -7 and ends at the first
/// later point with x > 8.6 and y < -7. (The end test runs on the start point too, as in the
/// script; for both routes it cannot hold there.) Empty when either point is never reached.
std::optional<EvalWindow> protocol_window(const std::vector<TruthRecord>& truth, Trajectory traj);

/// Protocol truth-z limit: truth points with |z| >= this are dropped before interpolation.
inline constexpr double kProtocolMaxAbsZ_m = 0.5;

/// The truth points the protocol interpolates: inside `w` and with |z| < kProtocolMaxAbsZ_m.
std::vector<TruthRecord> protocol_truth(const std::vector<TruthRecord>& truth,
                                        const EvalWindow& w);

/// Estimates inside the window (inclusive), in input order.
std::vector<PositionRecord> in_window(const std::vector<PositionRecord>& est, const EvalWindow& w);

// ---- settings of our pipeline on this dataset (`uwbkit hanyang run`, docs/validation.md) ------

/// Tag antenna height above the RTK truth's z = 0 [m]. Source: the authors' script scores z
/// against truth z + 1 m (and their 3-D figures reproduce only with that offset); the range
/// residuals of the high anchors (z = 1.97 m) against truth near the anchors agree (mean
/// residual within a few cm for h = 1.0 .. 1.2 m, 0.3 m off at h = 0). docs/hanyang.md.
inline constexpr double kTagAntennaHeight_m = 1.0;
/// Epoch length: one ranging period of the DWM1001 anchors (about 10 Hz each).
inline constexpr double kEpochWindow_s = 0.1;
/// Range-jump gate: the authors' LS uses 0.5 m between consecutive ranges of one anchor.
inline constexpr double kRangeJumpGate_m = 0.5;
/// Position-jump gate [m] (widened by the top speed times dt).
inline constexpr double kPositionJumpGate_m = 1.0;
/// Top walking speed assumed by both gates [m/s] (a brisk walk; the truth peaks near 2 m/s).
inline constexpr double kMaxWalkSpeed_mps = 3.0;
/// Consecutive rejections after which a gate re-opens.
inline constexpr int kGateReopenAfter = 5;

// The recommended pipeline (`uwbkit hanyang run`, no flags): filter::RangeTrack, one
// constant-velocity EKF update per range, 2-D at kTagAntennaHeight_m, LOS bias model, these:

/// Delay of a dynamic-case range behind its stamp [s]. The DWM1001 firmware reports each range
/// as the mean of its last three exchanges (every value times 3 is a whole number of
/// micrometres, while the raw static ranges have 6 decimals), which describes the tag one
/// ranging period (0.1 s) before the stamp: the group delay of a 3-tap average at 0.1 s. Read
/// from the ranges alone; the further ~0.08 s seen against the truth (hanyang.md) is not used.
inline constexpr double kRangeAverageDelay_s = 0.1;
/// Range sigma of the track for a walking tag [m]: the thesis's experimental DWM1001 ranging
/// standard deviation in realistic, uncalibrated conditions (thesis 2.2, sigma_rho = 100 mm),
/// not the static bench scatter (2-3 cm, channel_defaults.hpp), which a body-worn moving tag
/// does not reach.
inline constexpr double kWalkingRangeSigma_m = 0.1;
/// Acceleration density of the walking-person constant-velocity model [m^2/s^3]
/// (FixTrackerOptions' default: about 1 m/s of velocity change over a second).
inline constexpr double kWalkingAccelDensity_m2ps3 = 1.0;
/// Long-hold threshold of the held score [s] (issue 22: share of instants held longer).
inline constexpr double kLongHold_s = 0.5;

// ---- static measurements -------------------------------------------------------------------

/// One static file.
struct StaticFile {
  std::filesystem::path path;
  bool los = true;             ///< from the folder `LOS` / `NLOS`
  double height_m = 0;         ///< from `height_<h>cm`
  double true_distance_m = 0;  ///< from `<d>m.csv`
  std::vector<double> t;       ///< timestamp [s]
  std::vector<double> range_m; ///< `Distance` [m]
  std::vector<std::optional<double>> rssi_dbm, fp_dbm;  ///< per row; empty where not finite
  bool had_summary = false;    ///< the summary rows were reached (absent in truncated files)
  std::optional<double> summary_mean_m, summary_std_m;  ///< `Distance Mean/Std` rows
};

/// Reads one static file; stops at the first summary row. The truth (LOS/NLOS, height,
/// distance) comes from the path: `.../{LOS,NLOS}/height_<h>cm/<d>m.csv`; a path that does not
/// follow it throws InputError (line 0).
StaticFile read_static_file(const std::filesystem::path& path, const ReadOptions& opts = {},
                            ReadReport* report = nullptr);

/// All `*.csv` under `root/{LOS,NLOS}/height_*/`, sorted by (los, height, distance).
std::vector<StaticFile> read_static_tree(const std::filesystem::path& root,
                                         const ReadOptions& opts = {},
                                         ReadReport* report = nullptr);

}  // namespace uwb::io::hanyang
