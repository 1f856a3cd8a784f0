// The locate engine (see locate.hpp and cmd_locate.cpp for the rules).
#include "locate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uwb/core/chi_square.hpp"
#include "uwb/solve/dop.hpp"
#include "uwb/solve/epochs.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwbkit {
namespace {

using uwb::solve::Options;
using uwb::solve::Result;

uwb::PositionRecord to_position(const std::string& tag, double t, const Result& r,
                                std::optional<double> pdop) {
  uwb::PositionRecord p;
  p.t = t;
  p.id = tag;
  p.x = r.p_world.x();
  p.y = r.p_world.y();
  p.z = r.p_world.z();
  p.cov = uwb::pack_cov(r.cov);
  p.status = std::string(uwb::to_string(r.status));
  p.n_used = r.n_used;
  p.pdop = pdop;
  return p;
}

Result solve_ranges(const std::vector<uwb::solve::RangeObs>& obs, const Options& o,
                    const std::string& solver) {
  if (solver == "lls") return uwb::solve::solve_linear(obs, o);
  if (solver == "wls") return uwb::solve::solve_wls(obs, o);
  if (solver == "lm") return uwb::solve::solve_levenberg_marquardt(obs, o);
  if (solver == "robust") return uwb::solve::solve_robust(obs, o);
  return uwb::solve::solve_gauss_newton(obs, o);
}

/// The chi-square test the robust solver makes of its accepted set, made of a plain solver's
/// fix (issue 22, 6): residuals whose sum of squares (whitened for tdoa) lies above the quantile
/// at `probability` with n - dim degrees of freedom disagree with their own noise model, so the
/// fix is `inconsistent` (covariance zero: Result's rule for an estimate not to be used).
void flag_inconsistent(Result& r, int n, int dim, double probability) {
  const int dof = n - dim;
  if (r.status != uwb::SolveStatus::kOk || dof <= 0 || probability >= 1) return;
  if (r.cost > uwb::chi_square_quantile(probability, dof)) {
    r.status = uwb::SolveStatus::kInconsistent;
    r.cov.setZero();
  }
}

Result solve_diffs(const uwb::solve::TdoaProblem& pb, const Options& o, const std::string& solver) {
  if (solver == "lls") return uwb::solve::solve_tdoa_linear(pb, o);
  if (solver == "robust") return uwb::solve::solve_tdoa_robust(pb, o);
  return uwb::solve::solve_tdoa(pb, o);  // wls, gn and lm: weighted Gauss-Newton with damping
}

}  // namespace

LocateOutput locate(const uwb::Site& site, const std::vector<uwb::Record>& records,
                    const LocateConfig& cfg, Progress* progress) {
  LocateOutput out;
  std::vector<uwb::RangeRecord> ranges;
  std::vector<uwb::TdoaRecord> diffs;
  for (const auto& r : records) {
    if (const auto* x = std::get_if<uwb::RangeRecord>(&r))
      ranges.push_back(*x);
    else if (const auto* y = std::get_if<uwb::TdoaRecord>(&r))
      diffs.push_back(*y);
    else
      ++out.ignored[std::string(uwb::record_type(r))];
  }

  Options o;
  o.dim = cfg.height ? 2 : cfg.dim;
  o.known_height_m = cfg.height;
  if (auto e = o.validate(); !e.empty()) throw std::invalid_argument("solver options: " + e);
  out.dim = o.dim;

  const uwb::solve::EpochOptions eo{.window_s = cfg.window_s, .repeats = cfg.repeats};
  const auto range_epochs = uwb::solve::group_epochs<uwb::RangeRecord>(ranges, eo);
  const auto diff_epochs = uwb::solve::group_epochs<uwb::TdoaRecord>(diffs, eo);
  out.range_epochs = range_epochs.size();
  out.diff_epochs = diff_epochs.size();
  out.fixes.reserve(range_epochs.size() + diff_epochs.size());
  if (progress) progress->set_total(range_epochs.size() + diff_epochs.size());
  std::size_t done = 0;

  auto anchor_of = [&](const std::string& id) -> const uwb::Anchor& {
    const int k = site.find(id);
    if (k < 0) throw std::invalid_argument("anchor '" + id + "' is not in the site");
    return site.anchors[static_cast<std::size_t>(k)];
  };
  auto emit = [&](const std::string& tag, double t, const Result& res, std::optional<double> pdop) {
    out.fixes.push_back(to_position(tag, t, res, pdop));
    ++out.by_status[out.fixes.back().status];
    if (progress) progress->update(++done);
  };

  std::vector<uwb::solve::RangeObs> obs;
  std::vector<uwb::Vec3> used;
  for (const auto& e : range_epochs) {
    obs.clear();
    used.clear();
    for (std::size_t i : e.indices) {
      const auto& r = ranges[i];
      const auto& an = anchor_of(r.anchor);
      obs.push_back({an.p_world, r.range_m - an.bias_m.value_or(0.0),
                     r.sigma_m.value_or(an.sigma_m.value_or(cfg.sigma_m))});
      if (std::find(used.begin(), used.end(), an.p_world) == used.end()) used.push_back(an.p_world);
    }
    Result res = solve_ranges(obs, o, cfg.solver);
    if (cfg.solver != "robust" && cfg.solver != "lls")  // robust tests its own accepted set
      flag_inconsistent(res, static_cast<int>(obs.size()), o.dim, cfg.consistency_probability);
    std::optional<double> pdop;
    if (uwb::usable(res.status)) {
      const auto d = uwb::solve::range_dop(used, res.p_world, o);
      if (d.status == uwb::SolveStatus::kOk) pdop = d.pdop;
    }
    emit(e.tag, e.t, res, pdop);
  }

  for (const auto& e : diff_epochs) {
    uwb::solve::TdoaProblem pb;
    std::vector<const uwb::Anchor*> local;  // problem index -> site anchor
    auto local_index = [&](const std::string& id) {
      const uwb::Anchor* an = &anchor_of(id);
      const auto it = std::find(local.begin(), local.end(), an);
      if (it != local.end()) return static_cast<int>(it - local.begin());
      local.push_back(an);
      pb.anchors.push_back(an->p_world);
      pb.anchor_sigma_m.push_back(an->sigma_m.value_or(cfg.sigma_m));
      return static_cast<int>(local.size() - 1);
    };
    bool all_sigma = true;
    for (std::size_t i : e.indices) {
      const auto& d = diffs[i];
      const int ia = local_index(d.anchor_a), ib = local_index(d.anchor_b);
      const double bias = local[static_cast<std::size_t>(ib)]->bias_m.value_or(0) -
                          local[static_cast<std::size_t>(ia)]->bias_m.value_or(0);
      pb.pairs.push_back({ia, ib, d.ddiff_m - bias});
      all_sigma = all_sigma && d.sigma_m.has_value();
    }
    if (all_sigma) {
      const auto n = static_cast<Eigen::Index>(pb.pairs.size());
      uwb::MatX c = uwb::MatX::Zero(n, n);
      for (Eigen::Index j = 0; j < n; ++j) c(j, j) = std::pow(*diffs[e.indices[static_cast<std::size_t>(j)]].sigma_m, 2);
      pb.covariance = c;
    }
    Result res = solve_diffs(pb, o, cfg.solver);
    if (cfg.solver != "robust" && cfg.solver != "lls")
      flag_inconsistent(res, static_cast<int>(pb.pairs.size()), o.dim, cfg.consistency_probability);
    std::optional<double> pdop;
    if (uwb::usable(res.status)) {
      const auto d = uwb::solve::tdoa_dop(pb.anchors, res.p_world, o);
      if (d.status == uwb::SolveStatus::kOk) pdop = d.pdop;
    }
    emit(e.tag, e.t, res, pdop);
  }
  if (progress) progress->finish();
  std::stable_sort(out.fixes.begin(), out.fixes.end(),
                   [](const auto& x, const auto& y) { return x.t < y.t; });
  return out;
}

}  // namespace uwbkit
