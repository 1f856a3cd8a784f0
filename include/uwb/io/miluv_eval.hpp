/// @file miluv_eval.hpp
/// The MILUV dataset against its own motion capture (docs/validation.md, "MILUV passive
/// listening" and "MILUV DS-TWR ranges"): what `uwbkit miluv passive` and `uwbkit miluv ranges`
/// print, as library calls. Passive listening: every overheard DS-TWR exchange formed into
/// d(P,R) - d(P,I) by uwb::sync::passive_tdoa (eq. (c)) and compared with the mocap's
/// prediction, grouped by responder; the ranges: the recomputation from the raw stamps, the
/// range error per link class, and how complete the per-epoch distance matrices are.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "uwb/io/miluv.hpp"
#include "uwb/sync/passive_tdoa.hpp"

namespace uwb::io::miluv {

/// An error further than this many robust sigmas from the median counts as an outlier.
inline constexpr double kOutlierRobustSigmas = 3.0;

/// A robust summary of errors [m] (uwb/core/stats.hpp: sample sd, type-7 median, MAD sigma).
struct ErrorSummary {
  std::size_t n = 0;         ///< errors summarised
  std::size_t gated = 0;     ///< measurements gated out before (reported only)
  std::size_t outliers = 0;  ///< |e - median| > outlier_robust_sigmas * rsigma
  double bias = 0, sigma = 0, median = 0, rsigma = 0;  ///< mean, sd, median, 1.4826 MAD
  double bias_in = 0, sigma_in = 0;                     ///< mean and sd without the outliers
};
ErrorSummary summarize_errors(std::span<const double> e, std::size_t gated = 0,
                              double outlier_robust_sigmas = kOutlierRobustSigmas);

/// One passive measurement and its prediction.
struct PassiveEval {
  sync::PassiveTdoa m;         ///< eq. (c) and its status
  sync::PassiveSkews cfo;      ///< the receivers' CFO readings as relative rates
  bool truth = false;          ///< the mocap has P, I and R at the exchange time
  double predicted_m = 0;      ///< d(P,R) - d(P,I) from the mocap (0 without truth)
};

/// The passive file of an experiment against the mocap.
struct PassiveEvaluation {
  std::vector<PassiveEval> rows;                        ///< one per Experiment::passive row
  std::vector<std::string> groups;                      ///< print order (see passive_groups)
  std::map<std::string, std::vector<double>> error_m;   ///< group -> measured - predicted (ok)
  std::map<std::string, std::size_t> gated;             ///< group -> not ok (with truth)
  std::map<std::string, std::size_t> by_status;         ///< sync::to_string(status) -> count
  std::vector<double> range_diff_m;     ///< eq. (a) - the file's range_n (ok rows having it)
  std::vector<double> skew_pr_diff_ppm; ///< P/R rate from the stamps - CFO (ok rows)
  std::vector<double> skew_ir_diff_ppm; ///< I/R rate from the stamps - CFO (ok rows)
  std::vector<double> lag_s;            ///< listener record time - exchange time
  std::size_t no_truth = 0;
};

/// The groups a responder's measurements count in: "anchor <k>" and "LOS anchors (0,2,5)" or
/// "NLOS anchors (1,3,4)" (the experiment's sets) for an anchor, else "tag responders"; always
/// "all".
std::vector<std::string> passive_groups(const Experiment& e, int responder);

/// Forms every passive row of `e` and compares it with the mocap at the exchange time.
PassiveEvaluation evaluate_passive(const Experiment& e, const sync::PassiveTdoaOptions& o = {});

/// The DS-TWR ranges recomputed from their six raw stamps against the file's `range`.
struct RangeRecomputation {
  std::vector<double> dev_mm;         ///< |recomputed - range| per row with a rate ratio [mm]
  std::vector<double> dev_vacuum_mm;  ///< the same with the vacuum speed of light [mm]
  std::size_t within = 0;             ///< rows within tol_m
  std::size_t wraps = 0;              ///< whole 32-bit periods removed, all rows
  std::vector<std::string> wrapped_rows;  ///< "<robot folder>:<line>" of rows with a wrap
  std::size_t not_ok = 0;             ///< rows without a rate ratio (Db2 = 0)
};
RangeRecomputation recompute_ranges(const Experiment& e, double tol_m);

/// The range error against the mocap truth (lever arms included) per link class.
struct RangeErrors {
  std::map<LinkClass, std::vector<double>> error_m;  ///< range - truth at `timestamp`
  std::vector<double> all_m;
  double gt_dev_max_m = 0;   ///< max |truth - the file's gt_range|
  std::size_t no_truth = 0;  ///< rows without a mocap pose
};
RangeErrors range_errors(const Experiment& e);

/// How complete an experiment's per-epoch distance matrices are.
struct MatrixCoverage {
  std::map<LinkClass, std::size_t> possible;     ///< pairs of the class
  std::map<LinkClass, std::size_t> measured;     ///< pairs ranged in some epoch
  std::map<LinkClass, std::size_t> present_sum;  ///< links summed over the epochs
  std::map<LinkClass, std::size_t> epochs_with;  ///< epochs with at least one such link
  std::size_t nonempty = 0;     ///< epochs with any link
  std::size_t connected = 0;    ///< epochs whose links reach every node
  std::size_t tags3 = 0;        ///< epochs where every tag has 3+ links
  std::size_t full_truth = 0;   ///< epochs with every node's truth
  std::size_t max_links = 0;
  std::vector<double> smear_m;  ///< matrix entry - truth at the epoch's centre
};
MatrixCoverage matrix_coverage(const Experiment& e, const DistanceMatrices& dm);

}  // namespace uwb::io::miluv
