// Constant-velocity track updated by each range (range_track.hpp).
#include "uwb/filter/range_track.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/Dense>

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
  if (!(consider_anchor_sigma_m >= 0) || !std::isfinite(consider_anchor_sigma_m))
    return "consider_anchor_sigma_m: must be >= 0";
  if (!(consider_anchor_tau_s > 0)) return "consider_anchor_tau_s: must be > 0";
  if (!(consider_common_sigma_m >= 0) || !std::isfinite(consider_common_sigma_m))
    return "consider_common_sigma_m: must be >= 0";
  if (!(consider_common_tau_s > 0)) return "consider_common_tau_s: must be > 0";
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

// The Schmidt-Kalman ("consider") form of the same track (range_track.hpp): the state x = [p; v]
// and the covariance of the augmented vector [p; v; b_1 .. b_m; c] (per-anchor range biases,
// then the common one, each present only when its sigma is > 0). The biases are never
// estimated (their gain rows are zero, their mean stays 0), so their block of P stays the
// stationary diag(sigma^2); only their cross-covariance with [p; v] evolves.
template <int D>
struct ConsiderTrack {
  static constexpr int kN = 2 * D;
  Eigen::Matrix<double, kN, 1> x;
  Eigen::MatrixXd P;
  bool on = false;
  int gated_run = 0;
  double t_s = 0;
  double t_accept_s = 0;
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
  range_track_detail::ConsiderTrack<2> c2;
  range_track_detail::ConsiderTrack<3> c3;
  std::optional<GateTable> gates;  // consider form: the filter's chi-square gate

  bool consider() const { return o.consider_anchor_sigma_m > 0 || o.consider_common_sigma_m > 0; }
  int n_anchor_biases() const {
    return o.consider_anchor_sigma_m > 0 ? static_cast<int>(site.anchors.size()) : 0;
  }
  int n_biases() const { return n_anchor_biases() + (o.consider_common_sigma_m > 0 ? 1 : 0); }
  // Row of the bias vector b a range of site anchor k sees: e_k (+ e_c).
  Eigen::RowVectorXd bias_row(int k) const {
    Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(n_biases());
    if (o.consider_anchor_sigma_m > 0) e(k) = 1.0;
    if (o.consider_common_sigma_m > 0) e(n_biases() - 1) = 1.0;
    return e;
  }
  Eigen::VectorXd bias_variances() const {
    Eigen::VectorXd v(n_biases());
    const int m = n_anchor_biases();
    for (int i = 0; i < m; ++i) v(i) = o.consider_anchor_sigma_m * o.consider_anchor_sigma_m;
    if (o.consider_common_sigma_m > 0) v(m) = o.consider_common_sigma_m * o.consider_common_sigma_m;
    return v;
  }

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

  // The (re)start fix: Gauss-Newton on the latest corrected range of each anchor seen within
  // start_window_s of `t`. The ranges used go to `obs`, their site indices to `idx`. Nothing
  // (counted as waiting) until that solve is ok with a finite covariance.
  std::optional<solve::Result> start_fix(double t, std::vector<solve::RangeObs>& obs, std::vector<int>& idx) {
    for (const auto& [id, l] : latest) {
      if (t - l.t_s > o.start_window_s) continue;
      idx.push_back(site.find(id));
      solve::RangeObs ob;
      ob.anchor = site.anchors[static_cast<std::size_t>(idx.back())].p_world;
      ob.range_m = l.range_m;
      ob.sigma_m = o.range_sigma_m;
      obs.push_back(ob);
    }
    solve::Result res = solve::solve_gauss_newton(obs, o.solve);
    if (res.status != SolveStatus::kOk || !res.cov.allFinite()) {
      ++c.waiting;
      return std::nullopt;
    }
    return res;
  }

  template <int D>
  std::optional<PositionRecord> push(Track<D>& tr, const RangeRecord& r, const Vec3& anchor, double rho) {
    using Filter = typename Track<D>::Filter;
    const double h = o.solve.known_height_m.value_or(0.0);
    if (tr.kf && r.t - tr.t_accept_s > o.max_gap_s) tr.kf.reset();
    if (!tr.kf) {
      std::vector<solve::RangeObs> obs;
      std::vector<int> idx;
      const std::optional<solve::Result> fix = start_fix(r.t, obs, idx);
      if (!fix) return std::nullopt;
      const solve::Result& res = *fix;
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
    return record<D>(r, tr.kf->state(), tr.kf->covariance().template topLeftCorner<D, D>());
  }

  template <int D, class X, class C>
  PositionRecord record(const RangeRecord& r, const X& x, const C& cov_d) const {
    const double h = o.solve.known_height_m.value_or(0.0);
    PositionRecord p;
    p.t = r.t;
    p.id = r.tag;
    Mat3 cov = Mat3::Zero();
    cov.topLeftCorner<D, D>() = cov_d;
    p.x = x(0);
    p.y = x(1);
    p.z = D == 3 ? x(D - 1) : h;
    p.cov = pack_cov(cov);
    p.status = "ok";
    p.n_used = 1;
    return p;
  }

  // The consider (Schmidt-Kalman) track: the same start, prediction, gate and re-open rule as
  // push(Track<D>&, ...), with the bias states' covariance in S and in P (range_track.hpp).
  template <int D>
  std::optional<PositionRecord> push(range_track_detail::ConsiderTrack<D>& tr, const RangeRecord& r,
                                     int k, const Vec3& anchor, double rho) {
    constexpr int N = 2 * D;
    const double h = o.solve.known_height_m.value_or(0.0);
    const int nb = n_biases();
    const int n = N + nb;
    if (tr.on && r.t - tr.t_accept_s > o.max_gap_s) tr.on = false;
    if (!tr.on) {
      std::vector<solve::RangeObs> obs;
      std::vector<int> idx;
      const std::optional<solve::Result> fix = start_fix(r.t, obs, idx);
      if (!fix) return std::nullopt;
      const solve::Result& res = *fix;
      // The fix moves with the biases of its ranges: p_hat - p = G b + noise, G = (J^T J)^-1
      // J^T E (equal weights, J the unit vectors at the fix, E the bias rows). P holds the
      // covariance of the error p - p_hat (the innovation is H_x (x - x_hat) + H_b b + eta),
      // so its cross-covariance with b is -G Pbb, and G Pbb G^T adds to the fix's own.
      const Eigen::Index m = static_cast<Eigen::Index>(obs.size());
      Eigen::MatrixXd J(m, D), E(m, nb);
      for (Eigen::Index j = 0; j < m; ++j) {
        const Vec3 d = res.p_world - obs[static_cast<std::size_t>(j)].anchor;
        const double nd = d.norm();
        J.row(j).setZero();
        if (nd > 0) J.row(j) = (d / nd).head<D>().transpose();
        E.row(j) = bias_row(idx[static_cast<std::size_t>(j)]);
      }
      const Eigen::MatrixXd JtJ = J.transpose() * J;
      const Eigen::LDLT<Eigen::MatrixXd> f(JtJ);
      Eigen::MatrixXd G = f.solve(J.transpose() * E);
      if (!G.allFinite()) G.setZero();
      const Eigen::VectorXd vb = bias_variances();
      tr.x.setZero();
      tr.x.template head<D>() = res.p_world.head<D>();
      tr.P = Eigen::MatrixXd::Zero(n, n);
      tr.P.topLeftCorner(D, D) = res.cov.topLeftCorner<D, D>() + G * vb.asDiagonal() * G.transpose();
      const double sv = o.initial_speed_sigma_mps;
      tr.P.block(D, D, D, D).diagonal().setConstant(sv * sv);
      tr.P.block(0, N, D, nb) = -G * vb.asDiagonal();
      tr.P.block(N, 0, nb, D) = tr.P.block(0, N, D, nb).transpose();
      tr.P.bottomRightCorner(nb, nb) = vb.asDiagonal();
      tr.on = true;
      tr.gated_run = 0;
      tr.t_s = tr.t_accept_s = r.t;
      ++c.starts;
      return record<D>(r, tr.x, tr.P.topLeftCorner(D, D));
    }
    const double dt = r.t - tr.t_s;
    if (dt > 0) {
      // [p v] by the constant-velocity model, each bias by its first-order Gauss-Markov
      // process b <- phi b + w, phi = exp(-dt / tau), Var w = sigma^2 (1 - phi^2).
      const model::ConstantVelocity<D> cv{dt, o.q_m2ps3};
      Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
      Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
      F.topLeftCorner(N, N) = cv.transition();
      Q.topLeftCorner(N, N) = cv.noise();
      const Eigen::VectorXd vb = bias_variances();
      const int ma = n_anchor_biases();
      for (int i = 0; i < nb; ++i) {
        const double tau = i < ma ? o.consider_anchor_tau_s : o.consider_common_tau_s;
        const double phi = std::exp(-dt / tau);  // tau = inf: phi = 1, a random constant
        F(N + i, N + i) = phi;
        Q(N + i, N + i) = vb(i) * (1 - phi * phi);
      }
      tr.x = cv.predict(tr.x);
      Eigen::MatrixXd P = F * tr.P * F.transpose() + Q;
      tr.P = 0.5 * (P + P.transpose());
      tr.t_s = r.t;
    }
    DelayedRangeMeasurement<D> meas;
    meas.anchor = anchor;
    CovarianceMatching* cm = o.adaptive_window > 0 ? &noise_of(r.anchor) : nullptr;
    meas.sigma_m = cm ? std::sqrt(cm->r_m2) : o.range_sigma_m;
    meas.delay_s = o.range_delay_s;
    meas.height_m = h;
    typename DelayedRangeMeasurement<D>::Jacobian Hx;
    const double zhat = meas.predict(tr.x, &Hx)(0);
    const double R = meas.noise()(0, 0);
    const double y = rho - zhat;
    Eigen::RowVectorXd H(n);
    H.head(N) = Hx;
    H.tail(nb) = bias_row(k);
    if (!std::isfinite(y) || !H.allFinite()) return record<D>(r, tr.x, tr.P.topLeftCorner(D, D));
    Eigen::VectorXd PHt = tr.P * H.transpose();
    double S = H.dot(PHt) + R;
    if (!(S > 0) || !std::isfinite(S)) return record<D>(r, tr.x, tr.P.topLeftCorner(D, D));
    const KalmanOptions& ko = o.kalman;
    double d2 = y * y / S;
    UpdateStatus st = UpdateStatus::kAccepted;
    const double S0 = S;
    if (ko.gate.enabled) {
      if (!gates) gates.emplace(ko.gate.probability);
      const double g = (*gates)(1);
      if (d2 > g) {
        ++tr.gated_run;
        if (tr.gated_run < ko.gate.reopen_after) {
          st = UpdateStatus::kGated;
        } else {
          // Re-open: scale the [p v] block by alpha (T P T with T = diag(sqrt(alpha) I, I)),
          // the smallest power of reopen_inflation that lets y through (gating.hpp).
          const double a = Hx.dot(tr.P.topLeftCorner(N, N) * Hx.transpose());
          const double cr = Hx.dot(tr.P.topRightCorner(N, nb) * H.tail(nb).transpose());
          const double bb = H.tail(nb).dot(tr.P.bottomRightCorner(nb, nb) * H.tail(nb).transpose());
          const auto s_of = [&](double al) { return al * a + 2 * std::sqrt(al) * cr + bb + R; };
          double alpha = ko.gate.reopen_inflation;
          while (y * y / s_of(alpha) > g && alpha * ko.gate.reopen_inflation <= ko.gate.max_inflation)
            alpha *= ko.gate.reopen_inflation;
          const double sa = std::sqrt(alpha);
          tr.P.topLeftCorner(N, N) *= alpha;
          tr.P.topRightCorner(N, nb) *= sa;
          tr.P.bottomLeftCorner(nb, N) *= sa;
          PHt = tr.P * H.transpose();
          S = H.dot(PHt) + R;
          st = UpdateStatus::kReopened;
        }
      }
    }
    if (cm && (st == UpdateStatus::kAccepted || st == UpdateStatus::kGated)) cm->add(y, S0);
    if (st == UpdateStatus::kGated) {
      ++c.gated;
      return record<D>(r, tr.x, tr.P.topLeftCorner(D, D));
    }
    if (st == UpdateStatus::kReopened) ++c.reopened;
    tr.gated_run = 0;
    // Schmidt gain: the optimal gain of [p v], zero rows for the biases; Joseph form, which
    // holds for any gain: P <- (I - K H) P (I - K H)^T + K R K^T.
    Eigen::VectorXd K = PHt / S;
    K.tail(nb).setZero();
    tr.x += K.head(N) * y;
    const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) - K * H;
    Eigen::MatrixXd P = A * tr.P * A.transpose() + R * K * K.transpose();
    tr.P = 0.5 * (P + P.transpose());
    ++c.accepted;
    tr.t_accept_s = r.t;
    return record<D>(r, tr.x, tr.P.topLeftCorner(D, D));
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
  if (m.consider())
    return m.o.solve.dim == 3 ? m.push<3>(m.c3, r, k, a, rho) : m.push<2>(m.c2, r, k, a, rho);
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
