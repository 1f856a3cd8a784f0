// The record-to-position processor (locator.hpp: the steps are numbered there).
#include "uwb/solve/locator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uwb/core/chi_square.hpp"
#include "uwb/solve/dop.hpp"

namespace uwb::solve {
namespace {

std::string check_range_model(const model::RangeModel& m) {
  if (!(m.bias.b1 > -1.0) || !std::isfinite(m.bias.b0_m) || !std::isfinite(m.bias.b1))
    return "bias: b1 must be > -1, b0 and b1 finite";
  if (!std::isfinite(m.sigma.s0_m) || !std::isfinite(m.sigma.s1) || !(m.sigma.floor_m > 0))
    return "sigma: s0 and s1 finite, floor_m > 0";
  return {};
}

PositionRecord locator_position(const std::string& tag, double t, const Result& r,
                                std::optional<double> pdop) {
  PositionRecord p;
  p.t = t;
  p.id = tag;
  p.x = r.p_world.x();
  p.y = r.p_world.y();
  p.z = r.p_world.z();
  p.cov = pack_cov(r.cov);
  p.status = std::string(to_string(r.status));
  p.n_used = r.n_used;
  p.pdop = pdop;
  return p;
}

/// Step 5: the chi-square test of a plain solver's fix (issue 22, 6).
void locator_flag_inconsistent(Result& r, int n, int dim, double probability) {
  const int dof = n - dim;
  if (r.status != SolveStatus::kOk || dof <= 0 || probability >= 1) return;
  if (r.cost > chi_square_quantile(probability, dof)) {
    r.status = SolveStatus::kInconsistent;
    r.cov.setZero();
  }
}

}  // namespace

std::string LocatorOptions::validate() const {
  if (std::string e = solve.validate(); !e.empty()) return "solve." + e;
  if (solver == SolverKind::kRobust)
    if (std::string e = robust.validate(); !e.empty()) return "robust." + e;
  if (!(epochs.window_s > kEpochTimeTolerance_s)) return "epochs.window_s: must be > 0";
  if (epochs.sliding) return "epochs.sliding: not supported by the Locator";
  if (std::string e = check_range_model(range_model); !e.empty()) return "range_model." + e;
  for (const auto& [id, m] : anchor_models)
    if (std::string e = check_range_model(m); !e.empty()) return "anchor_models[" + id + "]." + e;
  if (!(consistency_probability > 0 && consistency_probability <= 1))
    return "consistency_probability: must be in (0, 1]";
  return {};
}

struct Locator::Impl {
  Site site;
  LocatorOptions opts;
  std::vector<model::RangeModel> models;  // per site anchor (step 1)
  LocatorCounters counters;
  EpochCutter<RangeRecord> range_cutter;
  EpochCutter<TdoaRecord> diff_cutter;
  std::vector<CutEpoch<RangeRecord>> closed_ranges;
  std::vector<CutEpoch<TdoaRecord>> closed_diffs;
  // Scratch, reused across epochs.
  std::vector<RangeObs> obs;
  std::vector<Vec3> used;

  Impl(Site s, LocatorOptions o)
      : site(std::move(s)), opts(std::move(o)), range_cutter(opts.epochs), diff_cutter(opts.epochs) {
    models.reserve(site.anchors.size());
    for (const Anchor& a : site.anchors) {
      if (const auto it = opts.anchor_models.find(a.id); it != opts.anchor_models.end()) {
        models.push_back(it->second);
        continue;
      }
      model::RangeModel m = opts.range_model;
      if (a.bias_m) m.bias = model::RangeBias{*a.bias_m, 0.0};
      if (a.sigma_m) m.sigma = model::RangeSigma{*a.sigma_m, 0.0, opts.range_model.sigma.floor_m};
      models.push_back(m);
    }
  }

  bool test_consistency() const {
    return opts.solver != SolverKind::kRobust && opts.solver != SolverKind::kLinear;
  }

  PositionRecord emit(const std::string& tag, double t, const Result& res, std::optional<double> pdop) {
    PositionRecord p = locator_position(tag, t, res, pdop);
    ++counters.fixes;
    ++counters.by_status[p.status];
    return p;
  }

  PositionRecord solve_ranges_epoch(const std::string& tag, double t, std::span<const RangeRecord> ranges) {
    ++counters.range_epochs;
    obs.clear();
    used.clear();
    for (const RangeRecord& r : ranges) {
      const int k = site.find(r.anchor);
      if (k < 0) {
        ++counters.unknown_anchor;
        continue;
      }
      const auto i = static_cast<std::size_t>(k);
      const Vec3& p = site.anchors[i].p_world;
      const model::RangeModel::Corrected c = models[i].correct(r.range_m);  // step 2
      obs.push_back({p, c.range_m, r.sigma_m.value_or(c.sigma_m)});
      if (std::find(used.begin(), used.end(), p) == used.end()) used.push_back(p);
    }
    Result res = uwb::solve::solve_ranges(opts.solver, obs, opts.solve, opts.robust);
    if (test_consistency())
      locator_flag_inconsistent(res, static_cast<int>(obs.size()), opts.solve.dim,
                                opts.consistency_probability);
    std::optional<double> pdop;
    if (opts.with_dop && usable(res.status)) {
      const Dop d = range_dop(used, res.p_world, opts.solve);
      if (d.status == SolveStatus::kOk) pdop = d.pdop;
    }
    return emit(tag, t, res, pdop);
  }

  PositionRecord solve_diffs_epoch(const std::string& tag, double t, std::span<const TdoaRecord> diffs) {
    ++counters.diff_epochs;
    TdoaProblem pb;
    std::vector<std::size_t> local;  // problem anchor index -> site anchor index
    auto local_index = [&](std::size_t site_index) {
      const auto it = std::find(local.begin(), local.end(), site_index);
      if (it != local.end()) return static_cast<int>(it - local.begin());
      local.push_back(site_index);
      pb.anchors.push_back(site.anchors[site_index].p_world);
      pb.anchor_sigma_m.push_back(models[site_index].sigma(0.0));  // step 3: TOA noise
      return static_cast<int>(local.size() - 1);
    };
    bool all_sigma = true;
    std::vector<double> sigma_m;
    for (const TdoaRecord& d : diffs) {
      const int ka = site.find(d.anchor_a), kb = site.find(d.anchor_b);
      if (ka < 0 || kb < 0) {
        counters.unknown_anchor += static_cast<std::size_t>(ka < 0) + static_cast<std::size_t>(kb < 0);
        continue;
      }
      const auto sa = static_cast<std::size_t>(ka), sb = static_cast<std::size_t>(kb);
      const int ia = local_index(sa), ib = local_index(sb);
      const double bias = models[sb].bias.b0_m - models[sa].bias.b0_m;
      pb.pairs.push_back({ia, ib, d.ddiff_m - bias});
      all_sigma = all_sigma && d.sigma_m.has_value();
      sigma_m.push_back(d.sigma_m.value_or(0.0));
    }
    if (all_sigma && !pb.pairs.empty()) {
      const auto n = static_cast<Eigen::Index>(pb.pairs.size());
      MatX c = MatX::Zero(n, n);
      for (Eigen::Index j = 0; j < n; ++j) c(j, j) = std::pow(sigma_m[static_cast<std::size_t>(j)], 2);
      pb.covariance = c;
    }
    Result res = solve_differences(opts.solver, pb, opts.solve, opts.robust);
    if (test_consistency())
      locator_flag_inconsistent(res, static_cast<int>(pb.pairs.size()), opts.solve.dim,
                                opts.consistency_probability);
    std::optional<double> pdop;
    if (opts.with_dop && usable(res.status)) {
      const Dop d = tdoa_dop(pb.anchors, res.p_world, opts.solve);
      if (d.status == SolveStatus::kOk) pdop = d.pdop;
    }
    return emit(tag, t, res, pdop);
  }
};

Locator::Locator(Site site, LocatorOptions opts) {
  if (std::string e = opts.validate(); !e.empty())
    throw std::invalid_argument("LocatorOptions: " + e);
  impl_ = std::make_unique<Impl>(std::move(site), std::move(opts));
}

Locator::~Locator() = default;
Locator::Locator(Locator&&) noexcept = default;
Locator& Locator::operator=(Locator&&) noexcept = default;

void Locator::push(const Record& record, std::vector<PositionRecord>& out) {
  Impl& m = *impl_;
  if (const auto* r = std::get_if<RangeRecord>(&record)) {
    m.closed_ranges.clear();
    if (!m.range_cutter.push(*r, m.closed_ranges)) ++m.counters.late;
    for (const auto& e : m.closed_ranges) out.push_back(m.solve_ranges_epoch(e.tag, e.t, e.records));
  } else if (const auto* d = std::get_if<TdoaRecord>(&record)) {
    m.closed_diffs.clear();
    if (!m.diff_cutter.push(*d, m.closed_diffs)) ++m.counters.late;
    for (const auto& e : m.closed_diffs) out.push_back(m.solve_diffs_epoch(e.tag, e.t, e.records));
  } else {
    ++m.counters.ignored[std::string(record_type(record))];
  }
}

void Locator::flush(std::vector<PositionRecord>& out) {
  Impl& m = *impl_;
  m.closed_ranges.clear();
  m.closed_diffs.clear();
  m.range_cutter.flush(m.closed_ranges);
  m.diff_cutter.flush(m.closed_diffs);
  // Both kinds in one opening order (ranges first on a tie, as locate_records sorts them).
  std::size_t i = 0, j = 0;
  while (i < m.closed_ranges.size() || j < m.closed_diffs.size()) {
    const bool take_range =
        j == m.closed_diffs.size() ||
        (i < m.closed_ranges.size() && m.closed_ranges[i].t_open <= m.closed_diffs[j].t_open);
    if (take_range) {
      const auto& e = m.closed_ranges[i++];
      out.push_back(m.solve_ranges_epoch(e.tag, e.t, e.records));
    } else {
      const auto& e = m.closed_diffs[j++];
      out.push_back(m.solve_diffs_epoch(e.tag, e.t, e.records));
    }
  }
}

PositionRecord Locator::solve_epoch(const std::string& tag, double t, std::span<const RangeRecord> ranges) {
  return impl_->solve_ranges_epoch(tag, t, ranges);
}

PositionRecord Locator::solve_epoch(const std::string& tag, double t, std::span<const TdoaRecord> diffs) {
  return impl_->solve_diffs_epoch(tag, t, diffs);
}

const LocatorCounters& Locator::counters() const { return impl_->counters; }
const LocatorOptions& Locator::options() const { return impl_->opts; }
const Site& Locator::site() const { return impl_->site; }

LocateResult locate_records(const Site& site, std::span<const Record> records,
                            const LocatorOptions& opts,
                            const std::function<void(std::size_t, std::size_t)>& progress) {
  Locator loc(site, opts);
  std::vector<RangeRecord> ranges;
  std::vector<TdoaRecord> diffs;
  std::map<std::string, std::size_t> ignored;
  for (const Record& r : records) {
    if (const auto* x = std::get_if<RangeRecord>(&r))
      ranges.push_back(*x);
    else if (const auto* y = std::get_if<TdoaRecord>(&r))
      diffs.push_back(*y);
    else
      ++ignored[std::string(record_type(r))];
  }
  const auto range_epochs = group_epochs<RangeRecord>(ranges, opts.epochs);
  const auto diff_epochs = group_epochs<TdoaRecord>(diffs, opts.epochs);
  const std::size_t total = range_epochs.size() + diff_epochs.size();
  LocateResult out;
  out.fixes.reserve(total);
  std::vector<RangeRecord> rbuf;
  std::vector<TdoaRecord> dbuf;
  for (const Epoch& e : range_epochs) {
    rbuf.clear();
    for (std::size_t i : e.indices) rbuf.push_back(ranges[i]);
    out.fixes.push_back(loc.solve_epoch(e.tag, e.t, rbuf));
    if (progress) progress(out.fixes.size(), total);
  }
  for (const Epoch& e : diff_epochs) {
    dbuf.clear();
    for (std::size_t i : e.indices) dbuf.push_back(diffs[i]);
    out.fixes.push_back(loc.solve_epoch(e.tag, e.t, dbuf));
    if (progress) progress(out.fixes.size(), total);
  }
  std::stable_sort(out.fixes.begin(), out.fixes.end(),
                   [](const auto& x, const auto& y) { return x.t < y.t; });
  out.counters = loc.counters();
  out.counters.ignored = std::move(ignored);
  return out;
}

}  // namespace uwb::solve
