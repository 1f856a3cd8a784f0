/// @file track_score.hpp
/// Scoring a run of many tags against their truth, as `uwbkit demo` reports it: per tag the
/// errors (track_error), availability, update rate and the NEES of each scored fix; over the run
/// the pooled error statistics and NEES consistency. No I/O.
///
/// Definitions. A slot is one chance of a fix (for DTDoA, one protocol cycle); availability is
/// the share of slots that produced a fix: fixes / slots for one tag, all fixes / (slots * tags)
/// for the run. The update rate is fixes per second of the run (per tag). NEES (position_nees)
/// is taken of every scored fix against its own covariance: 2-D over all fixes (a fix written
/// `inconsistent` has zero covariance, so its NEES is infinite: it shows how much the flag
/// removes) and 2-D / 3-D over the fixes written `ok`. Pooled statistics take the tags in the
/// order given and each tag's scored fixes in its order.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/solve/track_error.hpp"

namespace uwb::solve {

struct TagScoreOptions {
  TrackErrorOptions error;  ///< truth interpolation and edge rule
  std::int64_t slots = 0;   ///< chances of a fix per tag in the run (0: availability 0)
  double duration_s = 0;    ///< length of the run [s] (0: update rate 0)
  bool nees_3d = true;      ///< 3-D NEES of the ok fixes (false for fixes solved in 2-D)
};

/// One tag's score.
struct TagScore {
  TrackError err;                  ///< errors of the scored fixes
  std::size_t fixes = 0;           ///< fixes given (scored or not)
  double availability = 0;         ///< fixes / slots
  double update_rate_hz = 0;       ///< fixes / duration_s
  std::vector<double> nees_2d;     ///< 2-D NEES of every scored fix, in err's order
  std::vector<double> nees_2d_ok;  ///< 2-D NEES of the scored fixes written "ok"
  std::vector<double> nees_3d_ok;  ///< 3-D NEES of those (empty unless opts.nees_3d)
};

/// Scores `fixes` (any order) against `truth` (sorted by t, checked).
TagScore score_tag(std::span<const TruthRecord> truth, std::span<const PositionRecord> fixes,
                   const TagScoreOptions& opts);

/// The run's pooled score.
struct RunScore {
  std::size_t tags = 0;
  std::size_t fixes = 0;
  std::size_t unscored = 0;       ///< fixes not scored (outside the truth span or a gap)
  double availability = 0;        ///< fixes / (slots * tags)
  double update_rate_hz = 0;      ///< fixes / duration_s / tags
  std::vector<double> err_2d_m;   ///< every scored fix's 2-D error, tag after tag
  std::vector<double> err_3d_m;   ///< and 3-D error
  ErrorStats stats_2d, stats_3d;
  NeesStats nees_2d_ok;           ///< at 99.7 %
  NeesStats nees_3d_ok;           ///< at 99.7 % (n = 0 unless opts.nees_3d)
  NeesStats nees_2d_all;          ///< with the fixes flagged inconsistent
  /// Scored fixes written with another status than ok (nees_2d_all.n - nees_2d_ok.n).
  std::size_t not_ok() const { return nees_2d_all.n - nees_2d_ok.n; }
};

/// Pools the tags' scores (made with the same `opts`).
RunScore score_run(std::span<const TagScore> tags, const TagScoreOptions& opts);

}  // namespace uwb::solve
