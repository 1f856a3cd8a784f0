/// @file locator.hpp
/// The record-to-position processor behind `uwbkit locate`: `range` and `tdoa` records in, one
/// `position` record per tag epoch out, with its covariance, status, measurement count and PDoP.
/// It composes the shared pieces only: epochs.hpp cuts the epochs, model::RangeModel corrects
/// each range (thesis eq. (3.2)), solver_kind.hpp solves, dop.hpp gives the PDoP.
///
/// Per epoch:
/// 1. Noise model. Each anchor has a model::RangeModel: `anchor_models[id]` when given, else
///    `range_model` with the site file's bias_m as its constant bias b0 and the site's sigma_m
///    as its constant sigma s0 where the anchor has them.
/// 2. Ranges: each measured range becomes the bias-compensated range of its anchor's model
///    (RangeModel::correct: inverse of eq. (3.2) without noise) with sigma(corrected range) as
///    its standard deviation, unless the record carries its own sigma_m (the device's word wins).
/// 3. Range differences (ddiff = d(tag, b) - d(tag, a)): the constant biases cancel as
///    b0_b - b0_a, which is subtracted (a range-proportional bias b1 does not cancel and is not
///    applied: a difference holds no range to evaluate it at). The noise model is per-anchor
///    time-of-arrival noise sigma(0) (the model's s0, floored) with the correlation of shared
///    anchors; when every difference of an epoch carries its own sigma_m, those are used as
///    independent variances instead (as a DTDoA tag reports them, thesis eq. (2.47)).
/// 4. Solve with the chosen solver (no warm start: an epoch's fix depends on its records only).
/// 5. Consistency (wls, gn, lm): a fix whose residual chi-square (sum of squared normalised
///    residuals, whitened for tdoa) lies above the quantile at `consistency_probability` with
///    n - dim degrees of freedom disagrees with its own noise model and is `inconsistent`, with
///    zero covariance (Result's rule for an estimate not to be used). The robust solver makes the
///    same test of its accepted set itself (RobustOptions::consistency_probability); lls is not
///    tested (its cost is not a chi-square).
/// 6. PDoP at the fix from the distinct anchors used (range_dop / tdoa_dop), when the fix is
///    usable and its geometry is not degenerate.
///
/// A measurement naming an anchor not in the site is skipped and counted (unknown_anchor); an
/// epoch left without measurements gives a `too-few-measurements` fix. Other record types are
/// counted by type and otherwise ignored.
///
/// Live and batch. push() cuts epochs incrementally (EpochCutter: records of one tag in time
/// order, any interleaving of tags) and returns each fix when its epoch closes, that is when the
/// tag's next record shows the epoch is over; flush() closes the last ones. locate_records() is
/// the batch form: group_epochs over the whole stream (which knows each tag's period from the
/// start), the same per-epoch solve, fixes sorted by time. The two agree on a stream with a
/// steady period (epochs.hpp says where they can differ).
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/solve/epochs.hpp"
#include "uwb/solve/problem.hpp"
#include "uwb/solve/solver_kind.hpp"

namespace uwb::solve {

struct LocatorOptions {
  Options solve;                             ///< dim, known height (dim 2), iteration limits
  SolverKind solver = SolverKind::kGaussNewton;
  RobustOptions robust;                      ///< used with SolverKind::kRobust
  EpochOptions epochs;                       ///< window and repeats rule (sliding: not supported)
  /// The model of an anchor the site gives no bias_m / sigma_m for (default: no bias, 0.1 m).
  model::RangeModel range_model;
  /// Per-anchor models by anchor id (e.g. a calibration's), used instead of the site's fields.
  std::map<std::string, model::RangeModel, std::less<>> anchor_models;
  /// wls / gn / lm: the quantile of the consistency test (step 5); 1 disables it.
  double consistency_probability = RobustOptions{}.consistency_probability;
  bool with_dop = true;                      ///< PDoP on every usable fix (step 6)

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

struct LocatorCounters {
  std::size_t range_epochs = 0;    ///< range epochs solved
  std::size_t diff_epochs = 0;     ///< tdoa epochs solved
  std::size_t fixes = 0;           ///< position records produced (one per epoch)
  std::map<std::string, std::size_t> by_status;  ///< status name -> fixes
  std::map<std::string, std::size_t> ignored;    ///< record type -> records not range / tdoa
  std::size_t unknown_anchor = 0;  ///< measurements naming an anchor not in the site (skipped)
  std::size_t late = 0;            ///< push(): records older than their tag's previous (dropped)
};

class Locator {
 public:
  /// `site` names the anchors. Throws std::invalid_argument when `opts` do not validate.
  Locator(Site site, LocatorOptions opts);
  ~Locator();
  Locator(Locator&&) noexcept;
  Locator& operator=(Locator&&) noexcept;

  /// One record. Fixes of the epochs it closes are appended to `out` (zero or more).
  void push(const Record& record, std::vector<PositionRecord>& out);
  /// Closes every open epoch and appends their fixes (in epoch opening order).
  void flush(std::vector<PositionRecord>& out);

  /// One epoch already cut (steps 1-6): all records of one tag; `t` is stamped on the fix.
  PositionRecord solve_epoch(const std::string& tag, double t, std::span<const RangeRecord> ranges);
  PositionRecord solve_epoch(const std::string& tag, double t, std::span<const TdoaRecord> diffs);

  const LocatorCounters& counters() const;
  const LocatorOptions& options() const;
  const Site& site() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What locate_records returns: the fixes sorted by time (stable: range epochs first, then tdoa
/// epochs, each in epoch order) and the counters.
struct LocateResult {
  std::vector<PositionRecord> fixes;
  LocatorCounters counters;
};

/// The batch form over a whole record set (file comment). `progress`, when given, is called
/// with (epochs solved, epochs in all) after each epoch.
LocateResult locate_records(const Site& site, std::span<const Record> records,
                            const LocatorOptions& opts,
                            const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace uwb::solve
