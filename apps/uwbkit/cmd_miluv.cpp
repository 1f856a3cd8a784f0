// `uwbkit miluv passive`: the MILUV passive-listening stamps as range differences
// (docs/validation.md, "MILUV passive listening"). Every overheard DS-TWR exchange gives
// d(P,R) - d(P,I) by eq. (c) of uwb/sync/passive_tdoa.hpp, with the clock skews from the
// exchange's own stamps (or the receivers' CFO readings, or none); the motion capture predicts
// it (robot pose + tag lever arm rotated by the attitude, anchor positions from the devkit);
// the errors are summarised per responder (anchor 0-5, or any tag) and per LOS / NLOS class
// (uwb::io::miluv::evaluate_passive, include/uwb/io/miluv_eval.hpp).
//
// `uwbkit miluv ranges`: the DS-TWR ranges of uwb_range.csv (docs/validation.md, "MILUV DS-TWR
// ranges"): recomputes every range from its six raw stamps with the 32-bit wraps unwrapped and
// checks it against the file's `range` (5 mm), reports the range error against the mocap truth
// per link type, and cuts the run into epochs of per-pair distance matrices (measured, mask,
// truth positions at the epoch's centre), which `--matrices` writes as JSON lines
// (uwb::io::miluv::recompute_ranges, range_errors, matrix_coverage).
//
// `uwbkit miluv relative`: the robots' and anchors' map from those matrices alone (issue 6,
// docs/validation.md "MILUV relative map"): per epoch, the measured links plus the rigid
// lever-arm distances between the two tags of each robot (and, with --anchor-links, the surveyed
// anchor-anchor distances): uwb::io::miluv::epoch_graph; mapped by SMACOF and aligned to the
// motion capture (rotation, translation and reflection, Procrustes) only to score it:
// uwb::relative::map_and_score. The dataset's facts (the NLoS anchors, the link classes, the
// lever arms) are uwb::io::miluv's; statistics are uwb/core/stats.hpp's (type-7 quantile).
// This file parses, prints and writes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "uwb/core/stats.hpp"
#include "uwb/io/miluv.hpp"
#include "uwb/io/miluv_eval.hpp"
#include "uwb/relative/map_score.hpp"
#include "uwb/sync/passive_tdoa.hpp"

namespace uwbkit {
namespace {

namespace fs = std::filesystem;
namespace mv = uwb::io::miluv;
using uwb::sync::PassiveTdoaStatus;

struct PassiveArgs {
  std::string dir = "../shared/data/miluv/cirObstacles_3_random_0";
  std::string config;
  std::string out;
  std::string skew = "stamps";
  bool lenient = false;
};

uwb::sync::SkewSource parse_skew(const std::string& s) {
  if (s == "stamps") return uwb::sync::SkewSource::kStamps;
  if (s == "cfo") return uwb::sync::SkewSource::kGiven;
  if (s == "none") return uwb::sync::SkewSource::kNone;
  throw std::invalid_argument("--skew: must be stamps, cfo or none (got '" + s + "')");
}

int run_passive(const PassiveArgs& a) {
  uwb::io::ReadReport report;
  const mv::Experiment e =
      mv::read_experiment(a.dir, a.config.empty() ? std::nullopt : std::optional<fs::path>(a.config),
                          uwb::io::ReadOptions{.lenient = a.lenient}, &report);
  uwb::sync::PassiveTdoaOptions o;
  o.skew = parse_skew(a.skew);

  std::ofstream out;
  if (!a.out.empty()) {
    out.open(a.out);
    if (!out) throw std::invalid_argument("-o: cannot write " + a.out);
    out << "t_exchange,listener,initiator,responder,status,ddiff_m,predicted_m,error_m,range_ir_m,"
           "range_ir_file_m,k_pr_stamps_ppm,cfo_pr_ppm,k_ir_stamps_ppm,cfo_ir_ppm\n";
  }

  const mv::PassiveEvaluation ev = mv::evaluate_passive(e, o);
  if (out)
    for (std::size_t k = 0; k < e.passive.size(); ++k) {
      const mv::PassiveRow& r = e.passive[k];
      const mv::PassiveEval& p = ev.rows[k];
      const double pred = p.truth ? p.predicted_m : NAN;
      out << std::setprecision(10) << r.t_exchange_s << ',' << r.listener << ',' << r.initiator << ','
          << r.responder << ',' << uwb::sync::to_string(p.m.status) << ',' << std::setprecision(6)
          << p.m.ddiff_m << ',' << pred << ',' << p.m.ddiff_m - pred << ',' << p.m.range_ir_m << ',';
      if (r.range_ir_m) out << *r.range_ir_m;  // empty cell: not in the file
      out << ',' << (p.m.k_pr_stamps - 1) * 1e6 << ',' << p.cfo.p_over_r_ppm << ','
          << (p.m.k_ir_stamps - 1) * 1e6 << ',' << p.cfo.i_over_r_ppm << '\n';
    }

  std::printf("experiment %s (constellation %s): %zu passive measurements (%zu duplicate rows "
              "dropped), %zu without mocap truth; %s\n",
              fs::path(a.dir).filename().string().c_str(), e.constellation.c_str(),
              e.passive.size(), e.passive_duplicates, ev.no_truth, report.summary().c_str());
  std::printf("formation (--skew %s):", a.skew.c_str());
  for (const auto& [s, n] : ev.by_status) std::printf(" %s %zu", s.c_str(), n);
  std::printf("\nchecks: DS-TWR range eq. (a) - file range_n: median %.4f m; skew from stamps - "
              "CFO: P/R median %.2f ppm (rsigma %.2f), I/R median %.2f ppm\n",
              uwb::median(ev.range_diff_m), uwb::median(ev.skew_pr_diff_ppm),
              uwb::mad_sigma(ev.skew_pr_diff_ppm), uwb::median(ev.skew_ir_diff_ppm));
  std::printf("listener record time - exchange time: median %.3f s, max %.3f s (predicted at "
              "the exchange time)\n",
              uwb::median(ev.lag_s),
              ev.lag_s.empty() ? 0.0 : *std::max_element(ev.lag_s.begin(), ev.lag_s.end()));
  std::printf("\nerror = measured - mocap-predicted d(P,R) - d(P,I) [m]\n");
  std::printf("%-22s %5s %5s %8s %8s %8s %8s %6s %8s %8s\n", "group", "n", "gated", "bias",
              "sigma", "median", "rsigma", "out%", "bias_in", "sigma_in");
  const auto errors_of = [&](const std::string& g) {
    const auto it = ev.error_m.find(g);
    return it == ev.error_m.end() ? std::vector<double>{} : it->second;
  };
  for (const std::string& g : ev.groups) {
    const auto gi = ev.gated.find(g);
    const mv::ErrorSummary s = mv::summarize_errors(errors_of(g), gi == ev.gated.end() ? 0 : gi->second);
    std::printf("%-22s %5zu %5zu %8.3f %8.3f %8.3f %8.3f %5.1f%% %8.3f %8.3f\n", g.c_str(), s.n,
                s.gated, s.bias, s.sigma, s.median, s.rsigma,
                s.n ? 100.0 * static_cast<double>(s.outliers) / static_cast<double>(s.n) : 0.0,
                s.bias_in, s.sigma_in);
  }
  std::printf("(gated: failed the skew / triangle gates; out%%: |e - median| > %.0f rsigma; "
              "bias_in, sigma_in: without those)\n",
              mv::kOutlierRobustSigmas);
  return errors_of("all").empty() ? kExitFailure : kExitOk;
}

struct RangesArgs {
  std::string data = "../shared/data/miluv";
  std::string experiment = "cirObstacles_3_random_0";
  std::string config;
  std::string matrices;
  std::string reduce = "median";
  double epoch_s = 0.5;
  bool lenient = false;
};

/// The acceptance of the recomputation (issue 6): every row within this of the file's `range`.
constexpr double kRecomputeTol_m = 5e-3;

nlohmann::json matrix_json(const Eigen::MatrixXd& m, const mv::EpochMatrices& ep, bool masked) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      const bool present = masked ? (i == j || ep.mask(i, j))
                                  : (ep.truth_valid(i) && ep.truth_valid(j));
      if (present) row.push_back(m(i, j));
      else row.push_back(nullptr);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

void write_matrices(const std::string& path, const mv::DistanceMatrices& dm) {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument("--matrices: cannot write " + path);
  for (const mv::EpochMatrices& ep : dm.epochs) {
    nlohmann::json mask = nlohmann::json::array(), count = nlohmann::json::array(),
                   pos = nlohmann::json::array();
    for (Eigen::Index i = 0; i < ep.mask.rows(); ++i) {
      nlohmann::json mr = nlohmann::json::array(), cr = nlohmann::json::array();
      for (Eigen::Index j = 0; j < ep.mask.cols(); ++j) {
        mr.push_back(ep.mask(i, j) ? 1 : 0);
        cr.push_back(ep.n_ranges(i, j));
      }
      mask.push_back(std::move(mr));
      count.push_back(std::move(cr));
      if (ep.truth_valid(i))
        pos.push_back({ep.truth_p_world(0, i), ep.truth_p_world(1, i), ep.truth_p_world(2, i)});
      else
        pos.push_back(nullptr);
    }
    const nlohmann::json j = {
        {"type", "distance_matrix"},
        {"t", ep.t_mid_s},
        {"t_begin", ep.t_begin_s},
        {"t_end", ep.t_end_s},
        {"nodes", dm.nodes},
        {"n_anchors", dm.n_anchors},
        {"reduce", dm.options.reduce == mv::MatrixOptions::Reduce::kMean ? "mean" : "median"},
        {"measured_m", matrix_json(ep.measured_m, ep, true)},
        {"mask", mask},
        {"n_ranges", count},
        {"truth_p_world", pos},
        {"truth_m", matrix_json(ep.truth_m, ep, false)},
    };
    out << j.dump() << '\n';
  }
  if (!out) throw std::runtime_error("--matrices: write failed: " + path);
}

int run_ranges(const RangesArgs& a) {
  mv::MatrixOptions mo;
  mo.epoch_s = a.epoch_s;
  if (a.reduce == "median") mo.reduce = mv::MatrixOptions::Reduce::kMedian;
  else if (a.reduce == "mean") mo.reduce = mv::MatrixOptions::Reduce::kMean;
  else throw std::invalid_argument("--reduce: must be median or mean (got '" + a.reduce + "')");
  if (const std::string why = mo.validate(); !why.empty()) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", a.epoch_s);
    throw std::invalid_argument("--epoch: " + why.substr(why.find(':') + 2) + " (got " + got + ")");
  }
  const fs::path dir = fs::path(a.data) / a.experiment;
  if (!fs::is_directory(dir))
    throw std::invalid_argument("--data/--experiment: no experiment folder " + dir.string());
  uwb::io::ReadReport report;
  const mv::Experiment e =
      mv::read_experiment(dir, a.config.empty() ? std::nullopt : std::optional<fs::path>(a.config),
                          uwb::io::ReadOptions{.lenient = a.lenient}, &report);
  if (e.ranges.empty()) throw std::invalid_argument(dir.string() + ": no uwb_range.csv rows");

  // 1. The recomputation from the raw stamps.
  const mv::RangeRecomputation rc = mv::recompute_ranges(e, kRecomputeTol_m);
  const std::vector<double>& dev_mm = rc.dev_mm;
  std::printf("experiment %s (constellation %s): %zu DS-TWR exchanges (%zu duplicate rows "
              "dropped), %zu anchors, %zu tags; %s\n",
              a.experiment.c_str(), e.constellation.c_str(), e.ranges.size(), e.range_duplicates,
              e.anchors.size(), e.tags.size(), report.summary().c_str());
  std::printf("recomputed from tx1..rx3 (c = %.0f m/s, 32-bit wraps unwrapped): %zu rows, "
              "|recomputed - range| max %.6f mm, p99 %.6f mm, median %.6f mm; %zu/%zu within "
              "%.0f mm\n",
              mv::kDevkitSpeedOfLight_mps, dev_mm.size(),
              dev_mm.empty() ? 0.0 : *std::max_element(dev_mm.begin(), dev_mm.end()),
              uwb::quantile(dev_mm, 0.99), uwb::median(dev_mm), rc.within, e.ranges.size(),
              1e3 * kRecomputeTol_m);
  std::printf("wraps unwrapped: %zu in %zu rows", rc.wraps, rc.wrapped_rows.size());
  for (std::size_t i = 0; i < rc.wrapped_rows.size(); ++i)
    std::printf("%s%s", i ? ", " : " (", rc.wrapped_rows[i].c_str());
  std::printf("%s; no rate ratio (Db2 = 0): %zu\n", rc.wrapped_rows.empty() ? "" : ")",
              rc.not_ok);
  std::printf("with the vacuum c = %.0f m/s instead: max %.3f mm, median %.3f mm\n",
              uwb::kSpeedOfLight_mps,
              rc.dev_vacuum_mm.empty()
                  ? 0.0
                  : *std::max_element(rc.dev_vacuum_mm.begin(), rc.dev_vacuum_mm.end()),
              uwb::median(rc.dev_vacuum_mm));

  // 2. The range error against the mocap truth (lever arms), per link type.
  const mv::RangeErrors re = mv::range_errors(e);
  std::printf("\nrange error = range - mocap truth at `timestamp` [m] (%zu without mocap; truth "
              "vs the file's gt_range: max %.2g m)\n",
              re.no_truth, re.gt_dev_max_m);
  std::printf("%-24s %5s %8s %8s %8s %8s %6s\n", "link", "n", "bias", "sigma", "median", "rsigma",
              "out%");
  auto print_stats = [](const char* name, const std::vector<double>& v) {
    const mv::ErrorSummary s = mv::summarize_errors(v);
    std::printf("%-24s %5zu %8.3f %8.3f %8.3f %8.3f %5.1f%%\n", name, s.n, s.bias, s.sigma,
                s.median, s.rsigma,
                s.n ? 100.0 * static_cast<double>(s.outliers) / static_cast<double>(s.n) : 0.0);
  };
  for (mv::LinkClass c : mv::kLinkClasses) {
    const auto it = re.error_m.find(c);
    print_stats(mv::link_name(e, c).c_str(),
                it == re.error_m.end() ? std::vector<double>{} : it->second);
  }
  print_stats("all", re.all_m);

  // 3. The per-epoch distance matrices and how complete they are.
  const mv::DistanceMatrices dm = mv::build_distance_matrices(e, mo);
  const Eigen::Index n = static_cast<Eigen::Index>(dm.nodes.size());
  mv::MatrixCoverage cov = mv::matrix_coverage(e, dm);  // maps: [] reads 0 for a class not seen
  const double ne = static_cast<double>(std::max<std::size_t>(dm.epochs.size(), 1));
  std::printf("\ndistance matrices: %zu epochs of %.3g s (%s of each pair's ranges), %zu nodes "
              "(%zu anchors, %zu tags); truth at each epoch's centre (tags: mocap pose + R(q) "
              "lever arm), complete in %zu epochs\n",
              dm.epochs.size(), mo.epoch_s, a.reduce.c_str(), dm.nodes.size(), dm.n_anchors,
              dm.nodes.size() - dm.n_anchors, cov.full_truth);
  std::printf("%-24s %8s %8s %14s %14s\n", "link", "possible", "measured", "links/epoch",
              "epochs with 1+");
  std::size_t total_present = 0;
  for (mv::LinkClass c : mv::kLinkClasses) {
    total_present += cov.present_sum[c];
    std::printf("%-24s %8zu %8zu %14.3f %13.1f%%\n", mv::link_name(e, c).c_str(),
                cov.possible[c], cov.measured[c], static_cast<double>(cov.present_sum[c]) / ne,
                100.0 * static_cast<double>(cov.epochs_with[c]) / ne);
  }
  std::printf("links per epoch: mean %.2f of %lld pairs, max %zu; epochs with any link %.1f%%, "
              "with every node connected %.1f%%, with every tag on 3+ links %.1f%%\n",
              static_cast<double>(total_present) / ne, static_cast<long long>(n * (n - 1) / 2),
              cov.max_links,
              100.0 * static_cast<double>(cov.nonempty) / ne,
              100.0 * static_cast<double>(cov.connected) / ne,
              100.0 * static_cast<double>(cov.tags3) / ne);
  const mv::ErrorSummary sm = mv::summarize_errors(cov.smear_m);
  std::printf("matrix entry - truth at the epoch's centre [m]: n %zu, bias %.3f, sigma %.3f, "
              "median %.3f, rsigma %.3f (the range error plus the motion within the epoch)\n",
              sm.n, sm.bias, sm.sigma, sm.median, sm.rsigma);
  if (!a.matrices.empty()) {
    write_matrices(a.matrices, dm);
    std::printf("wrote %zu epochs to %s\n", dm.epochs.size(), a.matrices.c_str());
  }
  return rc.within == e.ranges.size() ? kExitOk : kExitFailure;
}

struct RelativeArgs {
  std::string data = "../shared/data/miluv";
  std::string experiment = "cirObstacles_3_random_0";
  std::string config;
  std::string out;
  double epoch_s = 10;
  int dim = 3;
  bool anchor_links = false;
  bool lever_links = true;
  bool lenient = false;
};

// One epoch's map (uwb::relative::map_and_score on io::miluv::epoch_graph), scored.
struct EpochScore {
  double t_mid_s = 0;
  int links_measured = 0, links_added = 0;
  uwb::relative::MapScore map;
};

template <int D>
EpochScore map_epoch(const mv::Experiment& e, const mv::DistanceMatrices& dm,
                     const mv::EpochMatrices& ep, const RelativeArgs& a) {
  const mv::EpochGraph g =
      mv::epoch_graph(e, dm, ep, {.lever_arms = a.lever_links, .anchor_anchor = a.anchor_links});
  std::vector<bool> valid(static_cast<std::size_t>(ep.truth_valid.size()));
  for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = ep.truth_valid(static_cast<Eigen::Index>(i));
  const uwb::relative::Points<D> truth = ep.truth_p_world.topRows(D);
  return {ep.t_mid_s, g.links_measured, g.links_added,
          uwb::relative::map_and_score<D>(g.range_m, g.weight, truth, valid, g.is_tag)};
}

int run_relative(const RelativeArgs& a) {
  if (a.dim != 2 && a.dim != 3) throw std::invalid_argument("--dim: must be 2 or 3");
  if (!(a.epoch_s > 0)) throw std::invalid_argument("--epoch: must be > 0");
  const fs::path dir = fs::path(a.data) / a.experiment;
  if (!fs::is_directory(dir))
    throw uwb::io::InputError(dir.string(), 0, "", "no such experiment folder");
  std::optional<fs::path> cfg;
  if (!a.config.empty()) cfg = a.config;
  else cfg = fs::path(a.data) / "devkit" / "config";
  uwb::io::ReadReport report;
  const mv::Experiment e = mv::read_experiment(dir, cfg, {.lenient = a.lenient}, &report);
  std::fprintf(stderr, "miluv relative: %s\n", report.summary().c_str());
  mv::MatrixOptions mo;
  mo.epoch_s = a.epoch_s;
  const mv::DistanceMatrices dm = mv::build_distance_matrices(e, mo);
  std::vector<EpochScore> scores;
  for (const auto& ep : dm.epochs)
    scores.push_back(a.dim == 3 ? map_epoch<3>(e, dm, ep, a) : map_epoch<2>(e, dm, ep, a));

  std::map<std::string, int> by_status;
  std::vector<double> rm, rt;
  for (const auto& s : scores) {
    ++by_status[std::string(uwb::to_string(s.map.status))];
    if (s.map.scored) {
      rm.push_back(s.map.rmse_m);
      rt.push_back(s.map.rmse_group_m);
    }
  }
  std::printf("miluv relative %s: %zu ranges, %zu nodes (%zu anchors), %zu epochs of %.3g s, "
              "%d-D SMACOF; added links: %s%s\n",
              a.experiment.c_str(), e.ranges.size(), dm.nodes.size(), dm.n_anchors,
              dm.epochs.size(), a.epoch_s, a.dim, a.lever_links ? "same-robot lever arms" : "none",
              a.anchor_links ? ", anchor-anchor (surveyed)" : "");
  std::printf("  epochs by status:");
  for (const auto& [k, v] : by_status) std::printf(" %s %d", k.c_str(), v);
  std::printf("\n  relative-position error after the best rigid motion (map aligned to mocap "
              "for scoring only), over %zu scored epochs: all nodes RMSE mean %.3f m, median "
              "%.3f m; tags only mean %.3f m, median %.3f m\n",
              rm.size(), uwb::mean(rm), uwb::median(rm), uwb::mean(rt), uwb::median(rt));
  if (!a.out.empty()) {
    std::ofstream f(a.out);
    f << "t_mid_s,nodes,links_measured,links_added,status,stress_m2,iterations,rmse_m,"
         "rmse_tags_m\n";
    for (const auto& s : scores)
      f << s.t_mid_s << ',' << s.map.nodes << ',' << s.links_measured << ',' << s.links_added
        << ',' << uwb::to_string(s.map.status) << ',' << s.map.stress << ',' << s.map.iterations
        << ',' << (s.map.scored ? std::to_string(s.map.rmse_m) : std::string()) << ','
        << (s.map.scored ? std::to_string(s.map.rmse_group_m) : std::string()) << '\n';
    if (!f) throw uwb::io::InputError(a.out, 0, "", "cannot write").with_kind("io");
    std::printf("  wrote %s\n", a.out.c_str());
  }
  return rm.empty() ? kExitFailure : kExitOk;
}

const Command kMiluv{
    "miluv",
    "MILUV dataset: passive-listening range differences and DS-TWR ranges against mocap",
    [](CLI::App& sub, int& exit_code) {
      sub.require_subcommand(1);
      auto pa = std::make_shared<PassiveArgs>();
      CLI::App* p = sub.add_subcommand(
          "passive", "Form d(P,R) - d(P,I) from uwb_passive.csv and compare with mocap");
      p->add_option("--dir", pa->dir, "experiment folder (holds ifo00*/uwb_passive.csv)")
          ->capture_default_str()->check(CLI::ExistingDirectory);
      p->add_option("--config", pa->config, "devkit config folder (default <dir>/../devkit/config)")
          ->check(CLI::ExistingDirectory);
      p->add_option("--skew", pa->skew, "clock-skew source: stamps, cfo or none")
          ->capture_default_str();
      p->add_option("-o,--out", pa->out, "write every measurement and its prediction (CSV)");
      p->add_flag("--lenient", pa->lenient, "skip and count malformed rows instead of stopping");
      p->callback([pa, &exit_code] { exit_code = run_passive(*pa); });

      auto ra = std::make_shared<RangesArgs>();
      CLI::App* r = sub.add_subcommand(
          "ranges", "Recompute the DS-TWR ranges from their raw stamps, their error against "
                    "mocap, and per-epoch distance matrices");
      r->add_option("--data", ra->data, "MILUV folder (holds the experiments and devkit/)")
          ->capture_default_str();
      r->add_option("--experiment", ra->experiment, "experiment folder name under --data")
          ->capture_default_str();
      r->add_option("--config", ra->config,
                    "devkit config folder (default <data>/devkit/config)")
          ->check(CLI::ExistingDirectory);
      r->add_option("--epoch", ra->epoch_s, "epoch length of the distance matrices [s]")
          ->capture_default_str();
      r->add_option("--reduce", ra->reduce, "a pair's ranges in an epoch: median or mean")
          ->capture_default_str();
      r->add_option("--matrices", ra->matrices,
                    "write the per-epoch matrices (measured, mask, truth) as JSON lines");
      r->add_flag("--lenient", ra->lenient, "skip and count malformed rows instead of stopping");
      r->callback([ra, &exit_code] { exit_code = run_ranges(*ra); });

      auto la = std::make_shared<RelativeArgs>();
      CLI::App* l = sub.add_subcommand(
          "relative", "Map the robots and anchors from the ranges alone (SMACOF per epoch), "
                      "scored against mocap after alignment");
      l->add_option("--data", la->data, "MILUV folder (holds the experiments and devkit/)")
          ->capture_default_str();
      l->add_option("--experiment", la->experiment, "experiment folder name under --data")
          ->capture_default_str();
      l->add_option("--config", la->config, "devkit config folder (default <data>/devkit/config)")
          ->check(CLI::ExistingDirectory);
      l->add_option("--epoch", la->epoch_s, "epoch length [s] (each link is ranged ~every 12 s)")
          ->capture_default_str();
      l->add_option("--dim", la->dim, "2 or 3")->capture_default_str();
      l->add_flag("--anchor-links", la->anchor_links,
                  "add the surveyed anchor-anchor distances (default: ranges only)");
      l->add_flag("!--no-lever-links", la->lever_links,
                  "do not add the rigid distance between a robot's two tags");
      l->add_option("-o,--out", la->out, "per-epoch scores (CSV)");
      l->add_flag("--lenient", la->lenient, "skip and count malformed rows instead of stopping");
      l->callback([la, &exit_code] { exit_code = run_relative(*la); });
    }};

}  // namespace
}  // namespace uwbkit
