// `uwbkit study dtdoa-uncertainty | dtdoa-delta | dtdoa-moving`: thesis 2.5.2's Tables 2.8-2.10
// and the Delta_{i,m} = 16 ms experiment on the simulated lab of scenarios/lab-2.5.yaml. The
// tables are uwb::sim::dtdoa_uncertainty_study, dtdoa_delta_study and dtdoa_moving_study
// (include/uwb/sim/dtdoa_study.hpp); this face reads the scenario, prints each table beside the
// thesis's values and shows progress. docs/studies.md says where and why they differ.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "common.hpp"
#include "share.hpp"
#include "study.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/dtdoa_study.hpp"

namespace uwbkit {
namespace {

using uwb::sim::Scenario;

struct DtdoaStudyArgs {
  std::uint64_t seed = 1;
  int cycles = 5000;          // positioning cycles (the thesis: 5000 samples per position)
  bool quiet = false;
  double tolerance = 0.25;    // dtdoa-uncertainty: propagation vs simulation, relative
};

Scenario lab_scenario() {
  return uwb::io::read_scenario(shipped_file("scenarios/lab-2.5.yaml").string());
}

// One progress line per simulated run, labelled as the library names the run.
class RunProgress {
 public:
  explicit RunProgress(bool quiet) : quiet_(quiet) {}
  ~RunProgress() { finish(); }
  uwb::sim::DtdoaStudyProgress callback() {
    if (quiet_) return {};
    return [this](const std::string& label, double t_s, double duration_s) {
      if (!p_ || label != label_) {
        finish();
        label_ = label;
        p_ = std::make_unique<Progress>(label, static_cast<std::size_t>(duration_s * 1000));
      }
      p_->update(static_cast<std::size_t>(t_s * 1000));
    };
  }
  void finish() {
    if (p_) p_->finish();
    p_.reset();
  }

 private:
  bool quiet_;
  std::string label_;
  std::unique_ptr<Progress> p_;   // (a std::optional trips GCC 12's -Wmaybe-uninitialized)
};

uwb::sim::DtdoaStudyOptions study_options(const DtdoaStudyArgs& a, RunProgress& progress) {
  uwb::sim::DtdoaStudyOptions o;
  o.seed = a.seed;
  o.cycles = a.cycles;
  o.tolerance = a.tolerance;
  o.progress = progress.callback();
  return o;
}

// ---- dtdoa-uncertainty ---------------------------------------------------------------------
const int kThesisMeasured28[] = {97, 125, 147, 167, 184};
const int kThesisModel28[] = {72, 93, 110, 124, 137};
const int kThesisNonlinear29[] = {3, 10, 21, 37, 55};
const int kThesisCrlb29[] = {1, 3, 7, 12, 18};

int run_uncertainty(const DtdoaStudyArgs& a) {
  const Scenario s = lab_scenario();
  const auto& proto = std::get<uwb::sim::DtdoaProtocol>(s.protocol);
  std::printf("dtdoa-uncertainty: seed %llu, %d cycles, %zu static test points, Delta_{k,m} = k "
              "x %.3g ms, Delta_i = %.3g ms, sigma_eta = %.3g ns\n",
              static_cast<unsigned long long>(a.seed), a.cycles, uwb::sim::dtdoa_test_points().size(),
              proto.slot_s * 1e3, proto.pair_gap_s * 1e3, s.devices.front().clock.jitter_s * 1e9);
  RunProgress progress(a.quiet);
  const uwb::sim::DtdoaUncertaintyTable t =
      uwb::sim::dtdoa_uncertainty_study(s, study_options(a, progress));
  progress.finish();

  std::printf("\nTable 2.8 layout: standard uncertainty of one DTDoA difference [mm]\n");
  std::printf("%-7s %9s %9s %6s %9s %9s %8s | %11s %11s\n", "anchor", "sim", "propag.", "dev",
              "(2.47)", "sim", "bias", "thesis", "thesis");
  std::printf("%-7s %9s %9s %6s %9s %9s %8s | %11s %11s\n", "", "clean", "(ours)", "", "printed",
              "hanyang", "hanyang", "measured", "model");
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    const auto& r = t.rows[k];
    std::printf("%-7s %9.1f %9.1f %+5.0f%% %9.0f %9.1f %+8.1f | %11s %11s\n", r.anchor.c_str(),
                1e3 * r.sim_clean_sd_m, 1e3 * r.propagation_sd_m, 100 * r.deviation,
                1e3 * r.thesis_247_sd_m, 1e3 * r.sim_hanyang_sd_m, 1e3 * r.hanyang_bias_m,
                k < 5 ? std::to_string(kThesisMeasured28[k]).c_str() : "-",
                k < 5 ? std::to_string(kThesisModel28[k]).c_str() : "-");
  }
  std::printf("\nTable 2.9 layout: variance of one DTDoA difference [mm^2]\n");
  std::printf("%-7s %11s %11s %11s | %11s %11s\n", "anchor", "sim clean", "propag.", "CRLB",
              "thesis 2.48", "thesis CRLB");
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    const auto& r = t.rows[k];
    std::printf("%-7s %11.0f %11.0f %11.0f | %11s %11s\n", r.anchor.c_str(),
                1e6 * r.sim_clean_sd_m * r.sim_clean_sd_m, 1e6 * r.propagation_var_m2,
                1e6 * r.crlb_m2,
                k < 5 ? std::to_string(kThesisNonlinear29[k]).c_str() : "-",
                k < 5 ? std::to_string(kThesisCrlb29[k]).c_str() : "-");
  }
  std::printf("\nclean: %llu differences, %llu fixes; hanyang: %llu differences, %llu fixes\n",
              static_cast<unsigned long long>(t.clean.differences),
              static_cast<unsigned long long>(t.clean.fixes),
              static_cast<unsigned long long>(t.hanyang.differences),
              static_cast<unsigned long long>(t.hanyang.fixes));
  std::printf("check: propagation within %.0f %% of the clean simulated sigma for every anchor: %s\n",
              100 * a.tolerance, t.pass ? "PASS" : "FAIL");
  return t.pass ? kExitOk : kExitFailure;
}

// ---- dtdoa-delta ---------------------------------------------------------------------------
int run_delta(const DtdoaStudyArgs& a) {
  std::printf("dtdoa-delta: seed %llu, %d cycles per case, %zu static test points\n",
              static_cast<unsigned long long>(a.seed), a.cycles, uwb::sim::dtdoa_test_points().size());
  std::printf("\n%-26s %6s %8s %8s %8s %8s %8s %8s %8s %9s\n", "case", "slot", "fixes", "mu_x",
              "sd_x", "mu_y", "sd_y", "p50", "p99", "sd diff");
  std::printf("%-26s %6s %8s %8s %8s %8s %8s %8s %8s %9s\n", "", "[ms]", "", "[mm]", "[mm]",
              "[mm]", "[mm]", "[mm]", "[mm]", "A5 [mm]");
  std::fflush(stdout);
  RunProgress progress(a.quiet);
  const auto rows = uwb::sim::dtdoa_delta_study(lab_scenario(), study_options(a, progress));
  progress.finish();
  for (const auto& r : rows)
    std::printf("%-26s %6.0f %8zu %+8.0f %8.0f %+8.0f %8.0f %8.0f %8.0f %9.0f\n", r.case_name.c_str(),
                r.slot_s * 1e3, r.fixes, 1e3 * r.mu_x_m, 1e3 * r.sd_x_m, 1e3 * r.mu_y_m,
                1e3 * r.sd_y_m, 1e3 * r.p50_m, 1e3 * r.p99_m, 1e3 * r.sd_last_difference_m);
  std::printf("\nthesis (Fig. 2.31 / 2.35, one lab, hardware): 3 ms: mu_x 203, sd_x 27, mu_y -49, "
              "sd_y 69 mm; 16 ms: mu_x 288, sd_x 797, mu_y -323, sd_y 1010 mm, long tails, "
              "sigma_lambda = 279 mm\n");
  std::printf("skew walk: %.3g ppm/sqrt(s) on every clock (piecewise constant over 1 s)\n", 0.01);
  return kExitOk;
}

// ---- dtdoa-moving --------------------------------------------------------------------------
int run_moving(const DtdoaStudyArgs& a) {
  std::printf("dtdoa-moving: seed %llu, %d cycles, tag on the carriage of lab-2.5.yaml (1 m/s, "
              "3 m along x, back and forth)\n",
              static_cast<unsigned long long>(a.seed), a.cycles);
  std::printf("\n%-9s %-5s %7s | %17s | %17s | %17s | %7s %7s\n", "channel", "dir", "fixes",
              "vs M_1^1 (first)", "vs M-bar (mean)", "vs last", "sd_x", "sd_y");
  std::printf("%-9s %-5s %7s | %8s %8s | %8s %8s | %8s %8s | %7s %7s\n", "", "", "", "mu_x",
              "mu_y", "mu_x", "mu_y", "mu_x", "mu_y", "[mm]", "[mm]");
  std::fflush(stdout);
  RunProgress progress(a.quiet);
  const auto rows = uwb::sim::dtdoa_moving_study(lab_scenario(), study_options(a, progress));
  progress.finish();
  for (const auto& r : rows)
    std::printf("%-9s %-5s %7zu | %+8.1f %+8.1f | %+8.1f %+8.1f | %+8.1f %+8.1f | %7.0f %7.0f\n",
                r.channel.c_str(), r.direction.c_str(), r.fixes, 1e3 * r.first_mu_x_m,
                1e3 * r.first_mu_y_m, 1e3 * r.mean_mu_x_m, 1e3 * r.mean_mu_y_m, 1e3 * r.last_mu_x_m,
                1e3 * r.last_mu_y_m, 1e3 * r.sd_x_m, 1e3 * r.sd_y_m);
  std::printf("\nthesis Table 2.10 (hardware, 5000 cycles, 1 m/s): mu_x -93 / -93 / -94, mu_y "
              "-173 / -174 / -173 mm vs M_1^1 / M-bar / last; sd_x 67, sd_y 78 mm\n");
  return kExitOk;
}

void add_common(CLI::App& sub, DtdoaStudyArgs& a, int default_cycles) {
  a.cycles = default_cycles;
  sub.add_option("--seed", a.seed, "Seed of the simulation (printed)")->capture_default_str();
  sub.add_option("--cycles", a.cycles, "Positioning cycles per case")
      ->check(CLI::Range(50, 10000000))
      ->capture_default_str();
  sub.add_flag("-q,--quiet", a.quiet, "No progress line");
}

const Study kDtdoaUncertainty{
    "dtdoa-uncertainty",
    "Thesis Tables 2.8/2.9: sigma of each DTDoA difference, simulated vs model (2.47), our "
    "propagation and the CRLB",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<DtdoaStudyArgs>();
      add_common(sub, *a, 5000);
      sub.add_option("--tolerance", a->tolerance,
                     "Exit 1 unless the propagation is this close (relative) to the clean sigma")
          ->capture_default_str();
      sub.callback([a, &exit_code] { exit_code = run_uncertainty(*a); });
    }};

const Study kDtdoaDelta{
    "dtdoa-delta", "Thesis 2.5.2: positioning error at Delta_{i,m} = 3 ms vs 16 ms",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<DtdoaStudyArgs>();
      add_common(sub, *a, 5000);
      sub.callback([a, &exit_code] { exit_code = run_delta(*a); });
    }};

const Study kDtdoaMoving{
    "dtdoa-moving",
    "Thesis Table 2.10: a 1 m/s tag, mean fix error vs the first, mean and last message positions",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<DtdoaStudyArgs>();
      add_common(sub, *a, 5000);
      sub.callback([a, &exit_code] { exit_code = run_moving(*a); });
    }};

}  // namespace
}  // namespace uwbkit
