// DTDoA uncertainty (thesis 2.5.1, eqs. (2.35)-(2.48)): the thesis's variances as printed, a
// first-order propagation for DtdoaTag's estimator, and the CRLB of one cycle's difference.
// The ambiguities of the printed model and how each is read are documented in the header.
#include "uwb/sync/dtdoa_uncertainty.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/core/constants.hpp"

namespace uwb::sync {

namespace thesis {

namespace {
double sq(double x) { return x * x; }
double vbar_im(const ThesisUncertaintyParams& p) { return p.v_anchor / p.v_master; }
double vbar_m(const ThesisUncertaintyParams& p) { return p.v_tag / p.v_master; }
}  // namespace

double sigma_beta2(const ThesisUncertaintyParams& p) {
  // (2.35): the rate from two messages sync_interval_s apart, two stamps on each clock.
  return 2.0 / sq(p.v_master * p.sync_interval_s) *
         (sq(p.sigma_eta_anchor_s) + sq(vbar_im(p)) * sq(p.sigma_eta_master_s));
}

double sigma_gamma2(const ThesisUncertaintyParams& p, double tau_m_s) {
  const double r = tau_m_s / (p.v_master * p.sync_interval_s);
  return (1 - 2 * r) * sq(p.sigma_eta_anchor_s) +
         sq(vbar_im(p)) * (1 + 2 * r) * sq(p.sigma_eta_master_s) + sq(tau_m_s) * sigma_beta2(p);
}

double sigma_gamma2_derived(const ThesisUncertaintyParams& p, double tau_m_s) {
  const double r = tau_m_s / (p.v_master * p.sync_interval_s);
  return (1 + 2 * r) * (sq(p.sigma_eta_anchor_s) + sq(vbar_im(p)) * sq(p.sigma_eta_master_s)) +
         sq(tau_m_s) * sigma_beta2(p);
}

double sigma_gamma_bar2(const ThesisUncertaintyParams& p) {
  // (2.39), tau^m(t_bar + Delta/2) = Delta/2 with the origin at t_bar.
  return sq(p.sigma_eta_anchor_s) / 2 + sq(p.sigma_eta_master_s) / 2 +
         sq(p.sync_interval_s / 2) * sigma_beta2(p);
}

double sigma_epsilon2(const ThesisUncertaintyParams& p, double tau_m_s) {
  // (2.40); the bracket's second term carries tau^m(t_bar) = 0.
  const double v2 = sq(vbar_im(p));
  const double tau_bar = 0;
  const double a = tau_m_s + p.e_im_s;
  return sq(p.sigma_eta_anchor_s) / v2 + sigma_gamma_bar2(p) / v2 +
         (sq(a) / v2 - 2 * a / v2 * tau_bar) * sigma_beta2(p);
}

double cov_epsilon(const ThesisUncertaintyParams& p, double tau_m_s) {
  // The correlation printed after (2.45), tau^m(t_i + Delta_i) = tau_m_s + Delta_i.
  const double v2 = sq(vbar_im(p));
  const double t1 = tau_m_s, t2 = tau_m_s + p.delta_i_s;
  return (t1 + p.e_im_s) * t2 / v2 * sigma_beta2(p) + sigma_gamma2(p, 0) / v2 -
         (t1 + t2 + 2 * p.e_im_s) / v2 * (p.sync_interval_s / 2) * sigma_beta2(p);
}

double sigma_zeta2(const ThesisUncertaintyParams& p) {
  // (2.42); the last term's printed v_{i,m} read as vbar_{i,m} (v_{i,m} is not defined).
  return 2 * sq(vbar_m(p)) / sq(p.v_anchor * p.delta_i_s) * sq(p.sigma_eta_anchor_s) +
         2 / sq(p.v_master * p.delta_i_s) * sq(p.sigma_eta_tag_s) +
         sq(vbar_m(p)) / sq(vbar_im(p)) * sigma_beta2(p);
}

double sigma_phi2(const ThesisUncertaintyParams& p) {
  // (2.45) at t_i = Delta_{i,m} after t_bar.
  const double ti = p.delta_im_s;
  const double lever = p.v_master * p.delta_im_s + p.e_im_s;
  const double eps2 = sigma_epsilon2(p, ti);
  return sq(vbar_m(p)) * (eps2 + sq(p.sigma_eta_master_s)) + sq(lever) * sigma_zeta2(p) +
         2 * sq(vbar_m(p)) / (p.v_master * p.delta_i_s) * lever * (eps2 - cov_epsilon(p, ti));
}

double sigma_lambda2_m2(const ThesisUncertaintyParams& p) {
  // (2.47).
  const double ratio = (p.v_master * p.delta_im_s + p.e_im_s) / (p.v_master * p.delta_i_s);
  return sq(kSpeedOfLight_mps) * (2 * (1 + ratio) * sq(p.sigma_eta_tag_s) + sigma_phi2(p));
}

double sigma_lambda2_248_m2(const ThesisUncertaintyParams& p, double g_s, double sigma_phi2_s2) {
  return sq(kSpeedOfLight_mps) *
         (2 * (1 + g_s / p.delta_i_s) * sq(p.sigma_eta_tag_s) + sigma_phi2_s2);
}

}  // namespace thesis

std::string DtdoaEstimatorSpec::validate() const {
  if (!(slot_s > 0)) return "slot_s: must be > 0";
  if (!(pair_gap_s > 0) || !(pair_gap_s < slot_s)) return "pair_gap_s: must be in (0, slot_s)";
  if (!(cycle_s >= 2 * slot_s)) return "cycle_s: must be >= 2 slot_s (master + one anchor)";
  if (!(anchor_window_s >= 0)) return "anchor_window_s: must be >= 0";
  if (!(tag_window_s >= 0)) return "tag_window_s: must be >= 0";
  if (!(sigma_master_s >= 0) || !(sigma_anchor_s >= 0) || !(sigma_tag_s >= 0))
    return "sigma_*_s: must be >= 0";
  return "";
}

namespace {

// Master times of the pairs a ClockTracker holds after the current cycle's two master frames
// (cycle 0 at 0 and pair_gap_s), cycles going back at -cycle_s: the tracker's own window rule
// (drop the oldest while more than two remain and the span exceeds window_s; window 0 keeps
// two). Returned oldest first, with their cycle index (<= 0) and frame (0, 1).
struct PairTime {
  int cycle, frame;
  double t;
};

std::vector<PairTime> window(const DtdoaEstimatorSpec& s, double window_s) {
  const int cycles = static_cast<int>(std::ceil(window_s / s.cycle_s)) + 2;
  std::vector<PairTime> w;
  for (int c = -cycles; c <= 0; ++c)
    for (int j = 0; j < 2; ++j) w.push_back({c, j, c * s.cycle_s + j * s.pair_gap_s});
  std::size_t front = 0;
  while (w.size() - front > 2 && (window_s <= 0 || w.back().t - w[front].t > window_s)) ++front;
  return {w.begin() + static_cast<std::ptrdiff_t>(front), w.end()};
}

// Noise sources, one per stamp: master TX (X), anchor RX of the master's frame (A), anchor TX
// (U), tag RX of the master's frame (M), tag RX of the anchor's frame (W).
enum Kind { kX, kA, kU, kM, kW };

// d(fitted local)/d(noise of pair p) terms of an LS line through the window, evaluated at t:
// 1/N + (x_p - mean)(t - mean)/Sxx (prediction weight), and (x_p - mean)/Sxx (slope weight).
struct LineWeights {
  double mean = 0, sxx = 0;
  double n = 0;
};
LineWeights line(const std::vector<PairTime>& w) {
  LineWeights L;
  L.n = static_cast<double>(w.size());
  for (const auto& p : w) L.mean += p.t;
  L.mean /= L.n;
  for (const auto& p : w) L.sxx += (p.t - L.mean) * (p.t - L.mean);
  return L;
}

}  // namespace

int window_pairs(const DtdoaEstimatorSpec& s, double window_s) {
  return static_cast<int>(window(s, window_s).size());
}

double dtdoa_difference_variance_m2(const DtdoaEstimatorSpec& s, int k) {
  UWB_CHECK(s.validate().empty(), s.validate().c_str());
  UWB_CHECK(k >= 1, "slot k must be >= 1");
  const auto wa = window(s, s.anchor_window_s);
  const auto wt = window(s, s.tag_window_s);
  const LineWeights la = line(wa), lt = line(wt);
  std::map<std::tuple<int, int, int>, double> coef;  // (kind, cycle, frame) -> coefficient
  const auto add = [&](Kind kind, int c, int j, double v) { coef[{kind, c, j}] += v; };
  const int parts = s.average_frames ? 2 : 1;
  const double w = 1.0 / parts;
  for (int j = 0; j < parts; ++j) {
    // D_j = (W - M)/v_tag - (fit_a^-1(U) + tof - X), linearised (rates 1):
    //     = w - m - I dv_tag - u + dalpha + dbeta (t_A - mean_a) + x.
    const double t_a = k * s.slot_s + j * s.pair_gap_s;  // anchor TX, master time
    const double interval = k * s.slot_s;                // tag RX interval, anchor - master
    add(kW, 0, j, w);
    add(kM, 0, j, -w);
    add(kU, 0, j, -w);
    add(kX, 0, j, w);
    // Anchor fit: local = offset + rate remote, residual noise n_p = a_p - x_p; the converted
    // time moves by -(prediction error at t_A), which D carries with a plus sign.
    for (const auto& p : wa) {
      const double g = 1 / la.n + (p.t - la.mean) * (t_a - la.mean) / la.sxx;
      add(kA, p.cycle, p.frame, w * g);
      add(kX, p.cycle, p.frame, -w * g);
    }
    // Tag fit: slope error dv from n'_p = m_p - x_p, D carries -interval dv.
    for (const auto& p : wt) {
      const double g = -interval * (p.t - lt.mean) / lt.sxx;
      add(kM, p.cycle, p.frame, w * g);
      add(kX, p.cycle, p.frame, -w * g);
    }
  }
  const double sig2[] = {s.sigma_master_s * s.sigma_master_s, s.sigma_anchor_s * s.sigma_anchor_s,
                         s.sigma_anchor_s * s.sigma_anchor_s, s.sigma_tag_s * s.sigma_tag_s,
                         s.sigma_tag_s * s.sigma_tag_s};
  double var_s2 = 0;
  for (const auto& [key, v] : coef) var_s2 += v * v * sig2[std::get<0>(key)];
  return var_s2 * kSpeedOfLight_mps * kSpeedOfLight_mps;
}

double dtdoa_difference_crlb_m2(const DtdoaEstimatorSpec& s, int k) {
  UWB_CHECK(s.validate().empty(), s.validate().c_str());
  UWB_CHECK(k >= 1, "slot k must be >= 1");
  const double sm = s.sigma_master_s, sa = s.sigma_anchor_s, st = s.sigma_tag_s;
  if (sm == 0 && sa == 0 && st == 0) return 0;
  UWB_CHECK(sm > 0 && sa > 0 && st > 0, "CRLB needs all sigmas zero or all positive");
  // Cycles covered by the longer window.
  const auto wa = window(s, s.anchor_window_s), wt = window(s, s.tag_window_s);
  const int c_min = std::min(wa.front().cycle, wt.front().cycle);
  const int ncyc = 1 - c_min;
  // Unknowns: o_A, r_A, o_T, r_T (offsets in ns, rates in ppb so a column is time in s), then
  // per cycle t_M0, t_M1, t_A0, t_A1, d (ns). Observations in ns, weights 1/sigma^2 (ns^-2).
  const int n = 4 + 5 * ncyc;
  Eigen::MatrixXd fisher = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd h(n);
  const auto observe = [&](double sigma_s, auto&& fill) {
    h.setZero();
    fill();
    const double s_ns = sigma_s * 1e9;
    fisher.noalias() += h * h.transpose() / (s_ns * s_ns);
  };
  for (int ci = 0; ci < ncyc; ++ci) {
    const int c = c_min + ci;
    const int base = 4 + 5 * ci;
    for (int j = 0; j < 2; ++j) {
      const double tm = c * s.cycle_s + j * s.pair_gap_s;
      const double ta = tm + k * s.slot_s;
      const int im = base + j, ia = base + 2 + j, id = base + 4;
      observe(sm, [&] { h(im) = 1; });                                   // master TX stamp
      observe(sa, [&] { h(0) = 1; h(1) = tm; h(im) = 1; });              // anchor RX (relayed)
      observe(sa, [&] { h(0) = 1; h(1) = ta; h(ia) = 1; });              // anchor TX stamp
      observe(st, [&] { h(2) = 1; h(3) = tm; h(im) = 1; });              // tag RX, master frame
      observe(st, [&] { h(2) = 1; h(3) = ta; h(ia) = 1; h(id) = 1; });   // tag RX, anchor frame
    }
  }
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  const int id_now = 4 + 5 * (ncyc - 1) + 4;
  e(id_now) = 1;
  const Eigen::VectorXd x = fisher.ldlt().solve(e);
  const double var_ns2 = x(id_now);
  return var_ns2 * 1e-18 * kSpeedOfLight_mps * kSpeedOfLight_mps;
}

}  // namespace uwb::sync
