/// @file dtdoa_uncertainty.hpp
/// The uncertainty of one DTDoA range difference (thesis 2.5.1, eqs. (2.35)-(2.48)), three ways:
///
///  1. `thesis::` - the thesis's variances as printed, (2.35) sigma_beta^2 ... (2.47)
///     sigma_lambda^2, for its own estimator: every rate from two messages (the anchor's from
///     the master's two sync messages (2.35), the tag's from the anchor's two frames Delta_i
///     apart (2.42)). Where the printed formula is ambiguous, dimensionally odd or (by our
///     derivation) wrong, the function says so and says what it computes.
///  2. `dtdoa_difference_variance_m2` - a first-principles first-order propagation for exactly
///     the estimator of DtdoaTag (dtdoa.hpp / src/sync/dtdoa.cpp): anchor TX stamps converted
///     to master time by a least-squares ClockTracker fit of the relayed (master TX, anchor RX)
///     pairs over a window, the tag's rate from a fit of the master's frames over a window, the
///     difference from the tag's two RX stamps, both frames of a pair averaged. Every stamp
///     carries independent jitter sigma_eta of its clock; the difference is written as a linear
///     combination of all those jitters (the same master TX stamp enters the direct term and
///     both fits, so coefficients are summed per stamp before squaring).
///  3. `dtdoa_difference_crlb_m2` - the Cramer-Rao bound of the current cycle's difference from
///     every stamp the tag holds over the window (Table 2.9's "CRLB" row, our definition below).
///
/// Conventions: master time is the reference (v_m = 1, thesis 2.5.2); rates of the other clocks
/// enter the propagation only through ppm-sized factors and are taken as 1 there (a relative
/// error of ~1e-5 on a variance). Pure math: no I/O.
#pragma once

#include <string>

namespace uwb::sync {

/// Inputs of the thesis's model, in seconds and normalised rates (2.31)-(2.33).
///
/// Time origin (the thesis leaves it open): all master times tau^m(.) are counted from the
/// first sync message t_bar, so tau^m(t_bar) = 0, tau^m(t_bar + Delta_{i,m}/2) = sync/2 and
/// tau^m(t_i) = the time from t_bar to the anchor's first frame. Read literally as absolute
/// master clock readings (up to 17 s on a DW1000), (2.37)-(2.45) would grow without bound
/// with the time since power-on, which the thesis's tables do not show.
struct ThesisUncertaintyParams {
  double sigma_eta_master_s = 0.45e-9;  ///< sigma_{eta_m} of (2.31)
  double sigma_eta_anchor_s = 0.45e-9;  ///< sigma_{eta_i} of (2.32)
  double sigma_eta_tag_s = 0.45e-9;     ///< sigma_eta of (2.33)
  double v_master = 1;                  ///< v_m (the reference: 1, thesis 2.5.2)
  double v_anchor = 1;                  ///< v_i
  double v_tag = 1;                     ///< v
  /// Interval between the master's two sync messages in (2.35). The thesis names it
  /// Delta_{i,m}, the same symbol as the protocol interval t_i - t_m of (2.44); in the
  /// simulator's protocol (docs/simulator.md) the master's two frames are Delta_i apart.
  double sync_interval_s = 3e-3;
  double delta_im_s = 3e-3;             ///< Delta_{i,m} = t_i - t_m, protocol interval (2.44)
  double delta_i_s = 1.1e-3;            ///< Delta_i, between an anchor's two frames (2.42)
  double e_im_s = 0;                    ///< e_{i,m} of (2.40) ((1 - v_i) delta_{i,m}: < 1 fs)
};

namespace thesis {

/// Relative rate anchor/master, eq. (2.35): 2 (sigma_i^2 + vbar^2 sigma_m^2) / (v_m Delta)^2,
/// Delta = sync_interval_s, vbar = v_i / v_m. [1]
double sigma_beta2(const ThesisUncertaintyParams& p);

/// Relative offset at master time `tau_m_s` from t_bar, eq. (2.37) AS PRINTED:
/// (1 - 2r) sigma_i^2 + vbar^2 (1 + 2r) sigma_m^2 + tau^2 sigma_beta^2, r = tau / (v_m Delta).
/// [s^2]
double sigma_gamma2(const ThesisUncertaintyParams& p, double tau_m_s);

/// The same, derived from (2.35)/(2.37) to first order: the cross term of eta_i(t_bar) with
/// -beta tau is +r sigma_i^2 (beta grows with -eta_i(t_bar)), so both clocks get
/// (1 + 2r + 2r^2); the printed (1 - 2r) on sigma_i^2 is a sign slip. [s^2]
double sigma_gamma2_derived(const ThesisUncertaintyParams& p, double tau_m_s);

/// Averaged offset, eq. (2.39): sigma_i^2 / 2 + sigma_m^2 / 2 + tau^m(t_bar + Delta/2)^2
/// sigma_beta^2, with tau^m(t_bar + Delta/2) = Delta/2 (origin above). As printed, the
/// correlation of the two offsets through the shared beta is kept only in the last term. [s^2]
double sigma_gamma_bar2(const ThesisUncertaintyParams& p);

/// Anchor time converted to master time at master time `tau_m_s` (from t_bar), eq. (2.40). [s^2]
double sigma_epsilon2(const ThesisUncertaintyParams& p, double tau_m_s);

/// E{eps(t_i) eps(t_i + Delta_i)}, the correlation printed after (2.45), with t_i =
/// `tau_m_s`. It uses sigma_gamma^2(t_bar) (not the averaged gamma_bar of (2.40)) as printed;
/// we evaluate it at tau = 0. [s^2]
double cov_epsilon(const ThesisUncertaintyParams& p, double tau_m_s);

/// Tag rate from the anchor's two frames, eq. (2.42):
/// 2 vbar_m^2 sigma_i^2 / (v_i Delta_i)^2 + 2 sigma_eta^2 / (v_m Delta_i)^2
/// + vbar_m^2 / vbar_{i,m}^2 sigma_beta^2, vbar_m = v / v_m. [1]
double sigma_zeta2(const ThesisUncertaintyParams& p);

/// Protocol-induced interval g*, eq. (2.45) with t_i = Delta_{i,m} after t_bar. The printed
/// "sigma_xi^2(Delta_i)" is read as sigma_zeta^2 of (2.42) (no xi is defined), and
/// "sigma_m^2" as sigma_{eta_m}^2 (the master TX stamp of (2.44)). [s^2]
double sigma_phi2(const ThesisUncertaintyParams& p);

/// Overall DTDoA uncertainty, eq. (2.47): c^2 [2 (1 + (v_m Delta_{i,m} + e) / (v_m Delta_i))
/// sigma_eta^2 + sigma_phi^2]. [m^2]
double sigma_lambda2_m2(const ThesisUncertaintyParams& p);

/// Eq. (2.48) as it should read. As printed, (2.48) puts the measured interval
/// (tau^{i*} - delta_hat)/v_i - tau^{m*} (seconds) next to "1 +", and divides
/// (sigma_eta^2 + sigma_phi^2) by Delta_i: neither is dimensionally consistent. We implement
/// the text's stated intent - (2.47) with v_m = v = 1 and sigma_phi^2 the measured variance
/// of g* - i.e. c^2 [2 (1 + g_s / Delta_i) sigma_eta^2 + sigma_phi2_s2]. [m^2]
double sigma_lambda2_248_m2(const ThesisUncertaintyParams& p, double g_s, double sigma_phi2_s2);

}  // namespace thesis

/// The estimator of DtdoaTag and the protocol it runs on (docs/simulator.md), for the
/// first-principles propagation and the CRLB.
struct DtdoaEstimatorSpec {
  double slot_s = 3e-3;            ///< anchor k sends k * slot_s after the master (Delta_{k,m})
  double pair_gap_s = 1.1e-3;      ///< Delta_i: between a node's two frames (master's too)
  double cycle_s = 18e-3;          ///< cycle length ((n + 1) slot_s by default)
  double anchor_window_s = 0.5;    ///< ClockTrackerOptions::window_s of the anchor-master fit
  double tag_window_s = 0.5;       ///< same, tag-master fit
  bool average_frames = true;      ///< both frames of a pair averaged (DtdoaTag does)
  double sigma_master_s = 0.45e-9; ///< stamp jitter of each clock
  double sigma_anchor_s = 0.45e-9;
  double sigma_tag_s = 0.45e-9;
  /// Empty when valid, otherwise "field: rule".
  std::string validate() const;
};

/// Number of pairs ClockTracker keeps for a window of `window_s` when pairs arrive at the
/// master's two frames of every cycle (0: the last two).
int window_pairs(const DtdoaEstimatorSpec& s, double window_s);

/// Variance [m^2] of the difference d(tag, anchor k) - d(tag, master) DtdoaTag forms for the
/// anchor in slot `k` (>= 1), once both fits are full, to first order in the jitters.
/// Precondition: spec valid, k >= 1.
double dtdoa_difference_variance_m2(const DtdoaEstimatorSpec& spec, int k);

/// CRLB [m^2] of the current cycle's difference for the anchor in slot k from every stamp the
/// tag holds over the longer of the two windows: master TX stamps and anchor RX stamps of the
/// master's frames (relayed), anchor TX stamps, the tag's RX stamps of both. Unknowns: every
/// transmission instant (master time), the anchor's and the tag's offset and rate against the
/// master, and one difference per cycle (the tag's master flight is constant over the window,
/// which the tag's rate fit over the window assumes too). Zero when all sigmas are zero.
/// Precondition: spec valid, k >= 1, sigmas all zero or all positive.
double dtdoa_difference_crlb_m2(const DtdoaEstimatorSpec& spec, int k);

}  // namespace uwb::sync
