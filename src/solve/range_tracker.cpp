// Per-epoch range positioning with range-jump and position-jump gates (range_tracker.hpp).
#include "uwb/solve/range_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uwb/solve/solver_kind.hpp"

namespace uwb::solve {

std::string RangeTrackerOptions::validate() const {
  if (std::string e = solve.validate(); !e.empty()) return "solve." + e;
  if (solver == SolverKind::kRobust)
    if (std::string e = robust.validate(); !e.empty()) return "robust." + e;
  if (!(bias.b1 > -1.0) || !std::isfinite(bias.b0_m)) return "bias: b1 must be > -1, b0 finite";
  if (!std::isfinite(sigma.s0_m) || !std::isfinite(sigma.s1) || !(sigma.floor_m > 0))
    return "sigma: s0, s1 finite and floor_m > 0";
  if (!(range_jump_m >= 0)) return "range_jump_m: must be >= 0";
  if (!(position_jump_m >= 0)) return "position_jump_m: must be >= 0";
  if (!(max_speed_mps >= 0)) return "max_speed_mps: must be >= 0";
  if (reopen_after < 1) return "reopen_after: must be >= 1";
  return {};
}

RangeTracker::RangeTracker(Site site, RangeTrackerOptions opts)
    : site_(std::move(site)), opts_(std::move(opts)) {
  if (std::string e = opts_.validate(); !e.empty())
    throw std::invalid_argument("RangeTrackerOptions: " + e);
}

std::optional<TrackerFix> RangeTracker::push(double t, std::span<const RangeRecord> ranges) {
  ++counters_.epochs;
  TrackerFix fix;
  std::vector<RangeObs> obs;
  obs.reserve(ranges.size());
  for (const RangeRecord& r : ranges) {
    ++counters_.ranges;
    const int k = site_.find(r.anchor);
    if (k < 0) {
      ++counters_.ranges_gated;
      fix.range_gated.push_back(r.anchor);
      continue;
    }
    const double rho = opts_.bias.correct(r.range_m);
    if (opts_.range_jump_m > 0) {
      auto it = anchors_.find(r.anchor);
      if (it != anchors_.end()) {
        AnchorState& s = it->second;
        const double limit = opts_.range_jump_m + opts_.max_speed_mps * std::abs(r.t - s.t);
        if (std::abs(rho - s.range_m) > limit) {
          if (++s.rejected < opts_.reopen_after) {
            ++counters_.ranges_gated;
            fix.range_gated.push_back(r.anchor);
            continue;
          }
          ++counters_.range_gate_reopened;
        }
        s = AnchorState{rho, r.t, 0};
      } else {
        anchors_.emplace(r.anchor, AnchorState{rho, r.t, 0});
      }
    }
    RangeObs o;
    o.anchor = site_.anchors[static_cast<std::size_t>(k)].p_world;
    o.range_m = rho;
    o.sigma_m = opts_.sigma(rho);
    obs.push_back(o);
  }

  const Vec3* start = last_p_ ? &*last_p_ : nullptr;
  Result res = solve_ranges(opts_.solver, obs, opts_.solve, opts_.robust, start);
  ++counters_.solve_status[std::string(to_string(res.status))];
  if (res.status != SolveStatus::kOk) return std::nullopt;

  if (opts_.position_jump_m > 0 && last_p_) {
    const double limit = opts_.position_jump_m + opts_.max_speed_mps * std::abs(t - last_t_);
    if ((res.p_world - *last_p_).head<2>().norm() > limit ||
        (opts_.solve.dim == 3 && (res.p_world - *last_p_).norm() > limit)) {
      if (++position_rejected_ < opts_.reopen_after) {
        ++counters_.fixes_gated;
        return std::nullopt;
      }
      ++counters_.position_gate_reopened;
    }
  }
  position_rejected_ = 0;
  last_p_ = res.p_world;
  last_t_ = t;

  PositionRecord& p = fix.position;
  p.t = t;
  p.id = ranges.empty() ? std::string() : ranges.front().tag;
  p.x = res.p_world.x();
  p.y = res.p_world.y();
  p.z = res.p_world.z();
  p.cov = pack_cov(res.cov);
  p.status = std::string(to_string(res.status));
  p.n_used = res.n_used;
  if (opts_.with_dop) {
    std::vector<Vec3> used;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const bool rejected = std::find(res.rejected.begin(), res.rejected.end(),
                                      static_cast<int>(i)) != res.rejected.end();
      if (!rejected) used.push_back(obs[i].anchor);
    }
    fix.dop = range_dop(used, res.p_world, opts_.solve);
    if (fix.dop.status == SolveStatus::kOk) p.pdop = fix.dop.pdop;
  }
  fix.result = std::move(res);
  ++counters_.fixes;
  return fix;
}

std::vector<PositionRecord> track_epochs(RangeTracker& tracker, std::span<const RangeRecord> ranges,
                                         const EpochOptions& epochs, std::vector<double>* epoch_times) {
  std::vector<PositionRecord> out;
  std::vector<RangeRecord> buf;
  if (epoch_times) epoch_times->clear();
  for (const auto& e : group_epochs<RangeRecord>(ranges, epochs)) {
    buf.clear();
    for (std::size_t i : e.indices) buf.push_back(ranges[i]);
    if (auto fix = tracker.push(e.t, buf)) out.push_back(fix->position);
    if (epoch_times) epoch_times->push_back(e.t);
  }
  return out;
}

}  // namespace uwb::solve
