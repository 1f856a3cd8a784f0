// The MILUV dataset against its motion capture (io/miluv_eval.hpp).
#include "uwb/io/miluv_eval.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include "uwb/core/stats.hpp"

namespace uwb::io::miluv {

ErrorSummary summarize_errors(std::span<const double> e, std::size_t gated,
                              double outlier_robust_sigmas) {
  ErrorSummary s;
  s.n = e.size();
  s.gated = gated;
  if (e.empty()) return s;
  const std::vector<double> v(e.begin(), e.end());
  s.bias = mean(v);
  s.sigma = sd(v);
  s.median = median(v);
  s.rsigma = mad_sigma(v);
  std::vector<double> in;
  for (double x : v) {
    if (std::abs(x - s.median) > outlier_robust_sigmas * s.rsigma) ++s.outliers;
    else in.push_back(x);
  }
  s.bias_in = mean(in);
  s.sigma_in = sd(in);
  return s;
}

std::vector<std::string> passive_groups(const Experiment& e, int responder) {
  std::vector<std::string> g;
  if (e.anchors.count(responder)) {
    g.push_back("anchor " + std::to_string(responder));
    g.push_back(e.nlos_anchors.count(responder) ? "NLOS anchors (" + anchor_list(e, true) + ")"
                                                : "LOS anchors (" + anchor_list(e, false) + ")");
  } else {
    g.push_back("tag responders");
  }
  g.push_back("all");
  return g;
}

PassiveEvaluation evaluate_passive(const Experiment& e, const sync::PassiveTdoaOptions& o) {
  PassiveEvaluation ev;
  ev.rows.reserve(e.passive.size());
  for (const PassiveRow& r : e.passive) {
    const sync::PassiveExchangeNs x{r.tx1_ns, r.rx2_ns, r.rx3_ns, r.rx1_ns, r.tx2_ns,
                                    r.tx3_ns, r.p1_ns,  r.p2_ns,  r.p3_ns};
    PassiveEval p;
    // CFO on msgs 2 and 3 is P's rate minus R's; on msg 2 at I, I's minus R's.
    p.cfo = {0.5 * (r.cfo2_ppm + r.cfo3_ppm), r.cfo_i2_ppm};
    p.m = sync::passive_tdoa(x, o, p.cfo);
    ++ev.by_status[sync::to_string(p.m.status)];
    ev.lag_s.push_back(r.t_s - r.t_exchange_s);
    const auto pp = node_position(e, r.listener, r.t_exchange_s);
    const auto pi = node_position(e, r.initiator, r.t_exchange_s);
    const auto pr = node_position(e, r.responder, r.t_exchange_s);
    p.truth = pp && pi && pr;
    if (!p.truth) ++ev.no_truth;
    if (p.truth) p.predicted_m = (*pp - *pr).norm() - (*pp - *pi).norm();
    const bool ok = p.m.status == sync::PassiveTdoaStatus::kOk;
    if (ok) {
      if (r.range_ir_m) ev.range_diff_m.push_back(p.m.range_ir_m - *r.range_ir_m);
      ev.skew_pr_diff_ppm.push_back((p.m.k_pr_stamps - 1) * 1e6 - p.cfo.p_over_r_ppm);
      ev.skew_ir_diff_ppm.push_back((p.m.k_ir_stamps - 1) * 1e6 - p.cfo.i_over_r_ppm);
    }
    if (p.truth)
      for (const std::string& g : passive_groups(e, r.responder)) {
        if (ok) ev.error_m[g].push_back(p.m.ddiff_m - p.predicted_m);
        else ++ev.gated[g];
      }
    ev.rows.push_back(p);
  }
  for (const auto& [id, pos] : e.anchors) {
    const std::string g = "anchor " + std::to_string(id);
    if (ev.error_m.count(g) || ev.gated.count(g)) ev.groups.push_back(g);
  }
  ev.groups.emplace_back("tag responders");
  ev.groups.push_back("LOS anchors (" + anchor_list(e, false) + ")");
  ev.groups.push_back("NLOS anchors (" + anchor_list(e, true) + ")");
  ev.groups.emplace_back("all");
  return ev;
}

RangeRecomputation recompute_ranges(const Experiment& e, double tol_m) {
  RangeRecomputation rc;
  for (const RangeRow& r : e.ranges) {
    const DsTwrRange x = ds_twr_range(r.stamps);
    const DsTwrRange xv = ds_twr_range(r.stamps, kSpeedOfLight_mps);
    if (!x.ok) {
      ++rc.not_ok;
      continue;
    }
    const double d = std::abs(x.range_m - r.range_m);
    rc.dev_mm.push_back(1e3 * d);
    rc.dev_vacuum_mm.push_back(1e3 * std::abs(xv.range_m - r.range_m));
    if (d <= tol_m) ++rc.within;
    if (x.wraps > 0) {
      rc.wraps += static_cast<std::size_t>(x.wraps);
      std::string w = std::filesystem::path(r.file).parent_path().filename().string();
      w += ':';
      w += std::to_string(r.line);
      rc.wrapped_rows.push_back(w);
    }
  }
  return rc;
}

RangeErrors range_errors(const Experiment& e) {
  RangeErrors re;
  for (const RangeRow& r : e.ranges) {
    const auto pa = node_position(e, r.initiator, r.t_s);
    const auto pb = node_position(e, r.responder, r.t_s);
    if (!pa || !pb) {
      ++re.no_truth;
      continue;
    }
    const double truth = (*pa - *pb).norm();
    if (r.gt_range_m) re.gt_dev_max_m = std::max(re.gt_dev_max_m, std::abs(truth - *r.gt_range_m));
    re.error_m[link_class(e, r.initiator, r.responder)].push_back(r.range_m - truth);
    re.all_m.push_back(r.range_m - truth);
  }
  return re;
}

MatrixCoverage matrix_coverage(const Experiment& e, const DistanceMatrices& dm) {
  MatrixCoverage c;
  const Eigen::Index n = static_cast<Eigen::Index>(dm.nodes.size());
  const auto cls = [&](Eigen::Index i, Eigen::Index j) {
    return link_class(e, dm.nodes[static_cast<std::size_t>(i)],
                      dm.nodes[static_cast<std::size_t>(j)]);
  };
  std::set<std::pair<Eigen::Index, Eigen::Index>> seen_pairs;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) ++c.possible[cls(i, j)];
  for (const EpochMatrices& ep : dm.epochs) {
    std::map<LinkClass, std::size_t> here;
    // Union-find over the measured links: is every node reached?
    std::vector<Eigen::Index> root(static_cast<std::size_t>(n));
    std::iota(root.begin(), root.end(), Eigen::Index{0});
    auto find = [&](Eigen::Index x) {
      while (root[static_cast<std::size_t>(x)] != x) x = root[static_cast<std::size_t>(x)];
      return x;
    };
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j) {
        if (!ep.mask(i, j)) continue;
        ++here[cls(i, j)];
        seen_pairs.emplace(i, j);
        root[static_cast<std::size_t>(find(i))] = find(j);
        if (ep.truth_valid(i) && ep.truth_valid(j))
          c.smear_m.push_back(ep.measured_m(i, j) - ep.truth_m(i, j));
      }
    std::size_t components = 0;
    for (Eigen::Index i = 0; i < n; ++i) components += find(i) == i;
    bool every_tag3 = true;
    for (Eigen::Index i = static_cast<Eigen::Index>(dm.n_anchors); i < n; ++i)
      every_tag3 = every_tag3 && ep.mask.row(i).count() >= 3;
    const std::size_t links = ep.links();
    c.max_links = std::max(c.max_links, links);
    c.nonempty += links > 0;
    c.connected += components == 1;
    c.tags3 += every_tag3;
    c.full_truth += ep.truth_valid.all();
    for (const auto& [k, m] : here) {
      c.present_sum[k] += m;
      ++c.epochs_with[k];
    }
  }
  for (const auto& [i, j] : seen_pairs) ++c.measured[cls(i, j)];
  return c;
}

}  // namespace uwb::io::miluv
