// DTDoA uncertainty (thesis 2.5.1): limits of the thesis's variances and of our propagation,
// sigma^2 scaling, and Monte-Carlo checks - of (2.35)/(2.37) on their own two-message
// estimators, and of the first-principles propagation on synthetic stamps pushed through the
// same arithmetic as DtdoaTag (ClockTracker fits, tick differences) - with fixed, printed seeds.
#include "uwb/sync/dtdoa_uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "seed.hpp"
#include "uwb/core/constants.hpp"
#include "uwb/core/random.hpp"
#include "uwb/sync/clock_tracker.hpp"

namespace {

using uwb::kDwTick_m;
using uwb::kDwTick_s;
using uwb::kDwTickFrequency_hz;
using uwb::kSpeedOfLight_mps;
using uwb::sync::DtdoaEstimatorSpec;
using uwb::sync::ThesisUncertaintyParams;
namespace thesis = uwb::sync::thesis;

ThesisUncertaintyParams params(double sigma) {
  ThesisUncertaintyParams p;
  p.sigma_eta_master_s = p.sigma_eta_anchor_s = p.sigma_eta_tag_s = sigma;
  return p;
}

DtdoaEstimatorSpec spec(double sigma) {
  DtdoaEstimatorSpec s;
  s.sigma_master_s = s.sigma_anchor_s = s.sigma_tag_s = sigma;
  return s;
}

TEST(DtdoaUncertainty, ZeroJitterGivesZero) {
  const ThesisUncertaintyParams p = params(0);
  EXPECT_EQ(thesis::sigma_beta2(p), 0);
  EXPECT_EQ(thesis::sigma_gamma2(p, 1e-3), 0);
  EXPECT_EQ(thesis::sigma_gamma_bar2(p), 0);
  EXPECT_EQ(thesis::sigma_epsilon2(p, 3e-3), 0);
  EXPECT_EQ(thesis::sigma_zeta2(p), 0);
  EXPECT_EQ(thesis::sigma_phi2(p), 0);
  EXPECT_EQ(thesis::sigma_lambda2_m2(p), 0);
  for (int k = 1; k <= 5; ++k) {
    EXPECT_EQ(uwb::sync::dtdoa_difference_variance_m2(spec(0), k), 0);
    EXPECT_EQ(uwb::sync::dtdoa_difference_crlb_m2(spec(0), k), 0);
  }
}

TEST(DtdoaUncertainty, ScalesWithSigmaSquared) {
  const double s1 = 0.45e-9, s2 = 0.9e-9;
  const auto ratio = [](double a, double b) { return b / a; };
  EXPECT_NEAR(ratio(thesis::sigma_lambda2_m2(params(s1)), thesis::sigma_lambda2_m2(params(s2))),
              4.0, 1e-9);
  EXPECT_NEAR(ratio(thesis::sigma_phi2(params(s1)), thesis::sigma_phi2(params(s2))), 4.0, 1e-9);
  for (int k = 1; k <= 5; ++k) {
    EXPECT_NEAR(ratio(uwb::sync::dtdoa_difference_variance_m2(spec(s1), k),
                      uwb::sync::dtdoa_difference_variance_m2(spec(s2), k)),
                4.0, 1e-9);
    EXPECT_NEAR(ratio(uwb::sync::dtdoa_difference_crlb_m2(spec(s1), k),
                      uwb::sync::dtdoa_difference_crlb_m2(spec(s2), k)),
                4.0, 1e-6);
  }
}

TEST(DtdoaUncertainty, WindowMatchesClockTrackerRule) {
  // 0.5 s over an 18 ms cycle, two pairs per cycle: 28 cycles; window 0 keeps the last two.
  EXPECT_EQ(uwb::sync::window_pairs(spec(1e-9), 0.5), 56);
  EXPECT_EQ(uwb::sync::window_pairs(spec(1e-9), 0.0), 2);
}

TEST(DtdoaUncertainty, PropagationIsAboveCrlbAndNearTwoSigmaSquared) {
  // The direct terms alone (two tag RX, anchor TX, master TX per frame, two frames averaged)
  // are 2 sigma^2; the fits add a little; the CRLB uses the fits' predictions instead.
  const double sigma = 0.45e-9, c2s2 = std::pow(kSpeedOfLight_mps * sigma, 2);
  for (int k = 1; k <= 5; ++k) {
    const double v = uwb::sync::dtdoa_difference_variance_m2(spec(sigma), k);
    const double crlb = uwb::sync::dtdoa_difference_crlb_m2(spec(sigma), k);
    std::printf("k=%d propagation %.1f mm, CRLB %.1f mm\n", k, 1e3 * std::sqrt(v),
                1e3 * std::sqrt(crlb));
    EXPECT_GT(v, 2 * c2s2);
    EXPECT_LT(v, 2.5 * c2s2);
    EXPECT_LE(crlb, v);
    EXPECT_GT(crlb, 0.5 * c2s2);
  }
}

TEST(DtdoaUncertainty, ThesisGammaSignAgainstMonteCarlo) {
  // (2.35) and (2.37) on their own estimator: stamps of two master messages Delta apart.
  const std::uint64_t seed = 20251;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  ThesisUncertaintyParams p = params(0.45e-9);
  p.sigma_eta_anchor_s = 0.3e-9;  // different sigmas so the sign of each term shows
  const double delta = p.sync_interval_s, tau = 2.5 * delta, s = 0.45e-9, si = 0.3e-9;
  const int n = 200000;
  double sb = 0, sg = 0;
  for (int i = 0; i < n; ++i) {
    const double m1 = s * rng.normal(), m2 = s * rng.normal();
    const double a1 = si * rng.normal(), a2 = si * rng.normal();
    // true rate 1, offset 0: v* = (delta + a2 - a1) / (delta + m2 - m1)
    const double beta = (delta + a2 - a1) / (delta + m2 - m1) - 1;
    // o* = tau^i*(t_bar) - v* tau^m*(t_bar) with tau^m(t_bar) = -tau (the conversion origin
    // tau after t_bar, so the lever arm is tau as in (2.37)).
    const double gamma = a1 - (1 + beta) * (-tau + m1) - tau;
    sb += beta * beta;
    sg += gamma * gamma;
  }
  sb /= n;
  sg /= n;
  EXPECT_NEAR(sb / thesis::sigma_beta2(p), 1.0, 0.02);
  // Our lever arm is -tau; the printed formula with tau^m(t_bar) = -tau:
  const double derived = thesis::sigma_gamma2_derived(p, -tau);
  const double printed = thesis::sigma_gamma2(p, -tau);
  std::printf("sigma_gamma^2: MC %.4g, derived %.4g, printed %.4g s^2\n", sg, derived, printed);
  EXPECT_NEAR(sg / derived, 1.0, 0.02);
  EXPECT_GT(std::abs(sg / printed - 1.0), 0.05);  // the printed sign slip is visible
}

// A free-running clock: local = o + r t, stamps floor(local * f) + jitter, 40 bits.
struct SynthClock {
  double o, r, sigma;
  double local(double t) const { return o + r * t; }
  double true_of(double l) const { return (l - o) / r; }
  std::int64_t stamp(double t, uwb::Rng& g) const {
    const double x = (local(t) + sigma * g.normal()) * kDwTickFrequency_hz;
    return static_cast<std::int64_t>(std::floor(x)) & ((std::int64_t{1} << 40) - 1);
  }
};

std::int64_t diff40(std::int64_t a, std::int64_t b) {
  constexpr std::int64_t m = std::int64_t{1} << 40;
  std::int64_t d = (a - b) % m;
  if (d < 0) d += m;
  if (d >= m / 2) d -= m;
  return d;
}

TEST(DtdoaUncertainty, PropagationMatchesMonteCarloOfThePipelineArithmetic) {
  const std::uint64_t seed = 4242;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  const DtdoaEstimatorSpec sp = spec(0.45e-9);
  const int n_anchor = 5, trials = 3000;
  const int cycles = static_cast<int>(sp.anchor_window_s / sp.cycle_s) + 4;
  // Flights: master-anchor, tag-master, tag-anchor (metres).
  const double rho_ma[] = {6.063, 11.230, 9.716, 7.484, 4.048};
  const double rho_tm = 7.9, rho_ta[] = {3.1, 4.2, 5.0, 6.7, 5.5};
  std::vector<double> sum(n_anchor, 0), sum2(n_anchor, 0);
  for (int trial = 0; trial < trials; ++trial) {
    const auto ppm = [&] { return 1 + 20e-6 * (rng.uniform() - 0.5); };
    const SynthClock master{0.1 + rng.uniform(), ppm(), sp.sigma_master_s};
    const SynthClock tag{0.1 + rng.uniform(), ppm(), sp.sigma_tag_s};
    std::vector<SynthClock> anchor;
    for (int a = 0; a < n_anchor; ++a) {
      const double offset_s = 0.1 + rng.uniform();
      anchor.push_back({offset_s, ppm(), sp.sigma_anchor_s});
    }
    uwb::sync::ClockTrackerOptions copt;
    copt.window_s = sp.anchor_window_s;
    uwb::sync::ClockTracker tag_ck(copt);
    std::vector<uwb::sync::ClockTracker> anchor_ck(n_anchor, uwb::sync::ClockTracker(copt));
    for (int c = 0; c < cycles; ++c) {
      const double l1 = master.local(0.01) + c * sp.cycle_s;
      std::int64_t X[2], M[2];
      double t_m[2];
      for (int j = 0; j < 2; ++j) {
        t_m[j] = master.true_of(l1 + j * sp.pair_gap_s);
        X[j] = master.stamp(t_m[j], rng);
        M[j] = tag.stamp(t_m[j] + rho_tm / kSpeedOfLight_mps, rng);
        tag_ck.add(X[j], M[j]);
      }
      for (int a = 0; a < n_anchor; ++a) {
        const SynthClock& ac = anchor[static_cast<std::size_t>(a)];
        const double tof = rho_ma[a] / kSpeedOfLight_mps;
        std::int64_t A[2];
        for (int j = 0; j < 2; ++j) A[j] = ac.stamp(t_m[j] + tof, rng);
        for (int j = 0; j < 2; ++j) anchor_ck[static_cast<std::size_t>(a)].add(X[j], A[j]);
        if (c != cycles - 1) continue;
        // The pipeline's difference for this anchor (src/sync/dtdoa.cpp, close()).
        const double l_a = ac.local(t_m[0] + tof) + (a + 1) * sp.slot_s;
        double d = 0;
        for (int j = 0; j < 2; ++j) {
          const double t_a = ac.true_of(l_a + j * sp.pair_gap_s);
          const std::int64_t U = ac.stamp(t_a, rng);
          const std::int64_t W = tag.stamp(t_a + rho_ta[a] / kSpeedOfLight_mps, rng);
          const double d_rx = static_cast<double>(diff40(W, M[j])) / tag_ck.rate();
          const double g = anchor_ck[static_cast<std::size_t>(a)].remote_since(X[j], U) +
                           rho_ma[a] / kSpeedOfLight_mps / kDwTick_s;
          d += 0.5 * (d_rx - g) * kDwTick_m;
        }
        const double err = d - (rho_ta[a] - rho_tm);
        sum[static_cast<std::size_t>(a)] += err;
        sum2[static_cast<std::size_t>(a)] += err * err;
      }
    }
  }
  for (int a = 0; a < n_anchor; ++a) {
    const double mean = sum[static_cast<std::size_t>(a)] / trials;
    const double var = sum2[static_cast<std::size_t>(a)] / trials - mean * mean;
    const double model = uwb::sync::dtdoa_difference_variance_m2(sp, a + 1);
    std::printf("slot %d: MC sigma %.1f mm (mean %.2f mm), propagation %.1f mm\n", a + 1,
                1e3 * std::sqrt(var), 1e3 * mean, 1e3 * std::sqrt(model));
    // Standard error of a variance from 3000 samples: ~2.6 %.
    EXPECT_NEAR(var / model, 1.0, 0.10) << "slot " << a + 1;
    EXPECT_LT(std::abs(mean), 0.02) << "slot " << a + 1;  // unbiased (2 cm ~ 5 sigma/sqrt(n))
  }
}

}  // namespace
