// Constant-velocity track updated by each range (range_track.hpp).
#include "uwb/filter/range_track.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "uwb/filter/extended_kalman_filter.hpp"
#include "uwb/model/constant_velocity.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/solve/multilateration.hpp"

namespace uwb::filter {

template <int D>
typename DelayedRangeMeasurement<D>::Vector DelayedRangeMeasurement<D>::predict(
    const State& x, Jacobian* J_z_x) const {
  Vec3 p(0, 0, height_m);
  p.head<D>() = x.template head<D>() - delay_s * x.template tail<D>();
  Eigen::Matrix<double, 1, 3> J3;
  const double r = model::TwrRange{anchor}.predict(p, J_z_x ? &J3 : nullptr);
  if (J_z_x) {
    J_z_x->template leftCols<D>() = J3.leftCols<D>();
    J_z_x->template rightCols<D>() = -delay_s * J3.leftCols<D>();
  }
  return Vector(r);
}

template struct DelayedRangeMeasurement<2>;
template struct DelayedRangeMeasurement<3>;

std::string RangeTrackOptions::validate() const {
  if (std::string e = solve.validate(); !e.empty()) return "solve." + e;
  if (!(bias.b1 > -1.0) || !std::isfinite(bias.b0_m)) return "bias: b1 must be > -1, b0 finite";
  if (!(range_sigma_m > 0) || !std::isfinite(range_sigma_m)) return "range_sigma_m: must be > 0";
  if (!(q_m2ps3 >= 0) || !std::isfinite(q_m2ps3)) return "q_m2ps3: must be >= 0";
  if (!(initial_speed_sigma_mps > 0)) return "initial_speed_sigma_mps: must be > 0";
  if (!(range_delay_s >= 0) || !std::isfinite(range_delay_s)) return "range_delay_s: must be >= 0";
  if (!(start_window_s > 0)) return "start_window_s: must be > 0";
  if (!(max_gap_s > 0)) return "max_gap_s: must be > 0";
  if (adaptive_window < 0) return "adaptive_window: must be >= 0";
  if (!(adaptive_min_sigma_m > 0) || !std::isfinite(adaptive_min_sigma_m))
    return "adaptive_min_sigma_m: must be > 0";
  if (std::string e = kalman.validate(); !e.empty()) return "kalman." + e;
  return {};
}

// A named namespace, not an anonymous one: Track is a field type of RangeTrack::Impl
// (-Wsubobject-linkage in the unity builds of make test).
namespace range_track_detail {

template <int D>
struct Track {
  using Filter = ExtendedKalmanFilter<2 * D>;
  std::optional<Filter> kf;
  double t_s = 0;          // state time
  double t_accept_s = 0;   // last accepted (or start) time
};

}  // namespace range_track_detail

struct RangeTrack::Impl {
  template <int D>
  using Track = range_track_detail::Track<D>;
  Site site;
  RangeTrackOptions o;
  RangeTrackCounters c;
  struct Latest {
    double t_s = 0;
    double range_m = 0;
  };
  std::map<std::string, Latest, std::less<>> latest;  // corrected, per anchor (for a start)
  std::map<std::string, CovarianceMatching, std::less<>> noise;  // adaptive R, per anchor
  Track<2> t2;
  Track<3> t3;

  CovarianceMatching& noise_of(const std::string& id) {
    auto it = noise.find(id);
    if (it == noise.end()) {
      CovarianceMatching cm;
      cm.r_m2 = o.range_sigma_m * o.range_sigma_m;
      cm.floor_m2 = o.adaptive_min_sigma_m * o.adaptive_min_sigma_m;
      cm.window = o.adaptive_window;
      it = noise.emplace(id, cm).first;
    }
    return it->second;
  }

  template <int D>
  std::optional<PositionRecord> push(Track<D>& tr, const RangeRecord& r, const Vec3& anchor, double rho) {
    using Filter = typename Track<D>::Filter;
    const double h = o.solve.known_height_m.value_or(0.0);
    if (tr.kf && r.t - tr.t_accept_s > o.max_gap_s) tr.kf.reset();
    if (!tr.kf) {
      // Start fix from the latest range of each anchor inside the start window.
      std::vector<solve::RangeObs> obs;
      for (const auto& [id, l] : latest) {
        if (r.t - l.t_s > o.start_window_s) continue;
        solve::RangeObs ob;
        ob.anchor = site.anchors[static_cast<std::size_t>(site.find(id))].p_world;
        ob.range_m = l.range_m;
        ob.sigma_m = o.range_sigma_m;
        obs.push_back(ob);
      }
      const solve::Result res = solve::solve_gauss_newton(obs, o.solve);
      if (res.status != SolveStatus::kOk || !res.cov.allFinite()) {
        ++c.waiting;
        return std::nullopt;
      }
      typename Filter::State x0 = Filter::State::Zero();
      x0.template head<D>() = res.p_world.head<D>();
      typename Filter::Covariance P0 = Filter::Covariance::Zero();
      P0.template topLeftCorner<D, D>() = res.cov.topLeftCorner<D, D>();
      const double sv = o.initial_speed_sigma_mps;
      P0.template bottomRightCorner<D, D>().diagonal().setConstant(sv * sv);
      tr.kf.emplace(x0, P0, o.kalman);
      tr.t_s = tr.t_accept_s = r.t;
      ++c.starts;
    } else {
      const double dt = r.t - tr.t_s;
      if (dt > 0) {
        tr.kf->predict(model::ConstantVelocity<D>{dt, o.q_m2ps3});
        tr.t_s = r.t;
      }
      DelayedRangeMeasurement<D> m;
      m.anchor = anchor;
      CovarianceMatching* cm = o.adaptive_window > 0 ? &noise_of(r.anchor) : nullptr;
      m.sigma_m = cm ? std::sqrt(cm->r_m2) : o.range_sigma_m;
      m.delay_s = o.range_delay_s;
      m.height_m = h;
      const auto u = tr.kf->update(m, rho);
      const UpdateStatus s = u.status;
      if (cm && (s == UpdateStatus::kAccepted || s == UpdateStatus::kGated))
        cm->add(u.innovation(0), u.innovation_cov(0, 0));  // not kReopened: its S is inflated
      if (s == UpdateStatus::kGated) ++c.gated;
      if (s == UpdateStatus::kReopened) ++c.reopened;
      if (applied(s)) {
        ++c.accepted;
        tr.t_accept_s = r.t;
      }
    }
    PositionRecord p;
    p.t = r.t;
    p.id = r.tag;
    const auto& x = tr.kf->state();
    Mat3 cov = Mat3::Zero();
    cov.topLeftCorner<D, D>() = tr.kf->covariance().template topLeftCorner<D, D>();
    p.x = x(0);
    p.y = x(1);
    p.z = D == 3 ? x(D - 1) : h;
    p.cov = pack_cov(cov);
    p.status = "ok";
    p.n_used = 1;
    return p;
  }
};

RangeTrack::RangeTrack(Site site, RangeTrackOptions opts) : impl_(std::make_unique<Impl>()) {
  if (std::string e = opts.validate(); !e.empty())
    throw std::invalid_argument("RangeTrackOptions: " + e);
  impl_->site = std::move(site);
  impl_->o = std::move(opts);
}
RangeTrack::~RangeTrack() = default;
RangeTrack::RangeTrack(RangeTrack&&) noexcept = default;
RangeTrack& RangeTrack::operator=(RangeTrack&&) noexcept = default;

const RangeTrackCounters& RangeTrack::counters() const noexcept { return impl_->c; }

std::optional<PositionRecord> RangeTrack::push(const RangeRecord& r) {
  Impl& m = *impl_;
  ++m.c.ranges;
  const int k = m.site.find(r.anchor);
  if (k < 0 || !std::isfinite(r.range_m) || !std::isfinite(r.t)) {
    ++m.c.unknown;
    return std::nullopt;
  }
  const double rho = m.o.bias.correct(r.range_m);
  m.latest[r.anchor] = Impl::Latest{r.t, rho};
  const Vec3& a = m.site.anchors[static_cast<std::size_t>(k)].p_world;
  return m.o.solve.dim == 3 ? m.push<3>(m.t3, r, a, rho) : m.push<2>(m.t2, r, a, rho);
}

std::vector<PositionRecord> track_ranges(RangeTrack& track, std::span<const RangeRecord> ranges) {
  std::vector<PositionRecord> out;
  out.reserve(ranges.size());
  for (const RangeRecord& r : ranges)
    if (auto p = track.push(r)) out.push_back(std::move(*p));
  return out;
}

}  // namespace uwb::filter
