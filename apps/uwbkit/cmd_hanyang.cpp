// `uwbkit hanyang eval|run|fit`: the Hanyang outdoor dataset (docs/hanyang.md, docs/validation.md).
//   eval: the authors' protocol on their LS.csv / ESKF.csv (or on any estimate file of the
//         same `timestamp,x,y,z` form) against RMSD_results.txt;
//   run:  our ranges-only pipelines on dynamic cases: by default filter::RangeTrack (one
//         constant-velocity EKF update per range), or per-epoch fixes (solve::RangeTracker,
//         optionally through filter::FixTracker); scored on our own estimates and held at the
//         authors' LS instants (track_error.hpp), with the 2-D NEES of our covariances;
//   fit:  affine range bias and sigma versus distance from the static measurements.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <type_traits>

#include <Eigen/Dense>

#include "command.hpp"
#include "uwb/filter/fix_tracker.hpp"
#include "uwb/filter/range_track.hpp"
#include "uwb/io/hanyang.hpp"
#include "uwb/model/channel_defaults.hpp"
#include "uwb/solve/epochs.hpp"
#include "uwb/solve/range_tracker.hpp"
#include "uwb/solve/solver_kind.hpp"
#include "uwb/solve/track_error.hpp"

namespace uwbkit {
namespace {

namespace fs = std::filesystem;
namespace hy = uwb::io::hanyang;
using uwb::solve::TrackErrorOptions;

/// The authors' 3-D error compares the estimate with truth z + 1 m (their script's
/// `estimated_z + 1`): with that offset their 3-D figures reproduce too.
constexpr double kAuthorsTruthZOffset_m = 1.0;
/// Tolerance of `eval --check` against RMSD_results.txt.
constexpr double kCheckTol_m = 1e-3;

struct Scored {
  uwb::solve::TrackError err;
  std::size_t in_window = 0;
};

Scored score(const hy::DynamicCase& c, const std::vector<uwb::PositionRecord>& est) {
  const auto w = hy::protocol_window(c.truth, c.trajectory);
  if (!w) throw uwb::io::InputError((c.dir / "trajectory.csv").string(), 0, "",
                                    "the protocol window's start or end point is never reached");
  TrackErrorOptions o;
  o.truth_z_offset_m = kAuthorsTruthZOffset_m;
  Scored s;
  const auto in = hy::in_window(est, *w);
  s.in_window = in.size();
  s.err = uwb::solve::track_error(hy::protocol_truth(c.truth, *w), in, o);
  return s;
}

/// The held score (issue 22 part 4): at each of the authors' LS timestamps inside the protocol
/// window, the latest estimate of `est` at or before it (solve::held_track_error).
uwb::solve::HeldTrackError score_held(const hy::DynamicCase& c, std::vector<uwb::PositionRecord> est) {
  const auto w = *hy::protocol_window(c.truth, c.trajectory);
  std::stable_sort(est.begin(), est.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  std::vector<double> instants;
  for (const auto& p : hy::in_window(c.ls, w)) instants.push_back(p.t);
  TrackErrorOptions o;
  o.truth_z_offset_m = kAuthorsTruthZOffset_m;
  return uwb::solve::held_track_error(hy::protocol_truth(c.truth, w), est, instants, o, hy::kLongHold_s);
}

std::string case_name(const fs::path& dir) {
  const fs::path d = fs::absolute(dir).lexically_normal();
  const fs::path p = d.filename().empty() ? d.parent_path() : d;
  return p.parent_path().filename().string() + "/" + p.filename().string();
}

// ---- eval -----------------------------------------------------------------------------------

struct EvalArgs {
  std::vector<std::string> cases;
  std::string estimates;
  bool check = false;
  bool lenient = false;
};

int run_eval(const EvalArgs& a) {
  bool ok = true;
  std::printf("%-22s %-6s %6s %10s %10s %10s %10s %10s\n", "case", "est", "n", "rmse_2d", "published",
              "rmse_3d+1", "published", "held_2d");
  for (const std::string& dir : a.cases) {
    uwb::io::ReadReport report;
    const hy::DynamicCase c = hy::read_dynamic_case(dir, {}, {.lenient = a.lenient}, &report);
    std::fprintf(stderr, "  %s: %s\n", case_name(dir).c_str(), report.summary().c_str());
    hy::PublishedRmse pub;
    if (fs::exists(fs::path(dir) / "RMSD_results.txt"))
      pub = hy::read_rmsd_results(fs::path(dir) / "RMSD_results.txt");
    auto row = [&](const char* label, const std::vector<uwb::PositionRecord>& est,
                   std::optional<double> p2, std::optional<double> p3) {
      const Scored s = score(c, est);
      const uwb::solve::HeldTrackError h = score_held(c, est);
      std::printf("%-22s %-6s %6zu %10.6f %10s %10.6f %10s %10.6f\n", case_name(dir).c_str(), label,
                  s.err.stats_2d.n, s.err.stats_2d.rmse,
                  p2 ? std::to_string(*p2).c_str() : "-", s.err.stats_3d.rmse,
                  p3 ? std::to_string(*p3).c_str() : "-", h.err.stats_2d.rmse);
      if (p2 && std::abs(s.err.stats_2d.rmse - *p2) > kCheckTol_m) ok = false;
      if (p3 && std::abs(s.err.stats_3d.rmse - *p3) > kCheckTol_m) ok = false;
    };
    if (!a.estimates.empty()) {
      row("file", hy::read_estimates(a.estimates), {}, {});
    } else {
      row("LS", c.ls, pub.ls_2d, pub.ls_3d);
      row("ESKF", c.eskf, pub.eskf_2d, pub.eskf_3d);
    }
  }
  std::printf("held_2d: the estimates held (zero-order) at the authors' LS instants in the window\n");
  if (a.check) {
    std::printf("check (|ours - published| <= %.0e m): %s\n", kCheckTol_m, ok ? "pass" : "FAIL");
    return ok ? kExitOk : kExitFailure;
  }
  return kExitOk;
}

// ---- run ------------------------------------------------------------------------------------

struct RunArgs {
  std::vector<std::string> cases;
  std::string pipeline = "ekf";             ///< ekf (filter::RangeTrack) or epochs (RangeTracker)
  double range_sigma = hy::kWalkingRangeSigma_m;
  double range_delay = hy::kRangeAverageDelay_s;
  double q = hy::kWalkingAccelDensity_m2ps3;
  double gate_probability = uwb::filter::GateOptions{}.probability;
  int adaptive_window = uwb::filter::RangeTrackOptions{}.adaptive_window;
  double consider_anchor_sigma = uwb::filter::RangeTrackOptions{}.consider_anchor_sigma_m;
  double consider_anchor_tau = uwb::filter::RangeTrackOptions{}.consider_anchor_tau_s;
  double consider_common_sigma = uwb::filter::RangeTrackOptions{}.consider_common_sigma_m;
  double consider_common_tau = uwb::filter::RangeTrackOptions{}.consider_common_tau_s;
  bool check_nees = false;
  std::string solver = "gn", channel = "los", out, errors;
  int dim = 2;
  double height = hy::kTagAntennaHeight_m;
  double window = hy::kEpochWindow_s;
  double range_gate = 0, position_gate = 0, max_speed = hy::kMaxWalkSpeed_mps;
  int reopen = hy::kGateReopenAfter;
  bool gated = false, check = false, sliding = false;
  bool track = false;                       ///< the fixes through filter::FixTracker
  uwb::filter::FixTrackerOptions track_opts;
  bool check_eskf = false;                  ///< --check against the published ESKF instead of LS
  bool lenient = false;                     ///< skip and count bad rows instead of stopping
};

// The fixes through the constant-velocity tracker (filter::FixTracker, 2-D or 3-D as solved):
// one estimate per fix, the fix's covariance as its measurement noise.
std::vector<uwb::PositionRecord> track_fixes(const std::vector<uwb::PositionRecord>& fixes, int dim,
                                             const uwb::filter::FixTrackerOptions& o) {
  std::vector<uwb::PositionRecord> out;
  out.reserve(fixes.size());
  const auto run = [&](auto tracker, auto dim_tag) {
    constexpr int D = decltype(dim_tag)::value;
    for (const uwb::PositionRecord& f : fixes) {
      const uwb::Mat3 cov = uwb::unpack_cov(f.cov);
      const uwb::Vec3 p(f.x, f.y, f.z);
      const auto e = tracker.push(f.t, p.head<D>(), cov.topLeftCorner<D, D>());
      if (e.status == uwb::filter::UpdateStatus::kInvalidInput) continue;
      uwb::PositionRecord r = f;
      r.x = e.p(0);
      r.y = e.p(1);
      if constexpr (D == 3) r.z = e.p(2);
      uwb::Mat3 c = uwb::Mat3::Zero();
      c.topLeftCorner<D, D>() = e.cov;
      r.cov = uwb::pack_cov(c);
      out.push_back(std::move(r));
    }
    return tracker.counters();
  };
  const uwb::filter::FixTrackerCounters k =
      dim == 3 ? run(uwb::filter::FixTracker<3>(o), std::integral_constant<int, 3>{})
               : run(uwb::filter::FixTracker<2>(o), std::integral_constant<int, 2>{});
  std::fprintf(stderr, "  tracking filter: %llu fixes, %llu gated, %llu re-opened, %llu restarts\n",
               static_cast<unsigned long long>(k.fixes), static_cast<unsigned long long>(k.gated),
               static_cast<unsigned long long>(k.reopened), static_cast<unsigned long long>(k.restarts));
  return out;
}

uwb::solve::SolverKind parse_solver(const std::string& s) {
  if (const auto kind = uwb::solve::parse_solver_kind(s)) return *kind;
  throw std::invalid_argument("--solver: must be linear, wls, gn, lm or robust (got '" + s + "')");
}

int run_run(RunArgs a) {
  // --gated, --track, --sliding and the gate options are variants of the per-epoch pipeline.
  const bool epoch_flags = a.gated || a.track || a.sliding || a.range_gate > 0 || a.position_gate > 0;
  if (epoch_flags && a.pipeline == "ekf") a.pipeline = "epochs";
  if (a.pipeline != "ekf" && a.pipeline != "epochs")
    throw std::invalid_argument("--pipeline: must be ekf or epochs (got '" + a.pipeline + "')");
  const bool ekf = a.pipeline == "ekf";
  if (a.gated) {
    if (a.range_gate == 0) a.range_gate = hy::kRangeJumpGate_m;
    if (a.position_gate == 0) a.position_gate = hy::kPositionJumpGate_m;
  }
  uwb::solve::RangeTrackerOptions t;
  t.solver = parse_solver(a.solver);
  t.solve.dim = a.dim;
  if (a.dim == 2 && a.height >= 0) t.solve.known_height_m = a.height;
  if (a.channel == "los") {
    t.bias = uwb::model::kHanyangLosBias;
    t.sigma = uwb::model::kHanyangLosSigma;
  } else if (a.channel == "nlos") {
    t.bias = uwb::model::kHanyangNlosBias;
    t.sigma = uwb::model::kHanyangNlosSigma;
  } else if (a.channel != "none") {
    throw std::invalid_argument("--channel: must be los, nlos or none (got '" + a.channel + "')");
  }
  t.range_jump_m = a.range_gate;
  t.position_jump_m = a.position_gate;
  t.max_speed_mps = a.max_speed;
  t.reopen_after = a.reopen;
  if (std::string e = t.validate(); !e.empty()) throw std::invalid_argument(e);
  if (a.track)
    if (std::string e = a.track_opts.validate(); !e.empty()) throw std::invalid_argument("--track-q: " + e);
  uwb::filter::RangeTrackOptions ro;
  ro.solve = t.solve;
  ro.bias = t.bias;
  ro.range_sigma_m = a.range_sigma;
  ro.range_delay_s = a.range_delay;
  ro.q_m2ps3 = a.q;
  ro.start_window_s = a.window;
  ro.kalman.gate.probability = a.gate_probability;
  ro.adaptive_window = a.adaptive_window;
  ro.consider_anchor_sigma_m = a.consider_anchor_sigma;
  ro.consider_anchor_tau_s = a.consider_anchor_tau;
  ro.consider_common_sigma_m = a.consider_common_sigma;
  ro.consider_common_tau_s = a.consider_common_tau;
  if (ekf)
    if (std::string e = ro.validate(); !e.empty()) throw std::invalid_argument(e);

  std::printf("pipeline: %s\n", ekf ? "ekf (filter::RangeTrack: one constant-velocity update per range)"
                                    : "epochs (solve::RangeTracker per epoch)");
  std::printf("%-22s %6s %6s %8s %8s %8s | %8s %5s %6s | %6s %6s | %8s %8s %8s\n", "case", "n",
              "avail", "rmse_2d", "p95", "max", "held_2d", "miss", ">0.5s", "nees", ">99.7", "LS",
              "ESKF", "ESKF@LS");
  bool ok = true, nees_ok = true;
  std::ofstream errors;
  if (!a.errors.empty()) {
    errors.open(a.errors);
    if (!errors) throw std::invalid_argument("--errors: cannot write " + a.errors);
    errors << "case,t,x,y,truth_x,truth_y,err_2d_m,pdop,cov_xx,cov_xy,cov_yy\n";
  }
  std::ofstream out;
  if (!a.out.empty()) {
    out.open(a.out);
    if (!out) throw std::invalid_argument("--out: cannot write " + a.out);
    out << "timestamp,x,y,z\n";
  }
  for (const std::string& dir : a.cases) {
    uwb::io::ReadReport report;
    const hy::DynamicCase c = hy::read_dynamic_case(dir, {}, {.lenient = a.lenient}, &report);
    std::fprintf(stderr, "  %s: %s\n", case_name(dir).c_str(), report.summary().c_str());
    const auto w = *hy::protocol_window(c.truth, c.trajectory);
    std::vector<uwb::PositionRecord> est;
    std::size_t inputs_in = 0;  // epochs (epochs) or ranges (ekf) inside the window
    if (ekf) {
      uwb::filter::RangeTrack track(c.site, ro);
      est = uwb::filter::track_ranges(track, c.ranges);
      for (const auto& r : c.ranges) inputs_in += (r.t >= w.t_start && r.t <= w.t_end) ? 1 : 0;
      const auto& k = track.counters();
      std::fprintf(stderr,
                   "  %s: %llu ranges, %llu accepted, %llu gated (%llu re-opened), %llu starts, %llu "
                   "before the first start\n",
                   case_name(dir).c_str(), static_cast<unsigned long long>(k.ranges),
                   static_cast<unsigned long long>(k.accepted), static_cast<unsigned long long>(k.gated),
                   static_cast<unsigned long long>(k.reopened), static_cast<unsigned long long>(k.starts),
                   static_cast<unsigned long long>(k.waiting));
    } else {
      uwb::solve::EpochOptions eo;
      eo.window_s = a.window;
      eo.repeats = uwb::solve::Repeats::kLatest;
      eo.sliding = a.sliding;
      uwb::solve::RangeTracker tracker(c.site, t);
      std::vector<double> epoch_t;
      est = uwb::solve::track_epochs(tracker, c.ranges, eo, &epoch_t);
      if (a.track) est = track_fixes(est, a.dim, a.track_opts);
      for (double te : epoch_t) inputs_in += (te >= w.t_start && te <= w.t_end) ? 1 : 0;
      const auto& k = tracker.counters();
      std::fprintf(stderr,
                   "  %s: %d epochs, %d fixes; ranges gated %d/%d (re-opened %d); fixes gated %d "
                   "(re-opened %d); solves:",
                   case_name(dir).c_str(), k.epochs, k.fixes, k.ranges_gated, k.ranges,
                   k.range_gate_reopened, k.fixes_gated, k.position_gate_reopened);
      for (const auto& [name, n] : k.solve_status) std::fprintf(stderr, " %s %d", name.c_str(), n);
      std::fprintf(stderr, "\n");
    }
    const Scored s = score(c, est);
    const uwb::solve::HeldTrackError held = score_held(c, est);
    const uwb::solve::HeldTrackError eskf_held = score_held(c, c.eskf);
    const auto in = hy::in_window(est, w);
    const uwb::solve::NeesStats nees =
        uwb::solve::nees_2d_stats(hy::protocol_truth(c.truth, w), in);
    hy::PublishedRmse pub;
    if (fs::exists(fs::path(dir) / "RMSD_results.txt"))
      pub = hy::read_rmsd_results(fs::path(dir) / "RMSD_results.txt");
    const auto& st = s.err.stats_2d;
    const double held_n = static_cast<double>(held.err.stats_2d.n);
    std::printf("%-22s %6zu %5.1f%% %8.3f %8.3f %8.2f | %8.3f %5zu %5.1f%% | %6.2f %5.1f%% | %8.3f %8.3f %8.3f\n",
                case_name(dir).c_str(), st.n,
                inputs_in ? 100.0 * static_cast<double>(st.n) / static_cast<double>(inputs_in) : 0.0,
                st.rmse, st.p95, st.max, held.err.stats_2d.rmse, held.n_missing,
                held_n > 0 ? 100.0 * static_cast<double>(held.n_held_long) / held_n : 0.0, nees.mean,
                100.0 * nees.outside, pub.ls_2d.value_or(NAN), pub.eskf_2d.value_or(NAN),
                eskf_held.err.stats_2d.rmse);
    // Both scores must win: on our own fixes against the published figure, and held at the LS
    // instants against the estimator held the same way (LS held at its own instants is LS).
    if (a.check_eskf) {
      if (!(pub.eskf_2d && st.rmse < *pub.eskf_2d)) ok = false;
      if (!(held.err.stats_2d.rmse < eskf_held.err.stats_2d.rmse)) ok = false;
    } else {
      if (!(pub.ls_2d && st.rmse < *pub.ls_2d && held.err.stats_2d.rmse < *pub.ls_2d)) ok = false;
    }
    if (!(std::abs(nees.mean - 2.0) <= 0.4 && nees.outside <= 0.01)) nees_ok = false;
    if (errors) {
      for (std::size_t k = 0; k < s.err.t.size(); ++k) {
        const auto& p = in[s.err.index[k]];
        const uwb::Mat3 cv = uwb::unpack_cov(p.cov);
        errors << case_name(dir) << ',' << std::setprecision(15) << p.t << ',' << p.x << ','
               << p.y << ',' << s.err.truth[k].x() << ',' << s.err.truth[k].y() << ','
               << s.err.err_2d_m[k] << ',' << p.pdop.value_or(NAN) << ',' << cv(0, 0) << ','
               << cv(0, 1) << ',' << cv(1, 1) << '\n';
      }
    }
    if (out)
      for (const auto& p : est)
        out << std::setprecision(19) << p.t * 1e9 << ',' << std::setprecision(10) << p.x << ','
            << p.y << ',' << p.z << '\n';
  }
  std::printf("rmse_2d: over our estimates in the window; held_2d: our latest estimate at each of the "
              "authors' LS instants in the window (miss: instants before our first estimate; "
              ">0.5s: held longer); nees: mean 2-D NEES of our estimates in the window against the "
              "interpolated truth (2 when consistent), >99.7: share outside their 99.7 %% ellipse "
              "(0.3 %% when consistent); ESKF@LS: the published ESKF held at the LS instants\n");
  int rc = kExitOk;
  if (a.check) {
    std::printf("check (rmse_2d and held_2d below published %s on every case): %s\n",
                a.check_eskf ? "ESKF (held at the LS instants for held_2d)" : "LS", ok ? "pass" : "FAIL");
    if (!ok) rc = kExitFailure;
  }
  if (a.check_nees) {
    std::printf("check-nees (mean NEES within 2 +/- 20 %% and <= 1 %% outside the 99.7 %% ellipse): %s\n",
                nees_ok ? "pass" : "FAIL");
    if (!nees_ok) rc = kExitFailure;
  }
  return rc;
}

// ---- fit ------------------------------------------------------------------------------------

struct FitArgs {
  std::string root;
  std::string header;
  bool strict = false;
  int min_samples = 10;
};

struct Line {
  double a = 0, b = 0, rms = 0;  // y = a + b x
  std::size_t n = 0;
};

/// Ordinary least-squares line through (x, y), by Eigen's QR (a two-parameter regression, not
/// a positioning solve).
Line fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  Line l;
  l.n = x.size();
  if (x.size() < 2) return l;
  Eigen::MatrixXd A(x.size(), 2);
  Eigen::VectorXd v(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    A(Eigen::Index(i), 0) = 1.0;
    A(Eigen::Index(i), 1) = x[i];
    v(Eigen::Index(i)) = y[i];
  }
  const Eigen::Vector2d c = A.colPivHouseholderQr().solve(v);
  l.a = c(0);
  l.b = c(1);
  l.rms = std::sqrt((A * c - v).squaredNorm() / static_cast<double>(x.size()));
  return l;
}

int run_fit(const FitArgs& a) {
  uwb::io::ReadReport report;
  const auto files = hy::read_static_tree(a.root, uwb::io::ReadOptions{.lenient = !a.strict}, &report);
  std::printf("static files: %zu; %s\n", files.size(), report.summary().c_str());
  struct Fit {
    Line bias, sigma;
    std::size_t files = 0, empty = 0, samples = 0;
  };
  std::map<bool, Fit> fits;
  std::printf("\n%-5s %7s %6s %5s %10s %10s\n", "cond", "d_m", "h_m", "n", "bias_m", "sigma_m");
  for (bool los : {true, false}) {
    std::vector<double> d, b, s;
    Fit& f = fits[los];
    for (const auto& sf : files) {
      if (sf.los != los) continue;
      ++f.files;
      if (static_cast<int>(sf.range_m.size()) < a.min_samples) {
        ++f.empty;
        continue;
      }
      double sum = 0, sum2 = 0;
      for (double r : sf.range_m) sum += r;
      const double n = static_cast<double>(sf.range_m.size());
      const double mean = sum / n;
      for (double r : sf.range_m) sum2 += (r - mean) * (r - mean);
      const double sd = std::sqrt(sum2 / (n - 1));
      d.push_back(sf.true_distance_m);
      b.push_back(mean - sf.true_distance_m);
      s.push_back(sd);
      f.samples += sf.range_m.size();
      if (sf.height_m == 1.0)  // one height printed in full; the fit uses all heights
        std::printf("%-5s %7.1f %6.3f %5zu %10.4f %10.4f\n", los ? "LOS" : "NLOS",
                    sf.true_distance_m, sf.height_m, sf.range_m.size(), mean - sf.true_distance_m, sd);
    }
    f.bias = fit_line(d, b);
    f.sigma = fit_line(d, s);
  }
  std::printf("\nfitted (per-file mean error and sample std vs true distance, all heights):\n");
  std::printf("%-5s %6s %8s %10s %10s %9s %10s %10s %9s\n", "cond", "files", "samples", "b0_m",
              "b1", "rms_m", "s0_m", "s1", "rms_m");
  for (bool los : {true, false}) {
    const Fit& f = fits[los];
    std::printf("%-5s %6zu %8zu %10.4f %10.6f %9.4f %10.4f %10.6f %9.4f   (%zu files < %d samples)\n",
                los ? "LOS" : "NLOS", f.bias.n, f.samples, f.bias.a, f.bias.b, f.bias.rms,
                f.sigma.a, f.sigma.b, f.sigma.rms, f.empty, a.min_samples);
  }
  if (!a.header.empty()) {
    std::ofstream h(a.header);
    if (!h) throw std::invalid_argument("--header: cannot write " + a.header);
    auto emit = [&](const char* name, const Fit& f) {
      h << "/// " << name << ": " << f.bias.n << " files, " << f.samples << " ranges.\n"
        << "inline constexpr RangeBias kHanyang" << name << "Bias{" << std::setprecision(6)
        << f.bias.a << ", " << f.bias.b << "};\n"
        << "inline constexpr RangeSigma kHanyang" << name << "Sigma{" << f.sigma.a << ", "
        << f.sigma.b << ", kSigmaFloor_m};\n";
    };
    h << "// generated by: uwbkit hanyang fit " << a.root << " --header <this file>\n";
    emit("Los", fits[true]);
    emit("Nlos", fits[false]);
    std::printf("wrote %s\n", a.header.c_str());
  }
  return kExitOk;
}

// ---- registration ---------------------------------------------------------------------------

const Command kHanyang{
    "hanyang", "Hanyang outdoor UWB dataset: evaluate, run our pipeline, fit the channel",
    [](CLI::App& sub, int& exit_code) {
      sub.require_subcommand(1);
      auto eval = std::make_shared<EvalArgs>();
      CLI::App* e = sub.add_subcommand(
          "eval", "Authors' protocol on their LS.csv/ESKF.csv (or --estimates) vs RMSD_results.txt");
      e->add_option("cases", eval->cases, "case folders (.../LOS/Trajectory_A/Case_1 ...)")
          ->required()->check(CLI::ExistingDirectory);
      e->add_option("--estimates", eval->estimates, "score this timestamp,x,y,z file instead")
          ->check(CLI::ExistingFile);
      e->add_flag("--check", eval->check, "exit 1 unless every figure is within 1 mm");
      e->add_flag("--lenient", eval->lenient, "skip and count malformed rows instead of stopping");
      e->callback([eval, &exit_code] { exit_code = run_eval(*eval); });

      auto run = std::make_shared<RunArgs>();
      CLI::App* r = sub.add_subcommand("run", "Ranges-only positioning on dynamic cases, scored "
                                              "with the authors' protocol");
      r->add_option("cases", run->cases, "case folders")->required()->check(CLI::ExistingDirectory);
      r->add_option("--pipeline", run->pipeline,
                    "ekf: one constant-velocity EKF update per range (recommended); epochs: a "
                    "multilateration fix per epoch (--gated, --track, --sliding imply it)")
          ->capture_default_str();
      r->add_option("--range-sigma", run->range_sigma, "ekf: range sigma of the track [m]")
          ->capture_default_str();
      r->add_option("--range-delay", run->range_delay,
                    "ekf: a range describes the tag this long before its stamp [s]")
          ->capture_default_str();
      r->add_option("--q", run->q, "ekf: acceleration density [m^2/s^3]")->capture_default_str();
      r->add_option("--gate-probability", run->gate_probability,
                    "ekf: chi-square probability of the range gate")
          ->capture_default_str();
      r->add_option("--adaptive-window", run->adaptive_window,
                    "ekf: estimate each anchor's range variance from its last ~N accepted "
                    "innovations (covariance matching); 0 keeps --range-sigma fixed")
          ->capture_default_str();
      r->add_option("--bias-sigma", run->consider_anchor_sigma,
                    "ekf: sd of each anchor's slowly varying range bias, a consider state (0: off) [m]")
          ->capture_default_str();
      r->add_option("--bias-tau", run->consider_anchor_tau,
                    "ekf: its correlation time [s]")
          ->capture_default_str();
      r->add_option("--common-bias-sigma", run->consider_common_sigma,
                    "ekf: sd of a range bias common to all anchors, a consider state (0: off) [m]")
          ->capture_default_str();
      r->add_option("--common-bias-tau", run->consider_common_tau,
                    "ekf: its correlation time (inf: a constant) [s]")
          ->capture_default_str();
      r->add_flag("--check-nees", run->check_nees,
                  "exit 1 unless mean NEES is within 2 +/- 20 % and <= 1 % of estimates fall outside "
                  "their 99.7 % ellipse on every case");
      r->add_option("--solver", run->solver, "epochs: linear, wls, gn, lm or robust")->capture_default_str();
      r->add_option("--dim", run->dim, "2 or 3")->capture_default_str();
      r->add_option("--height", run->height,
                    "known tag height with --dim 2 [m] (negative: planar 2-D)")
          ->capture_default_str();
      r->add_option("--channel", run->channel,
                    "bias/sigma model: los, nlos (channel_defaults.hpp) or none (0.1 m, no bias)")
          ->capture_default_str();
      r->add_option("--window", run->window, "epoch window [s] (ekf: ranges this recent form the start fix)")->capture_default_str();
      r->add_flag("--sliding", run->sliding, "one epoch per range arrival with held ranges (as the authors' LS)");
      r->add_flag("--track", run->track, "the fixes through the constant-velocity tracking filter (filter::FixTracker)");
      r->add_option("--track-q", run->track_opts.q_m2ps3, "its acceleration density [m^2/s^3]")->capture_default_str();
      r->add_flag("--check-eskf", run->check_eskf,
                  "with --check: beat the published ESKF (with IMU; held at the LS instants for "
                  "held_2d), not LS");
      r->add_flag("--gated", run->gated, "temporal gating with the documented defaults");
      r->add_option("--range-gate", run->range_gate, "range-jump gate [m] (0: off)");
      r->add_option("--position-gate", run->position_gate, "position-jump gate [m] (0: off)");
      r->add_option("--max-speed", run->max_speed, "tag top speed for the gates [m/s]")
          ->capture_default_str();
      r->add_option("--reopen", run->reopen, "re-open a gate after N rejections")
          ->capture_default_str();
      r->add_option("--out", run->out, "write the fixes as timestamp(ns),x,y,z");
      r->add_option("--errors", run->errors, "write per-fix errors, PDoP and 2-D covariance (CSV)");
      r->add_flag("--check", run->check,
                  "exit 1 unless rmse_2d and held_2d are below published LS on every case");
      r->add_flag("--lenient", run->lenient, "skip and count malformed rows instead of stopping");
      r->callback([run, &exit_code] { exit_code = run_run(*run); });

      auto fit = std::make_shared<FitArgs>();
      CLI::App* f = sub.add_subcommand("fit", "Affine range bias and sigma vs distance from "
                                              "Static_measurements (LOS and NLOS)");
      f->add_option("root", fit->root, "the Static_measurements folder")
          ->required()->check(CLI::ExistingDirectory);
      f->add_option("--header", fit->header, "write the constants as C++ lines to this file");
      f->add_option("--min-samples", fit->min_samples, "skip files with fewer ranges")
          ->capture_default_str();
      f->add_flag("--strict", fit->strict, "stop at the first malformed row");
      f->callback([fit, &exit_code] { exit_code = run_fit(*fit); });
    }};

}  // namespace
}  // namespace uwbkit
