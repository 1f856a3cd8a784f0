// `uwbkit way SCENARIO.yaml -o DIR`: WAY, thesis 2.2 (docs/way.md). The simulator runs the
// scenario's all-pairs DS-TWR schedule (`protocol: {type: way}`, eq. (2.15)); its `range`
// records go through uwb::relative::WayRangeProcessor (include/uwb/relative/way_ranges.hpp):
// epochs of whole schedule rounds (--window), each pair's ranges in an epoch averaged, and every
// epoch's distance matrix through uwb::relative::Way: every node's position in the frame of the
// moving node 0 (the first of `protocol.nodes`), and node 0's path. Node 0's turn sign, which
// removes the flip (Corollary 2), is taken from the truth of its trajectory, as a user's
// gyroscope or compass indicator would give it: only when it turned by at least --turn-min.
// The maps are scored against the truth by uwb::relative::score_way (way_score.hpp), for
// evaluation only; the pipeline never sees it. This file parses, prints and plots. Writes:
//   DIR/way.csv         one row per epoch and node: estimate, truth in node 0's frame, error
//   DIR/path.csv        node 0's path (the last epoch's, in the final frame) beside its truth
//   DIR/records.jsonl   everything the simulated radios emitted (range, twr, truth)
//   DIR/summary.json    per-node errors, epochs ok / degenerate, the flip, the update rate
//                       measured against eq. (2.15)
//   DIR/way.png         the map and path, and the error per epoch (gnuplot)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "uwb/io/record_dir.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/io/scenario_override.hpp"
#include "uwb/core/stats.hpp"
#include "uwb/relative/way_ranges.hpp"
#include "uwb/relative/way_score.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwbkit {
namespace {

namespace fs = std::filesystem;
namespace rel = uwb::relative;
using uwb::Vec2;

struct WayArgs {
  std::string scenario;
  std::string out;
  double window_s = 1.0;
  double turn_min_deg = 20;
  std::optional<double> duration_s;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

const char* turn_name(rel::Turn t) {
  return t == rel::Turn::kCounterClockwise ? "left" : t == rel::Turn::kClockwise ? "right" : "";
}

nlohmann::json error_json(const rel::WayNodeError& e) {
  return {{"epochs", e.epochs}, {"rms_m", e.rms_m}, {"mean_m", e.mean_m}, {"max_m", e.max_m}};
}

void plot(const fs::path& png, const fs::path& way_csv, const fs::path& path_csv,
          const std::string& title) {
  const fs::path script = png.string() + ".gp";
  std::ofstream gp(script);
  gp << "set terminal pngcairo size 1400,620 enhanced font ',10'\nset output '" << png.string()
     << "'\nset datafile separator ','\nset multiplot layout 1,2 title '" << title << "'\n"
     << "w = '" << way_csv.string() << "'\np = '" << path_csv.string() << "'\n"
     << "ok(c) = strcol(3) eq 'ok' && column(7) == 1 ? column(c) : NaN\n"
     << "st(c) = strcol(3) eq 'ok' && column(7) == 1 && column(6) > 0 ? column(c) : NaN\n"
     << "set title \"map in node 0's frame (x: its first step, y: to its left)\"\n"
     << "set size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset grid\n"
     << "set key outside bottom center horizontal\n"
     << "plot w skip 1 u (st(8)):(st(9)) w p pt 7 ps 0.3 lc rgb '#ff9896' t 'static nodes, "
        "every ok epoch', \\\n"
     << "  w skip 1 u (st(10)):(st(11)) w p pt 6 ps 2.5 lw 2 lc rgb '#1f77b4' t 'static "
        "nodes, truth', \\\n"
     << "  p skip 1 u 4:5 w l lw 2 lc rgb '#1f77b4' t 'node 0 truth', \\\n"
     << "  p skip 1 u 2:3 w lp pt 7 ps 0.5 lw 1 lc rgb '#d62728' t 'node 0 estimate'\n"
     << "set title 'error per epoch (after the evaluation fit)'\nset size noratio\n"
     << "set xlabel 't [s]'\nset ylabel 'error [m]'\nset key top right\nset yrange [0:*]\n"
     << "plot w skip 1 u 2:(column(6) == 0 ? ok(12) : NaN) w lp pt 7 ps 0.5 lc rgb '#d62728' "
        "t 'node 0', \\\n"
     << "  w skip 1 u 2:(column(6) > 0 ? ok(12) : NaN) w p pt 1 ps 0.6 lc rgb '#1f77b4' "
        "t 'static nodes'\n"
     << "unset multiplot\n";
  gp.close();
  run_gnuplot(script.string(), png.string());
  fs::remove(script);
}

int run_way(const WayArgs& a) {
  if (!(a.window_s >= 0) || !std::isfinite(a.window_s))
    throw std::invalid_argument("--window: must be >= 0");
  if (!(a.turn_min_deg >= 0 && a.turn_min_deg < 180))
    throw std::invalid_argument("--turn-min: must be in [0, 180)");
  const std::string text = read_text(a.scenario);
  uwb::sim::Scenario s = uwb::io::parse_scenario(text, a.scenario, a.seed);
  if (a.duration_s) {
    const std::string changed =
        uwb::io::apply_overrides(text, a.scenario, {.duration_s = a.duration_s, .group_count = {}});
    s = uwb::io::parse_scenario(changed, a.scenario, a.seed);
  }
  const auto* twr = std::get_if<uwb::sim::TwrProtocol>(&s.protocol);
  if (twr == nullptr || !twr->all_pairs)
    throw uwb::io::InputError(a.scenario, 0, "protocol.type",
                              "uwbkit way needs `type: way` (the all-pairs TWR schedule of eq. "
                              "(2.15))")
        .with_kind("inconsistent");
  if (!twr->emit_range)
    throw uwb::io::InputError(a.scenario, 0, "protocol.emit_range", "must be true for uwbkit way")
        .with_kind("inconsistent");
  std::vector<std::string> ids = twr->nodes;
  if (ids.empty())
    for (const auto& d : s.devices) ids.push_back(d.id);
  const int n = static_cast<int>(ids.size());
  if (n < 4)
    throw uwb::io::InputError(a.scenario, 0, "protocol.nodes", "WAY needs at least 4 nodes")
        .with_kind("inconsistent");

  rel::WayRangeOptions ro;
  ro.slot_s = twr->slot_s;
  ro.rounds_per_epoch = rel::way_rounds_per_epoch(a.window_s, n, ro.slot_s);
  std::vector<int> device(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    device[static_cast<std::size_t>(i)] = s.find_device(ids[static_cast<std::size_t>(i)]);
  const auto position = [&](int node, double t) {
    return s.devices[static_cast<std::size_t>(device[static_cast<std::size_t>(node)])]
        .trajectory->position(t);
  };
  std::vector<std::string> moving_others;
  for (int i = 1; i < n; ++i)
    if (!s.devices[static_cast<std::size_t>(device[static_cast<std::size_t>(i)])]
             .trajectory->is_static())
      moving_others.push_back(ids[static_cast<std::size_t>(i)]);
  if (!moving_others.empty())
    std::fprintf(stderr, "way: warning: %s moves, but WAY assumes only node 0 (%s) does\n",
                 moving_others.front().c_str(), ids[0].c_str());

  // Node 0's turn indicator (Corollary 2's minimal information) from the truth of its path: the
  // mean of its true positions at the times of its ranges in epochs e-2, e-1, e.
  const double turn_min_rad = a.turn_min_deg * std::numbers::pi / 180;
  rel::WayTruthTrack truth0;
  const auto turn_source = [&](int e) {
    if (e < 2) return rel::Turn::kUnknown;
    const auto p0 = truth0.at(e - 2), p1 = truth0.at(e - 1), p2 = truth0.at(e);
    if (!p0 || !p1 || !p2) return rel::Turn::kUnknown;
    return rel::turn_indicator(*p0, *p1, *p2, turn_min_rad);
  };
  rel::WayRangeProcessor way(ids, ro, {}, turn_source);
  const rel::WayRangeCollector& c = way.collector();
  std::vector<rel::WayRangeResult> results;
  std::vector<double> range_error_m;  // range - true distance (report only)
  const auto keep = [&](std::vector<rel::WayRangeResult> r) {
    for (auto& x : r) results.push_back(std::move(x));
  };

  fs::create_directories(a.out);
  const fs::path dir(a.out);
  uwb::io::RecordDirWriter writer(dir, false, uwb::sim::payload_keys(s));
  uwb::sim::RecordSink sink(s, [&](const uwb::Record& r) {
    writer.write(r);
    const auto* rr = std::get_if<uwb::RangeRecord>(&r);
    if (rr == nullptr) return;
    bool accepted = false;
    keep(way.push(*rr, &accepted));
    if (!accepted) return;
    const int i = c.node_of(rr->tag), j = c.node_of(rr->anchor);
    range_error_m.push_back(rr->range_m - (position(i, rr->t) - position(j, rr->t)).norm());
    if (i == 0 || j == 0) truth0.add(c.epoch_of(rr->t), position(0, rr->t).head<2>());
  });
  Progress progress("way", static_cast<std::size_t>(s.duration_s * 1000));
  const uwb::sim::SimStats st = simulate_scenario(s, sink, a.seed, a.quiet ? nullptr : &progress, a.scenario);
  writer.close();
  keep(way.finish());
  if (!a.quiet) progress.finish();

  const int all_pairs = n * (n - 1) / 2;
  const rel::WayRounds rounds = c.rounds();
  const double f_eq = rel::way_update_rate_hz(n, c.options().slot_s);
  const int n_epochs = static_cast<int>(results.size());
  std::vector<rel::WayEpoch> outs;
  for (const auto& r : results) outs.push_back(r.out);
  std::vector<Vec2> truth_static(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    truth_static[static_cast<std::size_t>(i)] = position(i, s.duration_s / 2).head<2>();
  const rel::WayScore sc = rel::score_way(outs, truth0.means(n_epochs), truth_static);
  const int n_ok = sc.epochs.ok;

  const fs::path way_csv = dir / "way.csv";
  {
    std::ofstream f(way_csv);
    f << "epoch,t_s,status,heading_fixed,flip_resolved,node,located,x_m,y_m,truth_x_m,"
         "truth_y_m,error_m,id,turn\n";
    char buf[320];
    for (int e = 0; e < n_epochs; ++e) {
      const rel::WayRangeResult& r = results[static_cast<std::size_t>(e)];
      const rel::WayEpoch& o = r.out;
      for (int i = 0; i < n; ++i) {
        const bool loc = o.located.size() == static_cast<std::size_t>(n) &&
                         o.located[static_cast<std::size_t>(i)];
        const Vec2 tr = sc.truth_frame[static_cast<std::size_t>(e)].col(i);
        const Vec2 p = o.p_node0.cols() == n ? Vec2(o.p_node0.col(i)) : Vec2::Zero();
        std::snprintf(buf, sizeof buf, "%d,%.4f,%s,%d,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%s\n",
                      e, r.epoch.t_mid_s(), std::string(uwb::to_string(o.status)).c_str(),
                      o.heading_fixed ? 1 : 0, o.flip_resolved ? 1 : 0, i, loc ? 1 : 0, p.x(),
                      p.y(), tr.x(), tr.y(),
                      sc.error_m[static_cast<std::size_t>(e)][static_cast<std::size_t>(i)],
                      ids[static_cast<std::size_t>(i)].c_str(),
                      i == 0 ? turn_name(r.epoch.input.turn) : "");
        f << buf;
      }
    }
    if (!f) throw uwb::io::InputError(way_csv.string(), 0, "", "cannot write").with_kind("io");
  }
  // Node 0's path as the last epoch gives it (re-expressed in the final frame).
  const fs::path path_csv = dir / "path.csv";
  {
    std::ofstream f(path_csv);
    f << "epoch,x_m,y_m,truth_x_m,truth_y_m,error_m\n";
    char buf[200];
    for (std::size_t k = 0; k < sc.path.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%d,%.4f,%.4f,%.4f,%.4f,%.4f\n", sc.path_epoch[k],
                    sc.path[k].x(), sc.path[k].y(), sc.path_truth[k].x(), sc.path_truth[k].y(),
                    sc.path_error_m[k]);
      f << buf;
    }
    if (!f) throw uwb::io::InputError(path_csv.string(), 0, "", "cannot write").with_kind("io");
  }

  const double rb = uwb::mean(range_error_m), rs = uwb::sd(range_error_m);
  const std::uint64_t seed = a.seed.value_or(s.seed);
  nlohmann::json nodes = nlohmann::json::object();
  for (int i = 0; i < n; ++i) {
    const rel::WayNodeError& ne = sc.node[static_cast<std::size_t>(i)];
    nlohmann::json j = error_json(ne);
    j["node"] = i;
    j["frame_as_defined_rms_m"] = ne.frame_as_defined_rms_m;
    nodes[ids[static_cast<std::size_t>(i)]] = j;
  }
  const nlohmann::json j = {
      {"scenario", s.name},
      {"seed", seed},
      {"duration_s", s.duration_s},
      {"nodes", ids},
      {"node0", ids[0]},
      {"slot_s", c.options().slot_s},
      {"update_rate",
       {{"eq_2_15_hz", f_eq},
        {"measured_hz", rounds.measured_hz},
        {"rounds_complete", rounds.complete},
        {"rounds", rounds.rounds},
        {"slots_per_round", c.slots_per_round()},
        {"unique_pairs", all_pairs}}},
      {"epoch",
       {{"rounds_per_epoch", c.options().rounds_per_epoch},
        {"window_s", c.epoch_s()},
        {"way_rate_hz", 1 / c.epoch_s()}}},
      {"epochs",
       {{"total", n_epochs},
        {"ok", n_ok},
        {"ambiguous_flip", sc.epochs.ambiguous_flip},
        {"degenerate", sc.epochs.degenerate},
        {"not_rigid", sc.epochs.not_rigid},
        {"too_few", sc.epochs.too_few},
        {"other", sc.epochs.other}}},
      {"frame",
       {{"origin_epoch", sc.origin_epoch}, {"heading_fixed_epoch", sc.heading_epoch}}},
      {"flip",
       {{"resolved", sc.flip_epoch >= 0},
        {"resolved_epoch", sc.flip_epoch},
        {"applied", !outs.empty() && outs.back().flip_applied},
        {"correct", sc.flip_correct}}},
      {"turn_source", "truth of node 0's trajectory (a gyroscope / compass indicator)"},
      {"turn_min_deg", a.turn_min_deg},
      {"evaluation_fit_rms_m", sc.fit_rms_m},
      {"error", nodes},
      {"path_error", error_json(sc.path_error)},
      {"range_error", {{"mean_m", rb}, {"sigma_m", rs}, {"n", range_error_m.size()}}},
      {"twr_exchanges", st.twr_exchanges},
      {"twr_failed", st.twr_failed}};
  std::ofstream(dir / "summary.json") << j.dump(2) << "\n";

  char title[256];
  std::snprintf(title, sizeof title,
                "uwbkit way %s (seed %llu): %d/%d epochs ok, static nodes RMS %.3f m, node 0 RMS "
                "%.3f m",
                s.name.c_str(), static_cast<unsigned long long>(seed), n_ok, n_epochs,
                sc.static_rms_m, sc.node[0].rms_m);
  plot(dir / "way.png", way_csv, path_csv, title);

  std::printf("way %s (seed %llu, %.3g s): %d nodes, node 0 = %s; %zu ranges (bias %+.3f m, "
              "sigma %.3f m vs truth)\n",
              s.name.c_str(), static_cast<unsigned long long>(seed), s.duration_s, n,
              ids[0].c_str(), range_error_m.size(), rb, rs);
  std::printf("  update rate: %.3f Hz measured over %zu complete rounds; eq. (2.15) 1/(Delta "
              "(n-1)^2) = %.3f Hz (Delta = %g ms)\n",
              rounds.measured_hz, static_cast<std::size_t>(rounds.complete), f_eq,
              1000 * c.options().slot_s);
  std::printf("  epochs of %d round%s (%.3g s): %d, ok %d, ambiguous-flip %d, "
              "degenerate-geometry %d, not-rigid %d, too-few-measurements %d; heading "
              "fixed at epoch %d, flip resolved at epoch %d (%s)\n",
              c.options().rounds_per_epoch, c.options().rounds_per_epoch == 1 ? "" : "s",
              c.epoch_s(), n_epochs, n_ok, sc.epochs.ambiguous_flip, sc.epochs.degenerate,
              sc.epochs.not_rigid, sc.epochs.too_few,
              sc.heading_epoch, sc.flip_epoch,
              sc.flip_epoch < 0 ? "never" : sc.flip_correct ? "correct" : "WRONG: mirror map");
  std::printf("  error after the evaluation fit (RMS over ok epochs):");
  for (int i = 0; i < n; ++i)
    std::printf(" %s %.3f", ids[static_cast<std::size_t>(i)].c_str(),
                sc.node[static_cast<std::size_t>(i)].rms_m);
  std::printf(" m\n  wrote %s, %s, %s, %s, %s\n", way_csv.string().c_str(),
              path_csv.string().c_str(), (dir / "records.jsonl").string().c_str(),
              (dir / "summary.json").string().c_str(), (dir / "way.png").string().c_str());
  if (n_ok == 0) {
    std::fprintf(stderr, "way: no epoch was ok (flip never resolved: node 0 never turned by "
                         "--turn-min, or the nodes are collinear)\n");
    return kExitFailure;
  }
  return kExitOk;
}

const Command kWay{
    "way",
    "WAY relative map (thesis 2.2): simulated all-pairs DS-TWR -> MDS -> Procrustes -> flip",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<WayArgs>();
      sub.add_option("scenario", a->scenario, "Scenario with `protocol: {type: way}` (YAML, e.g. "
                                              "scenarios/way-2.2.yaml)")
          ->required()
          ->check(CLI::ExistingFile);
      sub.add_option("-o,--out", a->out, "Output folder (created)")->required();
      sub.add_option("--window", a->window_s,
                     "Epoch length [s], rounded to whole all-pairs rounds (0: one round)")
          ->capture_default_str();
      sub.add_option("--turn-min", a->turn_min_deg,
                     "Node 0's turn indicator reports a turn of at least this [deg]")
          ->capture_default_str();
      sub.add_option("--duration", a->duration_s, "Simulated seconds (overrides duration_s)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--seed", a->seed, "Seed (overrides the scenario's)");
      sub.add_flag("-q,--quiet", a->quiet, "No progress line");
      sub.callback([a, &exit_code] { exit_code = run_way(*a); });
    }};

}  // namespace
}  // namespace uwbkit
