/// @file dtdoa_study.hpp
/// The tables of `uwbkit study dtdoa-uncertainty | dtdoa-delta | dtdoa-moving`: thesis 2.5.2's
/// Tables 2.8-2.10 and the Delta_{i,m} = 16 ms experiment, on a simulated DTDoA lab (the CLI
/// passes scenarios/lab-2.5.yaml) run through the tag pipeline (uwb::sync::DtdoaEngine).
///
/// The scenario gives the anchors, clocks and protocol; each study replaces the tags (static
/// test points or the scenario's moving tag) and the channel: "clean" is the ideal channel, so
/// the clock jitter is the only noise and the model comparison is exact; "hanyang" is the
/// DWM1001 fit. Fixes are 2-D at the tag's known height. Statistics are uwb/core/stats.hpp's.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/core/types.hpp"
#include "uwb/sim/scenario.hpp"
#include "uwb/sync/dtdoa.hpp"

namespace uwb::sim {

/// Progress of one simulated run: its label ("clean", "delta hanyang", ...), the simulated time
/// reached and the run's duration [s].
using DtdoaStudyProgress = std::function<void(const std::string& label, double t_s, double duration_s)>;

struct DtdoaStudyOptions {
  std::uint64_t seed = 1;
  int cycles = 5000;          ///< positioning cycles per case (the thesis: 5000 per position)
  double tolerance = 0.25;    ///< dtdoa-uncertainty: propagation vs clean simulation, relative
  DtdoaStudyProgress progress;
};

/// Throws std::invalid_argument naming the field (cycles >= 1, tolerance >= 0).
void validate(const DtdoaStudyOptions& o);

/// The thesis's static test points P_i are not given as coordinates: four points inside the
/// room of lab-2.5.yaml at the carriage's tag height (1.2 m).
std::vector<Vec3> dtdoa_test_points();

/// Replaces the scenario's tags (and bodies) by static tags "P1", "P2", ... at `points`; they
/// take the clocks the scenario drew for its own tags in turn, tag i's skew moved by +i ppm
/// (clamped to +-10 ppm) so that no two share a rate. The scenario must have a tag.
void set_static_tags(Scenario& s, const std::vector<Vec3>& points);

/// What one tag heard of one cycle: the true reception times of its frames.
struct DtdoaCycleTimes {
  std::int64_t cycle = -1;
  std::vector<double> t;
};

struct DtdoaTagRun {
  std::vector<TdoaRecord> tdoa;
  std::vector<std::pair<PositionRecord, DtdoaCycleTimes>> fixes;   ///< with the fix's cycle
};

struct DtdoaRun {
  std::map<std::string, DtdoaTagRun> tags;
  sync::DtdoaCounters counters;
};

/// Simulates `cycles` cycles (plus one second for the clock fits to fill; the scenario's own
/// duration and truth output are replaced) and runs the pipeline (DtdoaOptions defaults, 2-D at
/// `known_height_m`) on what the tags hear, keeping the tdoa and position records and, per fix,
/// the reception times of its cycle (the references of Table 2.10).
DtdoaRun run_dtdoa_pipeline(Scenario s, std::uint64_t seed, int cycles, double known_height_m,
                            const std::string& label = "", const DtdoaStudyProgress& progress = {});

/// Per anchor in slot order, the error of its difference (tdoa record against the truth at the
/// static points of set_static_tags), pooled over the points: sd_m = sqrt of the mean of each
/// point's sample variance about its own mean (Table 2.8's sigma is per position), bias_m = the
/// mean of the points' means, n = the differences counted.
struct DifferenceStats {
  std::string anchor;
  double sd_m = 0, bias_m = 0;
  std::size_t n = 0;
};
std::vector<DifferenceStats> difference_stats(const DtdoaRun& r, const Scenario& s,
                                              const std::vector<Vec3>& points);

// ---- dtdoa-uncertainty: Tables 2.8 and 2.9 ------------------------------------------------

struct DtdoaUncertaintyRow {
  std::string anchor;                 ///< slot order; slot k = index + 1
  double sim_clean_sd_m = 0;          ///< simulated, ideal channel
  double propagation_var_m2 = 0;      ///< sync::dtdoa_difference_variance_m2 (ours)
  double propagation_sd_m = 0;        ///< its square root
  double deviation = 0;               ///< propagation / sim_clean - 1
  double thesis_247_sd_m = 0;         ///< the thesis's (2.47) as printed
  double sim_hanyang_sd_m = 0, hanyang_bias_m = 0;
  double crlb_m2 = 0;                 ///< sync::dtdoa_difference_crlb_m2
  std::size_t n_clean = 0;            ///< differences in the clean run
};

struct DtdoaUncertaintyTable {
  std::vector<DtdoaUncertaintyRow> rows;
  sync::DtdoaCounters clean, hanyang;
  double slot_s = 0, pair_gap_s = 0, jitter_s = 0;
  std::size_t points = 0;
  /// The acceptance test: |deviation| <= tolerance and a clean difference for every anchor.
  bool pass = false;
};

/// `lab`: a DTDoA scenario (the tags are replaced by dtdoa_test_points()).
DtdoaUncertaintyTable dtdoa_uncertainty_study(const Scenario& lab, const DtdoaStudyOptions& o);

// ---- dtdoa-delta: Delta_{k,m} = k x 3 ms vs k x 16 ms -------------------------------------

struct DtdoaDeltaRow {
  std::string case_name;              ///< "clean (jitter only)", "hanyang", "hanyang + skew walk"
  double slot_s = 0;
  double skew_walk_ppm = 0;           ///< per sqrt(s), on every clock
  std::size_t fixes = 0;
  double mu_x_m = 0, sd_x_m = 0, mu_y_m = 0, sd_y_m = 0;   ///< fix error components
  double p50_m = 0, p99_m = 0;        ///< 2-D error quantiles (type 7)
  double sd_last_difference_m = 0;    ///< the last anchor's difference (longest Delta_{i,m})
};

/// Six rows: three cases, slots 3 ms and 16 ms each.
std::vector<DtdoaDeltaRow> dtdoa_delta_study(const Scenario& lab, const DtdoaStudyOptions& o);

// ---- dtdoa-moving: Table 2.10 -------------------------------------------------------------

struct DtdoaMovingRow {
  std::string channel;                ///< "ideal" | "hanyang"
  std::string direction;              ///< "+x" | "-x" | "both"
  std::size_t fixes = 0;
  /// Mean fix error against the truth at the cycle's first reception (M_1^1), at the mean of its
  /// receptions' truths (M-bar) and at its last reception.
  double first_mu_x_m = 0, first_mu_y_m = 0, mean_mu_x_m = 0, mean_mu_y_m = 0;
  double last_mu_x_m = 0, last_mu_y_m = 0;
  double sd_x_m = 0, sd_y_m = 0;      ///< against M-bar
};

/// The scenario's tag "T1" on its trajectory (other tags "T2" removed), for the ideal and the
/// hanyang channel, split by the direction of travel in x: six rows.
std::vector<DtdoaMovingRow> dtdoa_moving_study(const Scenario& lab, const DtdoaStudyOptions& o);

}  // namespace uwb::sim
