/// @file fix_error_study.hpp
/// The tables of thesis 3.1.2's leader-fix studies (Figs 3.6, 3.7, 3.8 and the Kalman filter's R)
/// built from the seeded Monte Carlo of fix_error.hpp: `uwbkit study follow-baseline`,
/// `follow-bias` and `follow-repeats` print these tables, and the figures' data (histograms) are
/// fields of them. No I/O.
///
/// Trials are run through a `FixErrorRunner`: by default serially with run_fix_error_trials; a
/// caller that wants threads or a progress line passes its own (the CLI splits the trials in
/// chunks over a thread pool). Every trial draws from (seed, trial index) only, so any runner
/// that returns trials [0, n) in order gives the same table.
///
/// Order statistics are type-7 quantiles (uwb/core/stats.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "uwb/core/histogram.hpp"
#include "uwb/follow/fix_error.hpp"

namespace uwb::follow {

/// Runs trials [0, n) of a scenario and returns them in trial order.
using FixErrorRunner =
    std::function<std::vector<FixErrorTrial>(const FixErrorScenario&, std::int64_t n)>;

/// run_fix_error_trials(scenario, seed, 0, n) on the calling thread.
FixErrorRunner serial_fix_error_runner(std::uint64_t seed);

/// A set of trials' statistics and the usable trials' errors (in trial order).
struct FixErrorSummary {
  FixErrorStats st;
  double p50_m = 0, p95_m = 0, p995_m = 0;  ///< type-7 quantiles of ||e|| [m]
  std::vector<double> norm_m;  ///< ||e|| per usable trial [m]
  std::vector<double> ex_m;    ///< e_x per usable trial [m]
  std::vector<double> ey_m;    ///< e_y per usable trial [m]
};

FixErrorSummary summarize_fix_error_trials(std::span<const FixErrorTrial> trials);

/// The pair of estimators every study compares on the same draws.
struct MethodPair {
  FixErrorSummary lls;   ///< LeaderMethod::kLinear, eq. (3.4)
  FixErrorSummary nlls;  ///< LeaderMethod::kGaussNewton, eq. (3.5)
};

/// `base` with the estimator `m`.
FixErrorScenario with_method(FixErrorScenario base, LeaderMethod m);

/// ceil(x / step) * step, at least `step`: the histograms' upper edge.
double round_up(double x, double step);

// ---- Fig. 3.6: error vs baseline ---------------------------------------------------------------

/// 13 baselines b = 0.1, 0.1333, ..., 0.5 m (the thesis gives neither the grid nor the split of
/// its 52,000 trials: 13 x 4000, 4000 per b as in its bias study).
inline constexpr int kFig36Baselines = 13;
double fig36_baseline_m(int k);

struct BaselineRow {
  double baseline_m = 0;
  MethodPair s;
};

struct BaselineTable {
  std::vector<BaselineRow> rows;
  bool mean_decreases = true;  ///< the mean error falls with b for both methods
  bool nlls_below_lls = true;  ///< NLLS mean < LLS mean at every b
};

/// `trials` (>= kFig36Baselines) split over the baselines, the first trials % 13 getting one more;
/// `base` gives everything but b and the method. Throws std::invalid_argument on a bad scenario.
BaselineTable baseline_study(const FixErrorScenario& base, std::int64_t trials,
                             const FixErrorRunner& run);

/// The trials baseline_study gives baseline k.
std::int64_t fig36_trials(std::int64_t trials, int k);

// ---- Fig. 3.7: uncompensated bias ---------------------------------------------------------------

/// beta = 0, 5, 10, 15, 20 cm added to every radio's bias, left uncompensated.
inline constexpr std::array<double, 5> kFig37Biases_m = {0.0, 0.05, 0.10, 0.15, 0.20};

struct BiasRow {
  double bias_m = 0;
  MethodPair s;
  Histogram lls_hist, nlls_hist;  ///< of ||e|| over [0, BiasTable::hist_hi_m)
};

struct BiasTable {
  std::vector<BiasRow> rows;
  double hist_hi_m = 0;  ///< the largest 99.5 % quantile of ||e|| rounded up to 0.1 m
};

/// `trials` (>= 1) per bias; histograms of `bins` bins.
BiasTable bias_study(const FixErrorScenario& base, std::int64_t trials, const FixErrorRunner& run,
                     int bins = 50);

// ---- Fig. 3.8 and R: averaged fixes, and what would give the thesis's R -------------------------

/// The thesis's R = [R_xx, R_xy, R_yy] [m^2] (3.1.2, after Fig. 3.8).
inline constexpr std::array<double, 3> kThesisR_m2 = {0.627, 0.001, 0.630};
/// N_rep of Fig. 3.8's two cases.
inline constexpr std::array<int, 2> kFig38Nrep = {1, 25};

/// One row of the R investigation: `base` (NLLS, N_rep 1) with one change, named.
struct RepeatsVariant {
  std::string name;
  FixErrorScenario scenario;
};
/// The 15 variants, in the order printed.
std::vector<RepeatsVariant> fig38_variants(const FixErrorScenario& base);

struct RepeatsRow {
  int n_rep = 1;
  MethodPair s;
  /// Histograms of e_x and e_y over [-hist_hi_m, hist_hi_m): [0] LLS, [1] NLLS.
  std::array<Histogram, 2> ex_hist, ey_hist;
};

struct VariantRow {
  std::string name;
  int n_rep = 1;
  LeaderMethod method = LeaderMethod::kGaussNewton;
  FixErrorSummary s;
};

struct RepeatsTable {
  std::array<RepeatsRow, 2> fig38;  ///< N_rep = 1, 25
  std::vector<VariantRow> variants;
  /// NLLS trace R at N_rep 1 over N_rep 25 (25 for unbiased independent fixes).
  double trace_ratio = 0;
  double base_axis_m2 = 0;       ///< the base variant's per-axis R, trace / 2 [m^2]
  double mid_distance_m = 0;     ///< the middle of the leader's distance range [m]
  /// R grows as d^2 (bearing error times distance): the distance where the base per-axis R
  /// would reach the thesis's [m].
  double thesis_distance_m = 0;
  double hist_hi_m = 0;          ///< the largest 99.5 % |e_x|, |e_y| quantile rounded up [m]
};

/// `trials` (>= 2) per case; histograms of `bins` bins.
RepeatsTable repeats_study(const FixErrorScenario& base, std::int64_t trials,
                           const FixErrorRunner& run, int bins = 60);

}  // namespace uwb::follow
