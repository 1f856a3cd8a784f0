// `uwbkit study dtdoa-uncertainty | dtdoa-delta | dtdoa-moving`: thesis 2.5.2's Tables 2.8-2.10
// and the Delta_{i,m} = 16 ms experiment, on the simulated lab of scenarios/lab-2.5.yaml run
// through the DTDoA tag pipeline (uwb::sync::DtdoaEngine). Each prints our numbers beside the
// thesis's; docs/studies.md says where and why they differ.
//
// The scenario file gives the anchors, clocks (+-10 ppm, sigma_eta = 0.45 ns) and protocol
// (slot 3 ms, pair gap 1.1 ms); each study then replaces the tags (static test points or the
// 1 m/s carriage) and the channel: "clean" is the ideal channel, so the clock jitter is the only
// noise and the model comparison is exact; "hanyang" is the DWM1001 fit of the scenario.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "share.hpp"
#include "study.hpp"
#include "uwb/core/constants.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/simulator.hpp"
#include "uwb/sync/dtdoa.hpp"
#include "uwb/sync/dtdoa_uncertainty.hpp"

namespace uwbkit {
namespace {

using uwb::sim::Role;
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

// The thesis's static test points P_i are not given as coordinates: four points inside the
// assumed room of lab-2.5.yaml, at the tag height of the carriage (1.2 m).
const std::vector<uwb::Vec3> kTestPoints = {
    {6.0, 6.0, 1.2}, {3.0, 3.0, 1.2}, {8.0, 4.0, 1.2}, {5.0, 7.0, 1.2}};

void set_static_tags(Scenario& s, const std::vector<uwb::Vec3>& points) {
  // The new tags take the clocks the scenario drew for its own tags, in turn.
  std::vector<uwb::sim::ClockParams> clocks;
  for (const auto& d : s.devices)
    if (d.role == Role::kTag) clocks.push_back(d.clock);
  std::erase_if(s.devices, [](const uwb::sim::Device& d) { return d.role == Role::kTag; });
  s.bodies.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    uwb::sim::Device d;
    d.id = "P";
    d.id.append(std::to_string(i + 1));
    d.role = Role::kTag;
    d.trajectory = uwb::sim::make_static(points[i]);
    d.clock = clocks[i % clocks.size()];
    d.clock.skew_ppm = std::clamp(d.clock.skew_ppm + static_cast<double>(i), -10.0, 10.0);
    s.devices.push_back(std::move(d));
  }
}

void set_channel(Scenario& s, const std::string& name) { s.channel = uwb::sim::channel_preset(name); }

double slot_of(const Scenario& s) { return std::get<uwb::sim::DtdoaProtocol>(s.protocol).slot_s; }
int n_anchors(const Scenario& s) {
  return static_cast<int>(std::get<uwb::sim::DtdoaProtocol>(s.protocol).order.size());
}
double cycle_of(const Scenario& s) {
  const auto& p = std::get<uwb::sim::DtdoaProtocol>(s.protocol);
  return p.cycle_s > 0 ? p.cycle_s : (n_anchors(s) + 1) * p.slot_s;
}

uwb::Site site_of(const Scenario& s) {
  uwb::Site site;
  for (const auto& d : s.devices) {
    if (d.role == Role::kTag) continue;
    uwb::Anchor a;
    a.id = d.id;
    a.p_world = d.trajectory->position(0);
    if (d.role == Role::kMaster) a.role = "master";
    site.anchors.push_back(a);
  }
  return site;
}

// What one tag heard of one cycle: the true reception times of its frames.
struct CycleTimes {
  std::int64_t cycle = -1;
  std::vector<double> t;
};

struct TagRun {
  std::vector<uwb::TdoaRecord> tdoa;
  std::vector<std::pair<uwb::PositionRecord, CycleTimes>> fixes;
};

struct Run {
  std::map<std::string, TagRun> tags;
  uwb::sync::DtdoaCounters counters;
};

// Simulates `cycles` cycles (plus one second for the clock fits to fill) and runs the pipeline
// on what the tags hear, keeping the tdoa and position records and, per fix, the reception
// times of its cycle (the references of Table 2.10).
Run run(Scenario s, std::uint64_t seed, int cycles, double known_height_m, const std::string& label,
        bool quiet) {
  s.duration_s = 1.0 + cycles * cycle_of(s);
  s.outputs.truth_rate_hz = 0;
  const uwb::Site site = site_of(s);
  uwb::sync::DtdoaOptions opts;
  opts.solver.dim = 2;
  opts.solver.known_height_m = known_height_m;
  uwb::sync::DtdoaEngine engine(site, opts);
  Run out;
  std::map<std::string, CycleTimes> cur, prev;
  std::vector<uwb::Record> produced;
  const auto take = [&](bool from_flush) {
    for (auto& r : produced) {
      if (auto* t = std::get_if<uwb::TdoaRecord>(&r)) out.tags[t->tag].tdoa.push_back(*t);
      if (auto* p = std::get_if<uwb::PositionRecord>(&r))
        out.tags[p->id].fixes.emplace_back(*p, from_flush ? cur[p->id] : prev[p->id]);
    }
    produced.clear();
  };
  uwb::sim::RecordSink sink(s, [&](const uwb::Record& r) {
    const auto* rx = std::get_if<uwb::RxRecord>(&r);
    if (!rx || site.find(rx->rx) >= 0) return;
    CycleTimes& c = cur[rx->rx];
    if (rx->seq / 2 != c.cycle) {
      prev[rx->rx] = c;
      c = CycleTimes{rx->seq / 2, {}};
    }
    c.t.push_back(rx->t);
    engine.push(r, produced);
    take(false);
  });
  Progress progress(label, static_cast<std::size_t>(s.duration_s * 1000));
  uwb::sim::RunOptions ro;
  ro.seed = seed;
  if (!quiet) ro.progress = [&](double t) { progress.update(static_cast<std::size_t>(t * 1000)); };
  uwb::sim::simulate(s, sink, ro);
  engine.flush(produced);
  take(true);
  if (!quiet) progress.finish();
  out.counters = engine.totals();
  return out;
}

struct Stats {
  double n = 0, sum = 0, sum2 = 0;
  void add(double x) {
    ++n;
    sum += x;
    sum2 += x * x;
  }
  double mean() const { return n > 0 ? sum / n : 0; }
  double var() const { return n > 1 ? (sum2 - sum * sum / n) / (n - 1) : 0; }
  double sd() const { return std::sqrt(std::max(0.0, var())); }
};

// Per anchor (slot order), the tdoa error statistics pooled over the test points: each point's
// variance about its own mean, averaged (Table 2.8's sigma is per position, "the same for all").
struct AnchorStats {
  double sd_m = 0, bias_m = 0;
  std::size_t n = 0;
};

std::vector<AnchorStats> tdoa_stats(const Run& r, const Scenario& s, const std::vector<uwb::Vec3>& pts) {
  const auto& order = std::get<uwb::sim::DtdoaProtocol>(s.protocol).order;
  const uwb::Site site = site_of(s);
  const int master = [&] {
    for (std::size_t i = 0; i < site.anchors.size(); ++i)
      if (site.anchors[i].role) return static_cast<int>(i);
    return 0;
  }();
  const uwb::Vec3 pm = site.anchors[static_cast<std::size_t>(master)].p_world;
  std::vector<AnchorStats> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const uwb::Vec3 pa = site.anchors[static_cast<std::size_t>(site.find(order[k]))].p_world;
    double var = 0, bias = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      std::string id = "P";
      id.append(std::to_string(i + 1));
      const auto it = r.tags.find(id);
      if (it == r.tags.end()) continue;
      const double truth = (pts[i] - pa).norm() - (pts[i] - pm).norm();
      Stats st;
      for (const auto& t : it->second.tdoa)
        if (t.anchor_b == order[k]) st.add(t.ddiff_m - truth);
      var += st.var();
      bias += st.mean();
      n += static_cast<std::size_t>(st.n);
    }
    out[k] = {std::sqrt(var / static_cast<double>(pts.size())),
              bias / static_cast<double>(pts.size()), n};
  }
  return out;
}

uwb::sync::DtdoaEstimatorSpec estimator_spec(const Scenario& s, const uwb::sync::DtdoaOptions& o) {
  const auto& p = std::get<uwb::sim::DtdoaProtocol>(s.protocol);
  uwb::sync::DtdoaEstimatorSpec e;
  e.slot_s = p.slot_s;
  e.pair_gap_s = p.pair_gap_s;
  e.cycle_s = cycle_of(s);
  e.anchor_window_s = o.anchor_sync.window_s;
  e.tag_window_s = o.tag_sync.window_s;
  const double j = s.devices.front().clock.jitter_s;
  e.sigma_master_s = e.sigma_anchor_s = e.sigma_tag_s = j;
  return e;
}

uwb::sync::ThesisUncertaintyParams thesis_params(const Scenario& s, int k) {
  const auto& p = std::get<uwb::sim::DtdoaProtocol>(s.protocol);
  uwb::sync::ThesisUncertaintyParams t;
  const double j = s.devices.front().clock.jitter_s;
  t.sigma_eta_master_s = t.sigma_eta_anchor_s = t.sigma_eta_tag_s = j;
  t.delta_im_s = k * p.slot_s;
  t.delta_i_s = p.pair_gap_s;
  t.sync_interval_s = p.pair_gap_s;  // the master's two frames, Delta_m = Delta_i apart
  return t;
}

// ---- dtdoa-uncertainty ---------------------------------------------------------------------
const int kThesisMeasured28[] = {97, 125, 147, 167, 184};
const int kThesisModel28[] = {72, 93, 110, 124, 137};
const int kThesisNonlinear29[] = {3, 10, 21, 37, 55};
const int kThesisCrlb29[] = {1, 3, 7, 12, 18};

int run_uncertainty(const DtdoaStudyArgs& a) {
  Scenario s = lab_scenario();
  set_static_tags(s, kTestPoints);
  std::printf("dtdoa-uncertainty: seed %llu, %d cycles, %zu static test points, Delta_{k,m} = k "
              "x %.3g ms, Delta_i = %.3g ms, sigma_eta = %.3g ns\n",
              static_cast<unsigned long long>(a.seed), a.cycles, kTestPoints.size(),
              slot_of(s) * 1e3, std::get<uwb::sim::DtdoaProtocol>(s.protocol).pair_gap_s * 1e3,
              s.devices.front().clock.jitter_s * 1e9);
  set_channel(s, "ideal");
  const Run clean = run(s, a.seed, a.cycles, 1.2, "clean", a.quiet);
  const auto sc = tdoa_stats(clean, s, kTestPoints);
  Scenario h = s;
  set_channel(h, "hanyang");
  const Run hy = run(h, a.seed, a.cycles, 1.2, "hanyang", a.quiet);
  const auto sh = tdoa_stats(hy, h, kTestPoints);
  const uwb::sync::DtdoaOptions o;
  const auto spec = estimator_spec(s, o);
  const auto& order = std::get<uwb::sim::DtdoaProtocol>(s.protocol).order;

  std::printf("\nTable 2.8 layout: standard uncertainty of one DTDoA difference [mm]\n");
  std::printf("%-7s %9s %9s %6s %9s %9s %8s | %11s %11s\n", "anchor", "sim", "propag.", "dev",
              "(2.47)", "sim", "bias", "thesis", "thesis");
  std::printf("%-7s %9s %9s %6s %9s %9s %8s | %11s %11s\n", "", "clean", "(ours)", "", "printed",
              "hanyang", "hanyang", "measured", "model");
  bool ok = true;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int slot = static_cast<int>(k + 1);
    const double prop = std::sqrt(uwb::sync::dtdoa_difference_variance_m2(spec, slot));
    const double th = std::sqrt(uwb::sync::thesis::sigma_lambda2_m2(thesis_params(s, slot)));
    const double dev = prop / sc[k].sd_m - 1;
    ok = ok && std::abs(dev) <= a.tolerance && sc[k].n > 0;
    std::printf("%-7s %9.1f %9.1f %+5.0f%% %9.0f %9.1f %+8.1f | %11s %11s\n", order[k].c_str(),
                1e3 * sc[k].sd_m, 1e3 * prop, 100 * dev, 1e3 * th, 1e3 * sh[k].sd_m,
                1e3 * sh[k].bias_m,
                k < 5 ? std::to_string(kThesisMeasured28[k]).c_str() : "-",
                k < 5 ? std::to_string(kThesisModel28[k]).c_str() : "-");
  }
  std::printf("\nTable 2.9 layout: variance of one DTDoA difference [mm^2]\n");
  std::printf("%-7s %11s %11s %11s | %11s %11s\n", "anchor", "sim clean", "propag.", "CRLB",
              "thesis 2.48", "thesis CRLB");
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int slot = static_cast<int>(k + 1);
    std::printf("%-7s %11.0f %11.0f %11.0f | %11s %11s\n", order[k].c_str(),
                1e6 * sc[k].sd_m * sc[k].sd_m,
                1e6 * uwb::sync::dtdoa_difference_variance_m2(spec, slot),
                1e6 * uwb::sync::dtdoa_difference_crlb_m2(spec, slot),
                k < 5 ? std::to_string(kThesisNonlinear29[k]).c_str() : "-",
                k < 5 ? std::to_string(kThesisCrlb29[k]).c_str() : "-");
  }
  std::printf("\nclean: %llu differences, %llu fixes; hanyang: %llu differences, %llu fixes\n",
              static_cast<unsigned long long>(clean.counters.differences),
              static_cast<unsigned long long>(clean.counters.fixes),
              static_cast<unsigned long long>(hy.counters.differences),
              static_cast<unsigned long long>(hy.counters.fixes));
  std::printf("check: propagation within %.0f %% of the clean simulated sigma for every anchor: %s\n",
              100 * a.tolerance, ok ? "PASS" : "FAIL");
  return ok ? kExitOk : kExitFailure;
}

// ---- dtdoa-delta ---------------------------------------------------------------------------
struct FixStats {
  Stats ex, ey;
  std::vector<double> e2d;
  std::size_t cycles = 0;
};

FixStats fix_stats(const Run& r, const std::vector<uwb::Vec3>& pts) {
  FixStats f;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::string id = "P";
    id.append(std::to_string(i + 1));
    const auto it = r.tags.find(id);
    if (it == r.tags.end()) continue;
    for (const auto& [p, times] : it->second.fixes) {
      const double dx = p.x - pts[i].x(), dy = p.y - pts[i].y();
      f.ex.add(dx);
      f.ey.add(dy);
      f.e2d.push_back(std::hypot(dx, dy));
    }
  }
  std::sort(f.e2d.begin(), f.e2d.end());
  return f;
}

double pct(const std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

int run_delta(const DtdoaStudyArgs& a) {
  std::printf("dtdoa-delta: seed %llu, %d cycles per case, %zu static test points\n",
              static_cast<unsigned long long>(a.seed), a.cycles, kTestPoints.size());
  std::printf("\n%-26s %6s %8s %8s %8s %8s %8s %8s %8s %9s\n", "case", "slot", "fixes", "mu_x",
              "sd_x", "mu_y", "sd_y", "p50", "p99", "sd diff");
  std::printf("%-26s %6s %8s %8s %8s %8s %8s %8s %8s %9s\n", "", "[ms]", "", "[mm]", "[mm]",
              "[mm]", "[mm]", "[mm]", "[mm]", "A5 [mm]");
  struct Case {
    const char* name;
    const char* channel;
    double walk_ppm;
  };
  const Case cases[] = {{"clean (jitter only)", "ideal", 0},
                        {"hanyang", "hanyang", 0},
                        {"hanyang + skew walk", "hanyang", 0.01}};
  for (const Case& c : cases) {
    for (double slot : {3e-3, 16e-3}) {
      Scenario s = lab_scenario();
      set_static_tags(s, kTestPoints);
      set_channel(s, c.channel);
      for (auto& d : s.devices) d.clock.skew_walk_ppm = c.walk_ppm;
      std::get<uwb::sim::DtdoaProtocol>(s.protocol).slot_s = slot;
      std::string label = "delta ";
      label.append(c.name);
      const Run r = run(s, a.seed, a.cycles, 1.2, label, a.quiet);
      const FixStats f = fix_stats(r, kTestPoints);
      const auto st = tdoa_stats(r, s, kTestPoints);
      std::printf("%-26s %6.0f %8zu %+8.0f %8.0f %+8.0f %8.0f %8.0f %8.0f %9.0f\n", c.name,
                  slot * 1e3, f.e2d.size(), 1e3 * f.ex.mean(), 1e3 * f.ex.sd(), 1e3 * f.ey.mean(),
                  1e3 * f.ey.sd(), 1e3 * pct(f.e2d, 0.5), 1e3 * pct(f.e2d, 0.99),
                  1e3 * st.back().sd_m);
    }
  }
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
  for (const char* channel : {"ideal", "hanyang"}) {
    Scenario s = lab_scenario();
    std::erase_if(s.devices, [](const uwb::sim::Device& d) { return d.id == "T2"; });
    set_channel(s, channel);
    const int ti = s.find_device("T1");
    const uwb::sim::Trajectory& traj = *s.devices[static_cast<std::size_t>(ti)].trajectory;
    const double z = traj.position(0).z();
    std::string label = "moving ";
    label.append(channel);
    const Run r = run(s, a.seed, a.cycles, z, label, a.quiet);
    const auto it = r.tags.find("T1");
    // Per direction of travel (+x, -x) and both: a motion bias flips sign with the direction.
    Stats first[3][2], mean[3][2], last[3][2];
    std::size_t n[3] = {0, 0, 0};
    if (it != r.tags.end()) {
      for (const auto& [p, times] : it->second.fixes) {
        if (times.t.empty()) continue;
        const uwb::Vec3 p1 = traj.position(times.t.front());
        const uwb::Vec3 p2 = traj.position(times.t.back());
        uwb::Vec3 pbar = uwb::Vec3::Zero();
        for (double t : times.t) pbar += traj.position(t);
        pbar /= static_cast<double>(times.t.size());
        const double vx = traj.position(times.t.front() + 0.01).x() - p1.x();
        const int dir = vx >= 0 ? 0 : 1;
        for (int g : {dir, 2}) {
          ++n[g];
          first[g][0].add(p.x - p1.x());
          first[g][1].add(p.y - p1.y());
          mean[g][0].add(p.x - pbar.x());
          mean[g][1].add(p.y - pbar.y());
          last[g][0].add(p.x - p2.x());
          last[g][1].add(p.y - p2.y());
        }
      }
    }
    const char* dirs[] = {"+x", "-x", "both"};
    for (int g = 0; g < 3; ++g)
      std::printf("%-9s %-5s %7zu | %+8.1f %+8.1f | %+8.1f %+8.1f | %+8.1f %+8.1f | %7.0f %7.0f\n",
                  channel, dirs[g], n[g], 1e3 * first[g][0].mean(), 1e3 * first[g][1].mean(),
                  1e3 * mean[g][0].mean(), 1e3 * mean[g][1].mean(), 1e3 * last[g][0].mean(),
                  1e3 * last[g][1].mean(), 1e3 * mean[g][0].sd(), 1e3 * mean[g][1].sd());
  }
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
