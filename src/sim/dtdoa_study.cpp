// The DTDoA studies' tables (include/uwb/sim/dtdoa_study.hpp): thesis 2.5.2's Tables 2.8-2.10
// and the Delta_{i,m} experiment, each a simulated lab run through uwb::sync::DtdoaEngine.
#include "uwb/sim/dtdoa_study.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uwb/core/stats.hpp"
#include "uwb/sim/channel.hpp"
#include "uwb/sim/simulator.hpp"
#include "uwb/sim/trajectory.hpp"
#include "uwb/sync/dtdoa_uncertainty.hpp"

namespace uwb::sim {

namespace {

const DtdoaProtocol& dtdoa_protocol(const Scenario& s) {
  const auto* p = std::get_if<DtdoaProtocol>(&s.protocol);
  if (!p) throw std::invalid_argument("protocol: the DTDoA studies need a dtdoa scenario");
  return *p;
}

std::string point_id(std::size_t i) {
  std::string id = "P";
  id.append(std::to_string(i + 1));   // append, not "P" + ...: GCC 12's false -Wrestrict
  return id;
}

sync::DtdoaEstimatorSpec estimator_spec(const Scenario& s, const sync::DtdoaOptions& o) {
  const auto& p = dtdoa_protocol(s);
  sync::DtdoaEstimatorSpec e;
  e.slot_s = p.slot_s;
  e.pair_gap_s = p.pair_gap_s;
  e.cycle_s = dtdoa_cycle_s(s);
  e.anchor_window_s = o.anchor_sync.window_s;
  e.tag_window_s = o.tag_sync.window_s;
  const double j = s.devices.front().clock.jitter_s;
  e.sigma_master_s = e.sigma_anchor_s = e.sigma_tag_s = j;
  return e;
}

sync::ThesisUncertaintyParams thesis_params(const Scenario& s, int k) {
  const auto& p = dtdoa_protocol(s);
  sync::ThesisUncertaintyParams t;
  const double j = s.devices.front().clock.jitter_s;
  t.sigma_eta_master_s = t.sigma_eta_anchor_s = t.sigma_eta_tag_s = j;
  t.delta_im_s = k * p.slot_s;
  t.delta_i_s = p.pair_gap_s;
  t.sync_interval_s = p.pair_gap_s;  // the master's two frames, Delta_m = Delta_i apart
  return t;
}

// Fix errors at the static points: components and the 2-D error, sorted.
struct FixErrors {
  std::vector<double> ex, ey, e2d;
};

FixErrors fix_errors(const DtdoaRun& r, const std::vector<Vec3>& pts) {
  FixErrors f;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto it = r.tags.find(point_id(i));
    if (it == r.tags.end()) continue;
    for (const auto& [p, times] : it->second.fixes) {
      const double dx = p.x - pts[i].x(), dy = p.y - pts[i].y();
      f.ex.push_back(dx);
      f.ey.push_back(dy);
      f.e2d.push_back(std::hypot(dx, dy));
    }
  }
  std::sort(f.e2d.begin(), f.e2d.end());
  return f;
}

}  // namespace

void validate(const DtdoaStudyOptions& o) {
  if (o.cycles < 1) throw std::invalid_argument("cycles: must be >= 1");
  if (!(o.tolerance >= 0)) throw std::invalid_argument("tolerance: must be >= 0");
}

std::vector<Vec3> dtdoa_test_points() {
  return {{6.0, 6.0, 1.2}, {3.0, 3.0, 1.2}, {8.0, 4.0, 1.2}, {5.0, 7.0, 1.2}};
}

void set_static_tags(Scenario& s, const std::vector<Vec3>& points) {
  // The new tags take the clocks the scenario drew for its own tags, in turn.
  std::vector<ClockParams> clocks;
  for (const auto& d : s.devices)
    if (d.role == Role::kTag) clocks.push_back(d.clock);
  if (clocks.empty()) throw std::invalid_argument("devices: set_static_tags needs a tag to take clocks from");
  std::erase_if(s.devices, [](const Device& d) { return d.role == Role::kTag; });
  s.bodies.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    Device d;
    d.id = point_id(i);
    d.role = Role::kTag;
    d.trajectory = make_static(points[i]);
    d.clock = clocks[i % clocks.size()];
    d.clock.skew_ppm = std::clamp(d.clock.skew_ppm + static_cast<double>(i), -10.0, 10.0);
    s.devices.push_back(std::move(d));
  }
}

DtdoaRun run_dtdoa_pipeline(Scenario s, std::uint64_t seed, int cycles, double known_height_m,
                            const std::string& label, const DtdoaStudyProgress& progress) {
  s.duration_s = 1.0 + cycles * dtdoa_cycle_s(s);
  s.outputs.truth_rate_hz = 0;
  const Site site = site_of(s);
  sync::DtdoaOptions opts;
  opts.solver.dim = 2;
  opts.solver.known_height_m = known_height_m;
  sync::DtdoaEngine engine(site, opts);
  DtdoaRun out;
  std::map<std::string, DtdoaCycleTimes> cur, prev;
  std::vector<Record> produced;
  // A fix comes out when the next cycle's first frame closes its cycle (prev), or at the flush.
  const auto take = [&](bool from_flush) {
    for (auto& r : produced) {
      if (auto* t = std::get_if<TdoaRecord>(&r)) out.tags[t->tag].tdoa.push_back(*t);
      if (auto* p = std::get_if<PositionRecord>(&r))
        out.tags[p->id].fixes.emplace_back(*p, from_flush ? cur[p->id] : prev[p->id]);
    }
    produced.clear();
  };
  RecordSink sink(s, [&](const Record& r) {
    const auto* rx = std::get_if<RxRecord>(&r);
    if (!rx || site.find(rx->rx) >= 0) return;
    DtdoaCycleTimes& c = cur[rx->rx];
    if (rx->seq / 2 != c.cycle) {
      prev[rx->rx] = c;
      c = DtdoaCycleTimes{rx->seq / 2, {}};
    }
    c.t.push_back(rx->t);
    engine.push(r, produced);
    take(false);
  });
  RunOptions ro;
  ro.seed = seed;
  const double duration_s = s.duration_s;
  if (progress) ro.progress = [&](double t) { progress(label, t, duration_s); };
  simulate(s, sink, ro);
  engine.flush(produced);
  take(true);
  out.counters = engine.totals();
  return out;
}

std::vector<DifferenceStats> difference_stats(const DtdoaRun& r, const Scenario& s,
                                              const std::vector<Vec3>& pts) {
  const auto& order = dtdoa_protocol(s).order;
  const Site site = site_of(s);
  int master = 0;
  for (std::size_t i = 0; i < site.anchors.size(); ++i)
    if (site.anchors[i].role == "master") {
      master = static_cast<int>(i);
      break;
    }
  const Vec3 pm = site.anchors[static_cast<std::size_t>(master)].p_world;
  std::vector<DifferenceStats> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const Vec3 pa = site.anchors[static_cast<std::size_t>(site.find(order[k]))].p_world;
    double var = 0, bias = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto it = r.tags.find(point_id(i));
      if (it == r.tags.end()) continue;
      const double truth = (pts[i] - pa).norm() - (pts[i] - pm).norm();
      std::vector<double> e;
      for (const auto& t : it->second.tdoa)
        if (t.anchor_b == order[k]) e.push_back(t.ddiff_m - truth);
      const double sd_e = uwb::sd(e);
      var += sd_e * sd_e;
      bias += uwb::mean(e);
      n += e.size();
    }
    const auto np = static_cast<double>(pts.size());
    out[k] = {order[k], std::sqrt(var / np), bias / np, n};
  }
  return out;
}

DtdoaUncertaintyTable dtdoa_uncertainty_study(const Scenario& lab, const DtdoaStudyOptions& o) {
  validate(o);
  const std::vector<Vec3> pts = dtdoa_test_points();
  Scenario s = lab;
  set_static_tags(s, pts);
  s.channel = channel_preset("ideal");
  const DtdoaRun clean = run_dtdoa_pipeline(s, o.seed, o.cycles, 1.2, "clean", o.progress);
  const auto sc = difference_stats(clean, s, pts);
  Scenario h = s;
  h.channel = channel_preset("hanyang");
  const DtdoaRun hy = run_dtdoa_pipeline(h, o.seed, o.cycles, 1.2, "hanyang", o.progress);
  const auto sh = difference_stats(hy, h, pts);
  const auto spec = estimator_spec(s, sync::DtdoaOptions{});
  const auto& p = dtdoa_protocol(s);

  DtdoaUncertaintyTable t;
  t.clean = clean.counters;
  t.hanyang = hy.counters;
  t.slot_s = p.slot_s;
  t.pair_gap_s = p.pair_gap_s;
  t.jitter_s = s.devices.front().clock.jitter_s;
  t.points = pts.size();
  t.pass = true;
  for (std::size_t k = 0; k < p.order.size(); ++k) {
    const int slot = static_cast<int>(k + 1);
    DtdoaUncertaintyRow row;
    row.anchor = p.order[k];
    row.sim_clean_sd_m = sc[k].sd_m;
    row.propagation_var_m2 = sync::dtdoa_difference_variance_m2(spec, slot);
    row.propagation_sd_m = std::sqrt(row.propagation_var_m2);
    row.deviation = row.propagation_sd_m / sc[k].sd_m - 1;
    row.thesis_247_sd_m = std::sqrt(sync::thesis::sigma_lambda2_m2(thesis_params(s, slot)));
    row.sim_hanyang_sd_m = sh[k].sd_m;
    row.hanyang_bias_m = sh[k].bias_m;
    row.crlb_m2 = sync::dtdoa_difference_crlb_m2(spec, slot);
    row.n_clean = sc[k].n;
    t.pass = t.pass && std::abs(row.deviation) <= o.tolerance && row.n_clean > 0;
    t.rows.push_back(row);
  }
  return t;
}

std::vector<DtdoaDeltaRow> dtdoa_delta_study(const Scenario& lab, const DtdoaStudyOptions& o) {
  validate(o);
  const std::vector<Vec3> pts = dtdoa_test_points();
  struct Case {
    const char* name;
    const char* channel;
    double walk_ppm;
  };
  const Case cases[] = {{"clean (jitter only)", "ideal", 0},
                        {"hanyang", "hanyang", 0},
                        {"hanyang + skew walk", "hanyang", 0.01}};
  std::vector<DtdoaDeltaRow> rows;
  for (const Case& c : cases) {
    for (double slot : {3e-3, 16e-3}) {
      Scenario s = lab;
      set_static_tags(s, pts);
      s.channel = channel_preset(c.channel);
      for (auto& d : s.devices) d.clock.skew_walk_ppm = c.walk_ppm;
      std::get<DtdoaProtocol>(s.protocol).slot_s = slot;
      std::string label = "delta ";
      label.append(c.name);
      const DtdoaRun r = run_dtdoa_pipeline(s, o.seed, o.cycles, 1.2, label, o.progress);
      const FixErrors f = fix_errors(r, pts);
      const auto st = difference_stats(r, s, pts);
      DtdoaDeltaRow row;
      row.case_name = c.name;
      row.slot_s = slot;
      row.skew_walk_ppm = c.walk_ppm;
      row.fixes = f.e2d.size();
      row.mu_x_m = uwb::mean(f.ex);
      row.sd_x_m = uwb::sd(f.ex);
      row.mu_y_m = uwb::mean(f.ey);
      row.sd_y_m = uwb::sd(f.ey);
      row.p50_m = uwb::quantile_sorted(f.e2d, 0.5);
      row.p99_m = uwb::quantile_sorted(f.e2d, 0.99);
      row.sd_last_difference_m = st.empty() ? 0 : st.back().sd_m;
      rows.push_back(row);
    }
  }
  return rows;
}

std::vector<DtdoaMovingRow> dtdoa_moving_study(const Scenario& lab, const DtdoaStudyOptions& o) {
  validate(o);
  std::vector<DtdoaMovingRow> rows;
  for (const char* channel : {"ideal", "hanyang"}) {
    Scenario s = lab;
    std::erase_if(s.devices, [](const Device& d) { return d.id == "T2"; });
    s.channel = channel_preset(channel);
    const int ti = s.find_device("T1");
    if (ti < 0) throw std::invalid_argument("devices: dtdoa-moving needs the moving tag T1");
    const Trajectory& traj = *s.devices[static_cast<std::size_t>(ti)].trajectory;
    const double z = traj.position(0).z();
    std::string label = "moving ";
    label.append(channel);
    const DtdoaRun r = run_dtdoa_pipeline(s, o.seed, o.cycles, z, label, o.progress);
    const auto it = r.tags.find("T1");
    // Per direction of travel (+x, -x) and both: a motion bias flips sign with the direction.
    // e[g][ref][axis]: ref 0 first, 1 mean, 2 last reception; axis 0 x, 1 y.
    std::vector<double> e[3][3][2];
    if (it != r.tags.end()) {
      for (const auto& [p, times] : it->second.fixes) {
        if (times.t.empty()) continue;
        const Vec3 p1 = traj.position(times.t.front());
        const Vec3 p2 = traj.position(times.t.back());
        Vec3 pbar = Vec3::Zero();
        for (double t : times.t) pbar += traj.position(t);
        pbar /= static_cast<double>(times.t.size());
        const double vx = traj.position(times.t.front() + 0.01).x() - p1.x();
        const int dir = vx >= 0 ? 0 : 1;
        const Vec3* ref[3] = {&p1, &pbar, &p2};
        for (int g : {dir, 2})
          for (int k = 0; k < 3; ++k) {
            e[g][k][0].push_back(p.x - ref[k]->x());
            e[g][k][1].push_back(p.y - ref[k]->y());
          }
      }
    }
    const char* dirs[] = {"+x", "-x", "both"};
    for (int g = 0; g < 3; ++g) {
      DtdoaMovingRow row;
      row.channel = channel;
      row.direction = dirs[g];
      row.fixes = e[g][0][0].size();
      row.first_mu_x_m = uwb::mean(e[g][0][0]);
      row.first_mu_y_m = uwb::mean(e[g][0][1]);
      row.mean_mu_x_m = uwb::mean(e[g][1][0]);
      row.mean_mu_y_m = uwb::mean(e[g][1][1]);
      row.last_mu_x_m = uwb::mean(e[g][2][0]);
      row.last_mu_y_m = uwb::mean(e[g][2][1]);
      row.sd_x_m = uwb::sd(e[g][1][0]);
      row.sd_y_m = uwb::sd(e[g][1][1]);
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace uwb::sim
