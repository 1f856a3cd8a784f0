// `uwbkit way SCENARIO.yaml -o DIR`: WAY, thesis 2.2 (docs/way.md). The simulator runs the
// scenario's all-pairs DS-TWR schedule (`protocol: {type: way}`, eq. (2.15)); its `range`
// records are grouped into epochs of whole schedule rounds (--window), each pair's ranges in an
// epoch averaged (both directions), and every epoch's distance matrix goes through
// uwb::relative::Way (include/uwb/relative/way.hpp): every node's position in the frame of the
// moving node 0 (the first of `protocol.nodes`), and node 0's path. Node 0's turn sign, which
// removes the flip (Corollary 2), is taken from the truth of its trajectory, as a user's
// gyroscope or compass indicator would give it: only when it turned by at least --turn-min.
// The truth is brought into node 0's frame for evaluation only (a rigid fit of the static
// nodes' truth onto their estimate); the pipeline never sees it. Writes:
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
#include "uwb/relative/procrustes.hpp"
#include "uwb/relative/way.hpp"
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

// One epoch's accumulated measurements and truth.
struct EpochData {
  uwb::MatX sum, count;          // per ordered pair (initiator, responder)
  Vec2 node0_sum = Vec2::Zero(); // node 0's true position at the times of its ranges
  int node0_n = 0;
  double t_first = 0, t_last = 0;
  int ranges = 0;
};

// One schedule round: which unordered pairs it ranged, when it ended.
struct Round {
  std::vector<char> pair_seen;
  int pairs = 0;
  double t_last = 0;
};

struct Collector {
  int n = 0;
  double slot_s = 0;
  int slots_per_round = 0, rounds_per_epoch = 1;
  std::vector<int> node_of_device;  // device index -> node index or -1
  const uwb::sim::Scenario* s = nullptr;
  int node0_device = 0;
  std::vector<EpochData> epochs;
  std::vector<Round> rounds;
  std::vector<double> range_error_m;  // range - true distance (report only)

  void add(const uwb::RangeRecord& r) {
    const int a = s->find_device(r.tag), b = s->find_device(r.anchor);
    if (a < 0 || b < 0) return;
    const int i = node_of_device[static_cast<std::size_t>(a)];
    const int j = node_of_device[static_cast<std::size_t>(b)];
    if (i < 0 || j < 0 || i == j || !std::isfinite(r.range_m)) return;
    const auto slot = static_cast<std::int64_t>(std::floor(r.t / slot_s));
    const auto round = static_cast<std::size_t>(slot / slots_per_round);
    const std::size_t e = round / static_cast<std::size_t>(rounds_per_epoch);
    if (rounds.size() <= round) rounds.resize(round + 1, Round{std::vector<char>(n * n, 0), 0, 0});
    Round& rd = rounds[round];
    const int lo = std::min(i, j), hi = std::max(i, j);
    if (!rd.pair_seen[static_cast<std::size_t>(lo * n + hi)]) {
      rd.pair_seen[static_cast<std::size_t>(lo * n + hi)] = 1;
      ++rd.pairs;
    }
    rd.t_last = std::max(rd.t_last, r.t);
    while (epochs.size() <= e) {
      EpochData d;
      d.sum = uwb::MatX::Zero(n, n);
      d.count = uwb::MatX::Zero(n, n);
      epochs.push_back(d);
    }
    EpochData& d = epochs[e];
    d.sum(i, j) += r.range_m;
    d.count(i, j) += 1;
    if (d.ranges == 0) d.t_first = r.t;
    d.t_last = r.t;
    ++d.ranges;
    const uwb::Vec3 pa = s->devices[static_cast<std::size_t>(a)].trajectory->position(r.t);
    const uwb::Vec3 pb = s->devices[static_cast<std::size_t>(b)].trajectory->position(r.t);
    range_error_m.push_back(r.range_m - (pa - pb).norm());
    if (i == 0 || j == 0) {
      d.node0_sum += s->devices[static_cast<std::size_t>(node0_device)]
                         .trajectory->position(r.t)
                         .head<2>();
      ++d.node0_n;
    }
  }
};

rel::Turn turn_of(double beta_rad, double min_rad) {
  if (!(std::abs(beta_rad) >= min_rad)) return rel::Turn::kUnknown;
  return beta_rad > 0 ? rel::Turn::kCounterClockwise : rel::Turn::kClockwise;
}

const char* turn_name(rel::Turn t) {
  return t == rel::Turn::kCounterClockwise ? "left" : t == rel::Turn::kClockwise ? "right" : "";
}

struct NodeError {
  double sum2 = 0, sum = 0, max = 0;
  int n = 0;
  void add(double e) {
    sum2 += e * e;
    sum += e;
    max = std::max(max, e);
    ++n;
  }
  nlohmann::json json() const {
    return {{"epochs", n},
            {"rms_m", n ? std::sqrt(sum2 / n) : 0.0},
            {"mean_m", n ? sum / n : 0.0},
            {"max_m", max}};
  }
};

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

  Collector c;
  c.n = n;
  c.s = &s;
  c.slot_s = twr->slot_s;
  c.slots_per_round = (n - 1) * (n - 1);  // the simulator's schedule (eq. (2.15))
  const double round_s = c.slot_s * c.slots_per_round;
  c.rounds_per_epoch = std::max(1, static_cast<int>(std::lround(a.window_s / round_s)));
  c.node_of_device.assign(s.devices.size(), -1);
  std::vector<int> device(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    device[static_cast<std::size_t>(i)] = s.find_device(ids[static_cast<std::size_t>(i)]);
    c.node_of_device[static_cast<std::size_t>(device[static_cast<std::size_t>(i)])] = i;
  }
  c.node0_device = device[0];
  std::vector<std::string> moving_others;
  for (int i = 1; i < n; ++i)
    if (!s.devices[static_cast<std::size_t>(device[static_cast<std::size_t>(i)])]
             .trajectory->is_static())
      moving_others.push_back(ids[static_cast<std::size_t>(i)]);
  if (!moving_others.empty())
    std::fprintf(stderr, "way: warning: %s moves, but WAY assumes only node 0 (%s) does\n",
                 moving_others.front().c_str(), ids[0].c_str());

  fs::create_directories(a.out);
  const fs::path dir(a.out);
  uwb::io::RecordDirWriter writer(dir, false, uwb::sim::payload_keys(s));
  uwb::sim::RecordSink sink(s, [&](const uwb::Record& r) {
    writer.write(r);
    if (const auto* rr = std::get_if<uwb::RangeRecord>(&r)) c.add(*rr);
  });
  Progress progress("way", static_cast<std::size_t>(s.duration_s * 1000));
  const uwb::sim::SimStats st = simulate_scenario(s, sink, a.seed, a.quiet ? nullptr : &progress, a.scenario);
  writer.close();
  if (!a.quiet) progress.finish();

  // The update rate: complete all-pairs rounds per second, against eq. (2.15).
  const int all_pairs = n * (n - 1) / 2;
  std::vector<double> complete_t;
  for (const Round& r : c.rounds)
    if (r.pairs == all_pairs) complete_t.push_back(r.t_last);
  const double f_eq = 1 / (c.slot_s * (n - 1) * (n - 1));
  const double f_meas =
      complete_t.size() >= 2 ? static_cast<double>(complete_t.size() - 1) /
                                   (complete_t.back() - complete_t.front())
                             : 0.0;

  // Per epoch: the averaged matrix, the truth, node 0's turn from its true path.
  const int n_epochs = static_cast<int>(c.epochs.size());
  std::vector<Vec2> truth0(static_cast<std::size_t>(n_epochs), Vec2::Zero());
  std::vector<bool> has_truth0(static_cast<std::size_t>(n_epochs), false);
  for (int e = 0; e < n_epochs; ++e) {
    const EpochData& d = c.epochs[static_cast<std::size_t>(e)];
    if (d.node0_n > 0) {
      truth0[static_cast<std::size_t>(e)] = d.node0_sum / d.node0_n;
      has_truth0[static_cast<std::size_t>(e)] = true;
    }
  }
  std::vector<Vec2> truth_static(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    truth_static[static_cast<std::size_t>(i)] =
        s.devices[static_cast<std::size_t>(device[static_cast<std::size_t>(i)])]
            .trajectory->position(s.duration_s / 2)
            .head<2>();
  const double turn_min_rad = a.turn_min_deg * std::numbers::pi / 180;

  rel::Way way(n);
  std::vector<rel::WayEpoch> outs;
  std::vector<rel::Turn> turns;
  int n_ok = 0, n_degenerate = 0, n_too_few = 0, n_other = 0, flip_epoch = -1, heading_epoch = -1;
  int origin_epoch = -1;
  for (int e = 0; e < n_epochs; ++e) {
    const EpochData& d = c.epochs[static_cast<std::size_t>(e)];
    rel::WayInput in;
    in.range_m = uwb::MatX::Zero(n, n);
    in.weight = uwb::MatX::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double cnt = d.count(i, j) + d.count(j, i);
        if (cnt == 0) continue;
        in.range_m(i, j) = in.range_m(j, i) = (d.sum(i, j) + d.sum(j, i)) / cnt;
        in.weight(i, j) = in.weight(j, i) = 1;
      }
    if (e >= 2 && has_truth0[static_cast<std::size_t>(e)] &&
        has_truth0[static_cast<std::size_t>(e - 1)] && has_truth0[static_cast<std::size_t>(e - 2)])
      in.turn = turn_of(rel::turn_angle_rad(truth0[static_cast<std::size_t>(e - 2)],
                                            truth0[static_cast<std::size_t>(e - 1)],
                                            truth0[static_cast<std::size_t>(e)]),
                        turn_min_rad);
    turns.push_back(in.turn);
    outs.push_back(way.push(in));
    const rel::WayEpoch& o = outs.back();
    if (origin_epoch < 0 && o.located.size() > 0 && o.located[0]) origin_epoch = e;
    if (heading_epoch < 0 && o.heading_fixed) heading_epoch = e;
    if (flip_epoch < 0 && o.flip_resolved) flip_epoch = e;
    switch (o.status) {
      case uwb::SolveStatus::kOk:
      case uwb::SolveStatus::kMaxIterations: ++n_ok; break;
      case uwb::SolveStatus::kDegenerateGeometry: ++n_degenerate; break;
      case uwb::SolveStatus::kTooFewMeasurements: ++n_too_few; break;
      default: ++n_other;
    }
  }
  const auto usable = [](const rel::WayEpoch& o) {
    return o.status == uwb::SolveStatus::kOk || o.status == uwb::SolveStatus::kMaxIterations;
  };

  // Evaluation only: the rigid motion (no reflection) taking the static nodes' truth onto the
  // mean of their estimates over the ok epochs (all in the final frame once the flip is fixed).
  rel::Points<2> est_mean = rel::Points<2>::Zero(2, n - 1), tru(2, n - 1);
  uwb::VecX wts = uwb::VecX::Zero(n - 1);
  for (const auto& o : outs)
    if (usable(o))
      for (int i = 1; i < n; ++i)
        if (o.located[static_cast<std::size_t>(i)]) {
          est_mean.col(i - 1) += o.p_node0.col(i);
          wts(i - 1) += 1;
        }
  for (int i = 1; i < n; ++i) {
    if (wts(i - 1) > 0) est_mean.col(i - 1) /= wts(i - 1);
    tru.col(i - 1) = truth_static[static_cast<std::size_t>(i)];
  }
  rel::RigidTransform<2> frame_T_site;
  bool have_fit = false, flip_correct = false;
  double fit_rms_m = 0;
  if (n_ok > 0) {
    const auto al = rel::align_procrustes<2>(tru, est_mean, wts);
    rel::ProcrustesOptions refl;
    refl.allow_reflection = true;
    const auto any = rel::align_procrustes<2>(tru, est_mean, wts, refl);
    have_fit = al.status == uwb::SolveStatus::kOk;
    if (have_fit) {
      frame_T_site = al.dst_T_src;
      fit_rms_m = al.rms_m;
    }
    flip_correct = any.status == uwb::SolveStatus::kOk && !any.dst_T_src.reflection();
  }
  const auto to_frame = [&](const Vec2& p) -> Vec2 { return frame_T_site.apply(p); };
  // The truth in node 0's frame exactly as Way defines it (origin: node 0 at its first located
  // epoch; x-axis: its first step of >= 0.1 m), for the error the frame itself carries.
  bool have_def = origin_epoch >= 0 && heading_epoch >= 0;
  uwb::Mat2 def_R = uwb::Mat2::Identity();
  Vec2 def_o = Vec2::Zero();
  if (have_def) {
    def_o = truth0[static_cast<std::size_t>(origin_epoch)];
    const Vec2 step = truth0[static_cast<std::size_t>(heading_epoch)] - def_o;
    have_def = step.norm() > 0;
    const Vec2 x = step.normalized();
    def_R << x.x(), x.y(), -x.y(), x.x();
  }

  std::vector<NodeError> err(static_cast<std::size_t>(n)), def_err(static_cast<std::size_t>(n));
  const fs::path way_csv = dir / "way.csv";
  {
    std::ofstream f(way_csv);
    f << "epoch,t_s,status,heading_fixed,flip_resolved,node,located,x_m,y_m,truth_x_m,"
         "truth_y_m,error_m,id,turn\n";
    char buf[320];
    for (int e = 0; e < n_epochs; ++e) {
      const rel::WayEpoch& o = outs[static_cast<std::size_t>(e)];
      const EpochData& d = c.epochs[static_cast<std::size_t>(e)];
      const double t = (d.t_first + d.t_last) / 2;
      for (int i = 0; i < n; ++i) {
        const bool loc = o.located.size() == static_cast<std::size_t>(n) &&
                         o.located[static_cast<std::size_t>(i)];
        const Vec2 tr_site = i == 0 ? truth0[static_cast<std::size_t>(e)]
                                    : truth_static[static_cast<std::size_t>(i)];
        const Vec2 tr = to_frame(tr_site);
        const Vec2 p = o.p_node0.cols() == n ? Vec2(o.p_node0.col(i)) : Vec2::Zero();
        const double er = (p - tr).norm();
        if (usable(o) && loc && have_fit) {
          err[static_cast<std::size_t>(i)].add(er);
          if (have_def)
            def_err[static_cast<std::size_t>(i)].add((p - def_R * (tr_site - def_o)).norm());
        }
        std::snprintf(buf, sizeof buf, "%d,%.4f,%s,%d,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%s\n",
                      e, t, std::string(uwb::to_string(o.status)).c_str(),
                      o.heading_fixed ? 1 : 0, o.flip_resolved ? 1 : 0, i, loc ? 1 : 0, p.x(),
                      p.y(), tr.x(), tr.y(), loc && have_fit ? er : 0.0,
                      ids[static_cast<std::size_t>(i)].c_str(),
                      i == 0 ? turn_name(turns[static_cast<std::size_t>(e)]) : "");
        f << buf;
      }
    }
    if (!f) throw uwb::io::InputError(way_csv.string(), 0, "", "cannot write").with_kind("io");
  }
  // Node 0's path as the last epoch gives it (re-expressed in the final frame).
  const fs::path path_csv = dir / "path.csv";
  NodeError path_err;
  {
    std::ofstream f(path_csv);
    f << "epoch,x_m,y_m,truth_x_m,truth_y_m,error_m\n";
    char buf[200];
    if (!outs.empty() && outs.back().flip_resolved)
      for (std::size_t k = 0; k < outs.back().path.size(); ++k) {
        const int e = outs.back().path_epoch[k];
        const Vec2 p = outs.back().path[k];
        const Vec2 tr = to_frame(truth0[static_cast<std::size_t>(e)]);
        path_err.add((p - tr).norm());
        std::snprintf(buf, sizeof buf, "%d,%.4f,%.4f,%.4f,%.4f,%.4f\n", e, p.x(), p.y(), tr.x(),
                      tr.y(), (p - tr).norm());
        f << buf;
      }
    if (!f) throw uwb::io::InputError(path_csv.string(), 0, "", "cannot write").with_kind("io");
  }

  double rb = 0, rs = 0;
  for (double x : c.range_error_m) rb += x;
  if (!c.range_error_m.empty()) rb /= static_cast<double>(c.range_error_m.size());
  for (double x : c.range_error_m) rs += (x - rb) * (x - rb);
  if (c.range_error_m.size() > 1)
    rs = std::sqrt(rs / static_cast<double>(c.range_error_m.size() - 1));

  const std::uint64_t seed = a.seed.value_or(s.seed);
  nlohmann::json nodes = nlohmann::json::object();
  for (int i = 0; i < n; ++i) {
    nlohmann::json j = err[static_cast<std::size_t>(i)].json();
    j["node"] = i;
    j["frame_as_defined_rms_m"] =
        def_err[static_cast<std::size_t>(i)].n
            ? std::sqrt(def_err[static_cast<std::size_t>(i)].sum2 /
                        def_err[static_cast<std::size_t>(i)].n)
            : 0.0;
    nodes[ids[static_cast<std::size_t>(i)]] = j;
  }
  const nlohmann::json j = {
      {"scenario", s.name},
      {"seed", seed},
      {"duration_s", s.duration_s},
      {"nodes", ids},
      {"node0", ids[0]},
      {"slot_s", c.slot_s},
      {"update_rate",
       {{"eq_2_15_hz", f_eq},
        {"measured_hz", f_meas},
        {"rounds_complete", complete_t.size()},
        {"rounds", c.rounds.size()},
        {"slots_per_round", c.slots_per_round},
        {"unique_pairs", all_pairs}}},
      {"epoch",
       {{"rounds_per_epoch", c.rounds_per_epoch},
        {"window_s", c.rounds_per_epoch * round_s},
        {"way_rate_hz", 1 / (c.rounds_per_epoch * round_s)}}},
      {"epochs",
       {{"total", n_epochs},
        {"ok", n_ok},
        {"degenerate", n_degenerate},
        {"too_few", n_too_few},
        {"other", n_other}}},
      {"frame",
       {{"origin_epoch", origin_epoch}, {"heading_fixed_epoch", heading_epoch}}},
      {"flip",
       {{"resolved", flip_epoch >= 0},
        {"resolved_epoch", flip_epoch},
        {"applied", !outs.empty() && outs.back().flip_applied},
        {"correct", flip_correct}}},
      {"turn_source", "truth of node 0's trajectory (a gyroscope / compass indicator)"},
      {"turn_min_deg", a.turn_min_deg},
      {"evaluation_fit_rms_m", fit_rms_m},
      {"error", nodes},
      {"path_error", path_err.json()},
      {"range_error", {{"mean_m", rb}, {"sigma_m", rs}, {"n", c.range_error_m.size()}}},
      {"twr_exchanges", st.twr_exchanges},
      {"twr_failed", st.twr_failed}};
  std::ofstream(dir / "summary.json") << j.dump(2) << "\n";

  double static_rms = 0;
  int static_n = 0;
  for (int i = 1; i < n; ++i) {
    static_rms += err[static_cast<std::size_t>(i)].sum2;
    static_n += err[static_cast<std::size_t>(i)].n;
  }
  static_rms = static_n ? std::sqrt(static_rms / static_n) : 0;
  char title[256];
  std::snprintf(title, sizeof title,
                "uwbkit way %s (seed %llu): %d/%d epochs ok, static nodes RMS %.3f m, node 0 RMS "
                "%.3f m",
                s.name.c_str(), static_cast<unsigned long long>(seed), n_ok, n_epochs, static_rms,
                err[0].n ? std::sqrt(err[0].sum2 / err[0].n) : 0.0);
  plot(dir / "way.png", way_csv, path_csv, title);

  std::printf("way %s (seed %llu, %.3g s): %d nodes, node 0 = %s; %zu ranges (bias %+.3f m, "
              "sigma %.3f m vs truth)\n",
              s.name.c_str(), static_cast<unsigned long long>(seed), s.duration_s, n,
              ids[0].c_str(), c.range_error_m.size(), rb, rs);
  std::printf("  update rate: %.3f Hz measured over %zu complete rounds; eq. (2.15) 1/(Delta "
              "(n-1)^2) = %.3f Hz (Delta = %g ms)\n",
              f_meas, complete_t.size(), f_eq, 1000 * c.slot_s);
  std::printf("  epochs of %d round%s (%.3g s): %d, ok %d, degenerate %d, too few %d; heading "
              "fixed at epoch %d, flip resolved at epoch %d (%s)\n",
              c.rounds_per_epoch, c.rounds_per_epoch == 1 ? "" : "s",
              c.rounds_per_epoch * round_s, n_epochs, n_ok, n_degenerate, n_too_few,
              heading_epoch, flip_epoch,
              flip_epoch < 0 ? "never" : flip_correct ? "correct" : "WRONG: mirror map");
  std::printf("  error after the evaluation fit (RMS over ok epochs):");
  for (int i = 0; i < n; ++i)
    std::printf(" %s %.3f", ids[static_cast<std::size_t>(i)].c_str(),
                err[static_cast<std::size_t>(i)].n
                    ? std::sqrt(err[static_cast<std::size_t>(i)].sum2 /
                                err[static_cast<std::size_t>(i)].n)
                    : 0.0);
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
