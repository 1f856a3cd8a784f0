// `uwbkit demo`: the main job end to end. Simulates the DTDoA lab of thesis 2.5.3 with 50
// people walking for 60 s (scenarios/demo-lab.yaml), runs every tag's DTDoA pipeline
// (uwb::sync::DtdoaEngine: anchor-master sync, tag clock, eq. (2.46) differences, TDoA solve,
// gates) on the rx records the tag heard, scores each fix against the truth interpolated at
// the fix time, and writes:
//   DIR/demo.sqlite     positions, truth, summary, per-tag scores, anomalies (TrackStore, WAL)
//   DIR/positions.csv   the fixes; DIR/truth.csv the truth (record formats, docs/formats.md)
//   DIR/demo.png        tracks over the site with the anchors, and the error CDF (gnuplot)
// and prints per-tag and overall RMSE, 95th-percentile error, availability, update rate and
// the anomalies the pipelines detected.
//
// Definitions. A cycle is one round of the protocol (cycle_s, 18 ms in the lab); availability
// is the fraction of the run's cycles (duration / cycle_s, per tag) that produced a written
// (accepted) fix; update rate is fixes per second of the run; errors are 2-D (x, y) and 3-D
// against the truth linearly interpolated at the fix time (solve::track_error, fixes outside
// the truth span are not scored). The scoring is uwb::solve::score_tag / score_run
// (solve/track_score.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "command.hpp"
#include "common.hpp"
#include "share.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/io/scenario_override.hpp"
#include "uwb/io/track_store.hpp"
#include "uwb/sim/simulator.hpp"
#include "uwb/solve/track_error.hpp"
#include "uwb/solve/track_score.hpp"
#include "uwb/sync/dtdoa.hpp"

namespace uwbkit {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string scenario = shipped_file("scenarios/demo-lab.yaml").string();
  std::optional<std::int64_t> tags;
  std::optional<double> duration_s;
  std::optional<std::uint64_t> seed;
  std::optional<double> sigma_m;   ///< per-arrival sigma for the pipeline (default: DtdoaOptions')
  std::optional<double> height_m;  ///< known tag height: solve x, y only
  bool track = false;              ///< the constant-velocity tracking filter on every tag
  std::optional<double> track_q;   ///< its acceleration density [m^2/s^3]
  std::string out = ".";
  bool quiet = false;
};

// Passes only what the tag pipelines need on: receptions at tags (not anchor-anchor), and the
// other records (truth).
class TagSink final : public uwb::sim::Sink {
 public:
  TagSink(const uwb::sim::Scenario& s, std::function<void(const uwb::Record&)> write)
      : scenario_(s), inner_(s, std::move(write)) {}
  void on_rx(const uwb::sim::RxEvent& e) override {
    if (scenario_.devices[static_cast<std::size_t>(e.rx)].role == uwb::sim::Role::kTag) inner_.on_rx(e);
  }
  void on_record(const uwb::Record& r) override { inner_.on_record(r); }

 private:
  const uwb::sim::Scenario& scenario_;
  uwb::sim::RecordSink inner_;
};

// The anomaly counters of one tag, by name (the DtdoaCounters fields that mean "something was
// wrong or missing").
std::vector<std::pair<const char*, std::uint64_t>> anomaly_counts(const uwb::sync::DtdoaCounters& c) {
  return {{"too_few", c.too_few},           {"no_sync", c.no_sync},
          {"no_master", c.no_master},       {"unknown_sender", c.unknown_sender},
          {"duplicates", c.duplicates},     {"stale", c.stale},
          {"clock_resets", c.clock_resets}, {"rejected_fixes", c.rejected_fixes},
          {"cold_starts", c.cold_starts},   {"inconsistent", c.inconsistent}};
}

std::uint64_t anomaly_total(const uwb::sync::DtdoaCounters& c) {
  std::uint64_t n = 0;
  for (const auto& [k, v] : anomaly_counts(c)) n += v;
  return n;
}

struct TagTrack {
  std::vector<uwb::TruthRecord> truth;
  std::vector<uwb::PositionRecord> fixes;
};

constexpr int kShownTags = 3;

// Two panels: the tracks (the truth of every tag as grey lines, the fixes of the first
// kShownTags tags as dots coloured by tag) over the site's bounds with the anchors, and the
// empirical CDF of the 2-D and 3-D errors.
void plot_demo(const fs::path& png, const uwb::sim::Scenario& s, const uwb::Site& site,
               const std::map<std::string, TagTrack>& tracks, std::vector<double> e2,
               std::vector<double> e3, const std::string& title) {
  const fs::path script = fs::path(png).replace_extension(".gp");
  {
    std::ofstream gp(script);
    gp << "set terminal pngcairo size 1600,700 font ',11'\n"
       << "set output '" << png.string() << "'\n"
       << "set multiplot layout 1,2 title '" << title << "'\n";
    gp << "$truth << EOD\n";
    for (const auto& [id, tr] : tracks) {
      for (const auto& r : tr.truth) gp << r.x << ' ' << r.y << '\n';
      gp << "\n";
    }
    gp << "EOD\n$fixes << EOD\n";
    // Fixes of the first kShownTags tags only: 50 tags' dots would hide every track.
    int k = 0;
    std::string shown;
    for (const auto& [id, tr] : tracks) {
      if (k == kShownTags) break;
      for (const auto& f : tr.fixes) gp << f.x << ' ' << f.y << ' ' << k << '\n';
      if (!shown.empty()) shown.append(", ");
      shown.append(id);
      ++k;
    }
    gp << "EOD\n$anchors << EOD\n";
    for (const auto& a : site.anchors) gp << a.p_world.x() << ' ' << a.p_world.y() << ' ' << a.id << '\n';
    gp << "EOD\n";
    const auto& b = s.site.bounds;
    const bool bounded = b.max.x() - b.min.x() < 1e3;
    gp << "set title 'truth of all " << tracks.size() << " tags (grey); fixes of " << shown << " (colours)'\n"
       << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\nunset colorbox\nset key below\n"
       << "set palette defined (0 '#1f77b4', 1 '#ff7f0e', 2 '#2ca02c', 3 '#d62728', 4 '#9467bd', "
          "5 '#8c564b', 6 '#e377c2', 7 '#17becf')\n";
    if (bounded)
      gp << "set xrange [" << b.min.x() << ":" << b.max.x() << "]\nset yrange [" << b.min.y() << ":"
         << b.max.y() << "]\n";
    gp << "plot $truth using 1:2 with lines lc rgb '#b0b0b0' lw 1 notitle, \\\n"
       << "  $fixes using 1:2:(int($3)) with points pt 7 ps 0.25 lc palette notitle, \\\n"
       << "  $anchors using 1:2 with points pt 9 ps 2.5 lc rgb 'black' title 'anchors', \\\n"
       << "  $anchors using 1:2:3 with labels offset 1.5,1 font ',12' notitle\n";

    // The CDF, sampled at no more than 2000 points per curve.
    std::sort(e2.begin(), e2.end());
    std::sort(e3.begin(), e3.end());
    auto cdf = [&gp](const char* name, const std::vector<double>& e) {
      gp << "$" << name << " << EOD\n";
      const std::size_t n = e.size();
      const std::size_t step = std::max<std::size_t>(1, n / 2000);
      for (std::size_t i = 0; i < n; i += step)
        gp << e[i] << ' ' << static_cast<double>(i + 1) / static_cast<double>(n) << '\n';
      if (n) gp << e[n - 1] << " 1\n";
      gp << "EOD\n";
    };
    cdf("cdf2", e2);
    cdf("cdf3", e3);
    const double xmax = e3.empty() ? 1.0 : std::max(0.05, uwb::solve::percentile(e3, 99.5));
    gp << "set title 'error CDF over every scored fix'\nset size noratio\nset autoscale\n"
       << "set xlabel 'error [m]'\nset ylabel 'fraction of fixes'\nset grid\nset key inside bottom right\n"
       << "set xrange [0:" << xmax << "]\nset yrange [0:1]\n"
       << "plot $cdf2 using 1:2 with lines lw 2 lc rgb '#1f77b4' title '2-D (x, y)', \\\n"
       << "  $cdf3 using 1:2 with lines lw 2 lc rgb '#d62728' title '3-D'\n"
       << "unset multiplot\n";
  }
  run_gnuplot(script.string(), png.string());
  fs::remove(script);
}

int run_demo(const DemoArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  const std::string text = read_text(a.scenario);
  uwb::sim::Scenario s = uwb::io::parse_scenario(text, a.scenario, a.seed);  // the file as written
  if (a.tags || a.duration_s) {
    const std::string changed =
        uwb::io::apply_overrides(text, a.scenario, {.duration_s = a.duration_s, .group_count = a.tags});
    s = uwb::io::parse_scenario(changed, a.scenario, a.seed);
  }
  const auto* proto = std::get_if<uwb::sim::DtdoaProtocol>(&s.protocol);
  if (!proto)
    throw uwb::io::InputError(a.scenario, 0, "protocol", "the demo needs a dtdoa scenario").with_kind("inconsistent");
  std::string master = proto->master;
  for (const auto& d : s.devices)
    if (master.empty() && d.role == uwb::sim::Role::kMaster) master = d.id;
  const uwb::Site site = uwb::sim::site_of(s, uwb::sim::MountedAnchors::kReject);
  std::vector<std::string> tag_ids;
  for (const auto& d : s.devices)
    if (d.role == uwb::sim::Role::kTag) tag_ids.push_back(d.id);
  if (tag_ids.empty()) throw uwb::io::InputError(a.scenario, 0, "tags", "the demo needs at least one tag").with_kind("inconsistent");

  uwb::sync::DtdoaOptions opts;
  opts.master = master;
  opts.emit_tdoa = false;  // the demo stores positions; `uwbkit dtdoa` writes the differences
  if (a.sigma_m) opts.sigma_m = *a.sigma_m;
  opts.track.enabled = a.track;
  if (a.track_q) opts.track.q_m2ps3 = *a.track_q;
  if (a.height_m) {
    opts.solver.dim = 2;
    opts.solver.known_height_m = a.height_m;
  }
  uwb::sync::validate(opts, site);
  uwb::sync::DtdoaEngine engine(site, opts);

  const std::uint64_t seed = a.seed.value_or(s.seed);
  if (!a.quiet)
    std::printf("uwbkit demo: %s (seed %llu): %zu anchors, %zu tags, %.3g s of DTDoA; %s solve, "
                "sigma %.3g m per frame's arrival until the clock fits measure it%s\n",
                s.name.c_str(), static_cast<unsigned long long>(seed), site.anchors.size(), tag_ids.size(),
                s.duration_s, a.height_m ? "2-D (known height)" : "3-D", opts.sigma_m,
                a.track ? "; positions from the constant-velocity tracking filter" : "");

  // ---- simulate, and run every tag's pipeline on the fly (nothing but positions is kept)
  std::map<std::string, TagTrack> tracks;
  for (const auto& id : tag_ids) tracks[id];
  std::vector<uwb::Record> out;
  std::size_t rx_records = 0;
  auto take = [&](std::vector<uwb::Record>& produced) {
    for (auto& r : produced)
      if (auto* p = std::get_if<uwb::PositionRecord>(&r)) {
        auto it = tracks.find(p->id);
        if (it != tracks.end()) it->second.fixes.push_back(std::move(*p));
      }
    produced.clear();
  };
  TagSink sink(s, [&](const uwb::Record& r) {
    if (std::holds_alternative<uwb::RxRecord>(r)) {
      ++rx_records;
      engine.push(r, out);
      if (!out.empty()) take(out);
    } else if (const auto* t = std::get_if<uwb::TruthRecord>(&r)) {
      auto it = tracks.find(t->id);
      if (it != tracks.end()) it->second.truth.push_back(*t);
    }
  });
  Progress progress("demo: simulate + DTDoA", static_cast<std::size_t>(s.duration_s * 1000));
  const uwb::sim::SimStats st = simulate_scenario(s, sink, a.seed, a.quiet ? nullptr : &progress, a.scenario);
  engine.flush(out);
  take(out);
  progress.finish();
  const double t_pipeline = std::chrono::duration<double>(Clock::now() - t_start).count();

  // ---- score
  const double cycle_s = uwb::sim::dtdoa_cycle_s(s);
  const auto cycles = static_cast<std::int64_t>(std::floor(s.duration_s / cycle_s));
  const auto per_tag = engine.per_tag();
  uwb::solve::TagScoreOptions so;
  so.error.edge = uwb::solve::TruthEdge::kDrop;
  so.slots = cycles;
  so.duration_s = s.duration_s;
  so.nees_3d = !a.height_m;
  std::vector<uwb::solve::TagScore> scores;
  std::vector<uwb::io::TagSummary> summaries;
  std::vector<uwb::io::Anomaly> anomalies;
  for (auto& [id, tr] : tracks) {
    std::sort(tr.truth.begin(), tr.truth.end(), [](const auto& x, const auto& y) { return x.t < y.t; });
    scores.push_back(uwb::solve::score_tag(tr.truth, tr.fixes, so));
    const uwb::solve::TagScore& sc = scores.back();
    uwb::io::TagSummary g;
    g.id = id;
    g.fixes = static_cast<std::int64_t>(sc.fixes);
    g.cycles = cycles;
    g.availability = sc.availability;
    g.update_rate_hz = sc.update_rate_hz;
    g.rmse_2d_m = sc.err.stats_2d.rmse;
    g.rmse_3d_m = sc.err.stats_3d.rmse;
    g.p95_2d_m = sc.err.stats_2d.p95;
    g.p95_3d_m = sc.err.stats_3d.p95;
    summaries.push_back(g);
    if (auto c = per_tag.find(id); c != per_tag.end())
      for (const auto& [kind, n] : anomaly_counts(c->second))
        if (n) anomalies.push_back({id, kind, static_cast<std::int64_t>(n)});
  }
  const uwb::solve::RunScore run = uwb::solve::score_run(scores, so);
  const uwb::solve::ErrorStats &o2 = run.stats_2d, &o3 = run.stats_3d;
  const uwb::solve::NeesStats &q2 = run.nees_2d_ok, &q3 = run.nees_3d_ok, &q2_all = run.nees_2d_all;
  const std::size_t n_fixes = run.fixes, n_unscored = run.unscored;
  const uwb::sync::DtdoaCounters tot = engine.totals();
  const double avail = run.availability;

  // ---- write
  fs::create_directories(a.out);
  const fs::path dir(a.out);
  {
    uwb::io::TrackStore store(dir / "demo.sqlite", uwb::io::TrackStore::Mode::kCreate);
    for (const auto& [id, tr] : tracks) {
      store.write_positions(tr.fixes);
      store.write_truth(tr.truth);
    }
    store.write_tag_summaries(summaries);
    store.write_anomalies(anomalies);
    store.set_summary("scenario", s.name);
    store.set_summary("scenario_file", a.scenario);
    store.set_summary("seed", static_cast<double>(seed));
    store.set_summary("duration_s", s.duration_s);
    store.set_summary("tags", static_cast<double>(tag_ids.size()));
    store.set_summary("cycle_s", cycle_s);
    store.set_summary("solve", a.height_m ? "2-D, known height" : "3-D");
    store.set_summary("sigma_m", opts.sigma_m);
    store.set_summary("tracking", a.track ? "constant velocity" : "off");
    store.set_summary("fixes", static_cast<double>(n_fixes));
    store.set_summary("availability", avail);
    store.set_summary("update_rate_hz", run.update_rate_hz);
    store.set_summary("rmse_2d_m", o2.rmse);
    store.set_summary("rmse_3d_m", o3.rmse);
    store.set_summary("p95_2d_m", o2.p95);
    store.set_summary("p95_3d_m", o3.p95);
    store.set_summary("nees_2d_mean", q2.mean);
    store.set_summary("nees_2d_outside_997", q2.outside);
    store.set_summary("inconsistent_fixes", static_cast<double>(q2_all.n - q2.n));
    store.set_summary("nees_2d_mean_with_inconsistent", q2_all.mean);
    if (!a.height_m) {
      store.set_summary("nees_3d_mean", q3.mean);
      store.set_summary("nees_3d_outside_997", q3.outside);
    }
    for (const auto& [kind, n] : anomaly_counts(tot)) store.set_summary(std::string("anomalies.") + kind, static_cast<double>(n));
  }
  {
    RecordSink pos((dir / "positions.csv").string(), "position");
    for (const auto& [id, tr] : tracks)
      for (const auto& f : tr.fixes) pos.write(f);
    pos.close();
    RecordSink tru((dir / "truth.csv").string(), "truth");
    for (const auto& [id, tr] : tracks)
      for (const auto& r : tr.truth) tru.write(r);
    tru.close();
  }
  char title[256];
  std::snprintf(title, sizeof title, "uwbkit demo: %s, %zu tags, %.3g s, DTDoA - 2-D RMSE %.3f m, p95 %.3f m",
                s.name.c_str(), tag_ids.size(), s.duration_s, o2.rmse, o2.p95);
  plot_demo(dir / "demo.png", s, site, tracks, run.err_2d_m, run.err_3d_m, title);
  const double t_total = std::chrono::duration<double>(Clock::now() - t_start).count();

  // ---- report
  if (!a.quiet) {
    std::printf("\n%-6s %6s %6s %8s %9s %9s %9s %9s %6s\n", "tag", "fixes", "avail", "rate Hz", "rmse2d m",
                "rmse3d m", "p95 2d m", "p95 3d m", "anom");
    for (const auto& g : summaries) {
      const auto c = per_tag.find(g.id);
      std::printf("%-6s %6lld %5.1f%% %8.2f %9.3f %9.3f %9.3f %9.3f %6llu\n", g.id.c_str(),
                  static_cast<long long>(g.fixes), 100 * g.availability, g.update_rate_hz, g.rmse_2d_m,
                  g.rmse_3d_m, g.p95_2d_m, g.p95_3d_m,
                  static_cast<unsigned long long>(c == per_tag.end() ? 0 : anomaly_total(c->second)));
    }
    std::printf("\n");
  }
  std::printf("demo: %zu tags, %.3g s, cycle %.1f ms: %zu fixes (%zu not scored: outside the truth span), "
              "availability %.1f %%, update rate %.2f Hz per tag\n",
              tag_ids.size(), s.duration_s, cycle_s * 1e3, n_fixes, n_unscored, 100 * avail,
              run.update_rate_hz);
  std::printf("demo: overall RMSE 2-D %.3f m, 3-D %.3f m; 95th percentile 2-D %.3f m, 3-D %.3f m; "
              "max 2-D %.3f m, 3-D %.3f m\n",
              o2.rmse, o3.rmse, o2.p95, o3.p95, o2.max, o3.max);
  // The covariances against the truth (docs/validation.md): a calibrated covariance gives a
  // mean NEES of its dimension and 0.3 % of fixes outside their own 99.7 % ellipse.
  std::printf("demo: covariance of the %zu ok fixes: 2-D NEES mean %.2f (calibrated: 2), %.2f %% outside their "
              "99.7 %% ellipse (calibrated: 0.3 %%)", q2.n, q2.mean, 100 * q2.outside);
  if (!a.height_m)
    std::printf("; 3-D NEES mean %.2f (3), %.2f %% outside the 99.7 %% ellipsoid", q3.mean, 100 * q3.outside);
  std::printf("\ndemo: %zu fixes flagged inconsistent (%.2f %%); with them, 2-D NEES mean %.2f, %.2f %% outside\n",
              q2_all.n - q2.n, q2_all.n ? 100.0 * static_cast<double>(q2_all.n - q2.n) / static_cast<double>(q2_all.n) : 0.0,
              q2_all.mean, 100 * q2_all.outside);
  std::printf("demo: anomalies detected:");
  for (const auto& [kind, n] : anomaly_counts(tot)) std::printf(" %s %llu", kind, static_cast<unsigned long long>(n));
  std::printf(" (of %llu frames, %llu cycles)\n", static_cast<unsigned long long>(tot.frames),
              static_cast<unsigned long long>(tot.cycles));
  std::printf("demo: radio: %llu frames, %llu receptions, lost %llu (collision %llu, channel %llu); "
              "%zu rx records at tags\n",
              static_cast<unsigned long long>(st.frames), static_cast<unsigned long long>(st.receptions),
              static_cast<unsigned long long>(st.lost_channel + st.lost_range + st.lost_collision + st.lost_half_duplex),
              static_cast<unsigned long long>(st.lost_collision), static_cast<unsigned long long>(st.lost_channel),
              rx_records);
  std::printf("demo: wrote %s, %s, %s, %s in %.1f s (simulation + pipelines %.1f s)\n",
              (dir / "demo.sqlite").string().c_str(), (dir / "positions.csv").string().c_str(),
              (dir / "truth.csv").string().c_str(), (dir / "demo.png").string().c_str(), t_total, t_pipeline);
  return n_fixes > 0 ? kExitOk : kExitFailure;
}

const Command kDemo{
    "demo", "The main job: DTDoA lab with walking people, every tag's pipeline, scores, SQLite + CSV + figure",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<DemoArgs>();
      sub.add_option("--scenario", a->scenario, "DTDoA scenario (YAML, docs/scenarios.md)")
          ->check(CLI::ExistingFile)->capture_default_str();
      sub.add_option("--tags", a->tags, "Number of tags (overrides the count of the scenario's tag group)")
          ->check(CLI::Range(std::int64_t{1}, std::int64_t{100000}));
      sub.add_option("--duration", a->duration_s, "Simulated seconds (overrides duration_s)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--seed", a->seed, "Seed (overrides the scenario's)");
      sub.add_option("--sigma", a->sigma_m, "Sigma of one frame's arrival given to the pipeline [m], until its clock fits measure it (default: DtdoaOptions::sigma_m)")
          ->check(CLI::PositiveNumber);
      sub.add_flag("--track", a->track, "Positions from the constant-velocity tracking filter over each tag's fixes (docs/dtdoa.md)");
      sub.add_option("--track-q", a->track_q, "Tracking filter acceleration density [m^2/s^3] (default 1)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--height", a->height_m, "Known tag height [m]: solve x, y with z fixed (default: 3-D)");
      sub.add_option("-o,--out", a->out, "Output folder (created): demo.sqlite, positions.csv, truth.csv, demo.png")
          ->capture_default_str();
      sub.add_flag("-q,--quiet", a->quiet, "No progress line and no per-tag table, only the summary lines");
      sub.callback([a, &exit_code] { exit_code = run_demo(*a); });
    }};

}  // namespace
}  // namespace uwbkit
