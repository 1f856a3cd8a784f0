// Synthetic CIRs (thesis eq. (2.16)): each path's tap, amplitude and phase derived by hand for
// noise-free geometries, the alignment to fp_index and the first-path error, window mode,
// validation, determinism, and a Monte-Carlo check of the noise level with a printed seed.
#include "uwb/sim/cir.hpp"

#include <gtest/gtest.h>

#include "seed.hpp"
#include "messages.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include "uwb/core/constants.hpp"

namespace uwb::sim {
namespace {

constexpr double kC = kSpeedOfLight_mps;
constexpr double kRelTol = 1e-9;

// Walls so far away that their reflections fall thousands of taps past the accumulator.
const Box kOpen{Vec3(-1e4, -1e4, -1e4), Vec3(1e4, 1e4, 1e4)};

CirParams noise_free() {
  CirParams p;
  p.noise_sigma = 0;
  return p;
}

std::complex<double> tap(const CirRecord& r, int k) { return {r.re.at(k), r.im.at(k)}; }

double mag(const CirRecord& r, int k) { return std::abs(tap(r, k)); }

// Index of the largest |h| in [lo, hi).
int argmax(const CirRecord& r, int lo, int hi) {
  int best = lo;
  for (int k = lo; k < hi; ++k)
    if (mag(r, k) > mag(r, best)) best = k;
  return best;
}

// Expected phase of a path of length d, wrapped to (-pi, pi].
double path_phase(const CirParams& p, double d) {
  return std::remainder(-2.0 * std::numbers::pi * p.carrier_hz * d / kC, 2.0 * std::numbers::pi);
}

double phase_diff(double a, double b) { return std::remainder(a - b, 2.0 * std::numbers::pi); }


CirRecord run(const CirParams& p, const Vec3& tx, const Vec3& rx, const Box& room = kOpen,
              const std::vector<Vec3>& scatterers = {}, double fp_error_m = 0,
              std::uint64_t seed = 1) {
  Rng rng(seed);
  return synthesize_cir(p, tx, rx, room, scatterers, fp_error_m, rng);
}

// Direct path only, 5 m: the peak is at fp_index_nominal = 745 with |a| = 1e4 / 5 and phase
// -2 pi f_c d / c; fp_index and rxpacc are reported from the parameters.
TEST(Cir, DirectPathPeakAmplitudeAndPhase) {
  const CirParams p = noise_free();
  const Vec3 tx(0, 0, 1), rx(3, 4, 1);  // d = 5 m
  const CirRecord r = run(p, tx, rx);
  ASSERT_EQ(r.re.size(), 1016u);
  ASSERT_EQ(r.im.size(), 1016u);
  EXPECT_TRUE(r.mag.empty());
  EXPECT_EQ(r.fp_index, 745.0);
  ASSERT_TRUE(r.rxpacc.has_value());
  EXPECT_EQ(*r.rxpacc, 120);
  EXPECT_EQ(argmax(r, 0, 1016), 745);
  EXPECT_NEAR(mag(r, 745), 1e4 / 5.0, 1e4 / 5.0 * kRelTol);
  EXPECT_NEAR(phase_diff(std::arg(tap(r, 745)), path_phase(p, 5.0)), 0.0, 1e-9);
  // Pulse shape: |p| = 1/2 at half the power FWHM times sqrt 2 (p = exp(-2 ln2 t^2 / w^2)), so
  // one tap (1.0016 ns) away from the centre with w = 1 ns: exp(-2 ln2 1.0016^2).
  const double one_tap = std::exp(-2.0 * std::numbers::ln2 * 1.0016 * 1.0016);
  EXPECT_NEAR(mag(r, 744) / mag(r, 745), one_tap, 1e-12);
  EXPECT_NEAR(mag(r, 746) / mag(r, 745), one_tap, 1e-12);
  // Far from the pulse there is nothing.
  EXPECT_EQ(mag(r, 700), 0.0);
  EXPECT_EQ(mag(r, 800), 0.0);
}

TEST(Cir, AmplitudeFallsAsOneOverDistance) {
  const CirParams p = noise_free();
  for (double d : {1.0, 2.0, 4.0, 8.0, 30.0}) {
    const CirRecord r = run(p, Vec3(0, 0, 0), Vec3(d, 0, 0));
    EXPECT_NEAR(mag(r, 745) * d, 1e4, 1e4 * kRelTol) << "d = " << d;
  }
  // A tag on the anchor is clamped at the near-field floor (0.1 m), not infinite.
  const CirRecord on = run(p, Vec3(1, 1, 1), Vec3(1, 1, 1));
  EXPECT_NEAR(mag(on, 745), 1e4 / 0.1, 1e4 / 0.1 * kRelTol);
}

// Floor reflection only (the other walls far away): tx and rx 1 m above the floor, 6 m apart.
// The image of tx is 1 m below the floor; d_refl = sqrt(36 + 4). The tap spacing is chosen so
// the reflection lands exactly 20 taps after the direct path.
TEST(Cir, WallReflectionAtImageDelay) {
  CirParams p = noise_free();
  const Vec3 tx(0, 0, 1), rx(6, 0, 1);
  const double d0 = 6.0, d_refl = std::sqrt(40.0);
  p.tap_s = (d_refl - d0) / (kC * 20);
  p.pulse_width_s = 2 * p.tap_s;  // keep the pulses' overlap negligible at 20 taps
  const Box room{Vec3(-1e4, -1e4, 0), Vec3(1e4, 1e4, 1e4)};
  const CirRecord r = run(p, tx, rx, room);
  EXPECT_NEAR(mag(r, 745), 1e4 / d0, 1e4 / d0 * kRelTol);
  EXPECT_EQ(argmax(r, 755, 1016), 765);
  EXPECT_NEAR(mag(r, 765), 0.4 * 1e4 / d_refl, 0.4 * 1e4 / d_refl * kRelTol);
  EXPECT_NEAR(phase_diff(std::arg(tap(r, 765)), path_phase(p, d_refl)), 0.0, 1e-9);

  // Without walls the reflection is gone.
  CirParams no_walls = p;
  no_walls.wall_reflection = 0;
  EXPECT_LT(mag(run(no_walls, tx, rx, room), 765), 1e-6);

  // A room box 4 x 4 x 3 m: six reflections, each at its image distance (brute force sum).
  CirParams q = noise_free();
  const Box box{Vec3(0, 0, 0), Vec3(4, 4, 3)};
  const Vec3 a(1, 1.5, 2), b(3, 2, 1);
  std::vector<double> lengths = {(a - b).norm()};
  for (int axis = 0; axis < 3; ++axis)
    for (double face : {box.min[axis], box.max[axis]}) {
      Vec3 image = a;
      image[axis] = 2 * face - a[axis];
      lengths.push_back((image - b).norm());
    }
  const CirRecord rb = run(q, a, b, box);
  const double tap_m = kC * q.tap_s, w_taps = q.pulse_width_s / q.tap_s;
  for (int k = 700; k < 900; ++k) {
    std::complex<double> expected = 0;
    for (std::size_t i = 0; i < lengths.size(); ++i) {
      const double amp = (i == 0 ? 1.0 : q.wall_reflection) * 1e4 / lengths[i];
      const double dk = k - (745 + (lengths[i] - lengths[0]) / tap_m);
      expected += std::polar(amp, path_phase(q, lengths[i])) *
                  std::exp(-2 * std::numbers::ln2 * dk * dk / (w_taps * w_taps));
    }
    ASSERT_NEAR(std::abs(tap(rb, k) - expected), 0.0, 1e-9 * 1e4) << "tap " << k;
  }
}

// A person at s: the echo arrives (d1 + d2 - d0) / (c tap) after the direct path with amplitude
// A sqrt(rcs) / (sqrt(4 pi) d1 d2) (bistatic radar equation over Friis).
TEST(Cir, ScattererEchoAtBistaticExcessDelay) {
  CirParams p = noise_free();
  p.wall_reflection = 0;
  const Vec3 tx(0, 0, 1), rx(8, 0, 1), s(4, 3, 1);
  const double d0 = 8.0, d1 = 5.0, d2 = 5.0;
  p.tap_s = (d1 + d2 - d0) / (kC * 30);
  p.pulse_width_s = 2 * p.tap_s;
  const CirRecord r = run(p, tx, rx, kOpen, {s});
  EXPECT_EQ(argmax(r, 755, 1016), 775);
  const double expected = 1e4 * std::sqrt(0.5) / (std::sqrt(4 * std::numbers::pi) * d1 * d2);
  EXPECT_NEAR(mag(r, 775), expected, expected * kRelTol);
  EXPECT_NEAR(phase_diff(std::arg(tap(r, 775)), path_phase(p, d1 + d2)), 0.0, 1e-9);
  // The echo scales with sqrt(rcs), and disappears at rcs = 0.
  p.scatterer_rcs_m2 = 2.0;
  EXPECT_NEAR(mag(run(p, tx, rx, kOpen, {s}), 775), 2 * expected, 2 * expected * kRelTol);
  p.scatterer_rcs_m2 = 0;
  EXPECT_LT(mag(run(p, tx, rx, kOpen, {s}), 775), 1e-6);
}

// The receiver's first-path error moves the response against the reported fp_index: a late
// detection (fp_error_m > 0, channel.hpp's sign) leaves the true direct path before fp_index.
TEST(Cir, FirstPathErrorShiftsTheResponse) {
  const CirParams p = noise_free();
  const double tap_m = kC * p.tap_s;
  const Vec3 tx(0, 0, 0), rx(10, 0, 0);
  const CirRecord late = run(p, tx, rx, kOpen, {}, 3 * tap_m);
  EXPECT_EQ(late.fp_index, 745.0);
  EXPECT_EQ(argmax(late, 0, 1016), 742);
  EXPECT_NEAR(mag(late, 742), 1e3, 1e3 * kRelTol);
  const CirRecord early = run(p, tx, rx, kOpen, {}, -7 * tap_m);
  EXPECT_EQ(argmax(early, 0, 1016), 752);
  // A fractional shift: half a tap puts two equal taps around the path.
  const CirRecord half = run(p, tx, rx, kOpen, {}, 0.5 * tap_m);
  EXPECT_NEAR(mag(half, 744), mag(half, 745), 1e-9);
  // A first-path detector run on the CIR recovers the error: (fp_index - k_0) tap = error.
  EXPECT_NEAR((late.fp_index - argmax(late, 0, 1016)) * tap_m, 3 * tap_m, 1e-12);
}

// Window mode: `window` taps from fp - 5; fp_index relative to the window start; the contents
// are the corresponding slice of the full accumulator.
TEST(Cir, WindowModeLengthAndFpIndex) {
  CirParams full = noise_free();
  const Vec3 tx(0.5, 0.5, 1.2), rx(3.0, 2.5, 1.8);
  const Box room{Vec3(0, 0, 0), Vec3(5, 4, 3)};
  const std::vector<Vec3> people = {Vec3(2, 1, 1.0)};
  CirParams win = full;
  win.window = 64;
  const CirRecord a = run(full, tx, rx, room, people, 0.2);
  const CirRecord w = run(win, tx, rx, room, people, 0.2);
  ASSERT_EQ(w.re.size(), 64u);
  ASSERT_EQ(w.im.size(), 64u);
  EXPECT_EQ(w.fp_index, 5.0);
  for (int k = 0; k < 64; ++k) {
    EXPECT_EQ(w.re[k], a.re[740 + k]);
    EXPECT_EQ(w.im[k], a.im[740 + k]);
  }
  // Fractional nominal index: the window starts at floor(fp) - 5.
  win.fp_index_nominal = 745.4;
  EXPECT_NEAR(run(win, tx, rx, room).fp_index, 5.4, 1e-12);
  // Magnitude mode fills mag only.
  win.complex = false;
  const CirRecord m = run(win, tx, rx, room);
  EXPECT_TRUE(m.re.empty());
  EXPECT_TRUE(m.im.empty());
  EXPECT_EQ(m.mag.size(), 64u);
}

TEST(Cir, ValidationNamesTheField) {
  const auto msg = [](const std::function<void(CirParams&)>& edit) {
    CirParams p;
    edit(p);
    return message_of([&] { validate(p); });
  };
  EXPECT_EQ(msg([](CirParams&) {}), "(no exception)");
  EXPECT_EQ(msg([](CirParams& p) { p.taps = 0; }), "taps: must be within [1, 65536]");
  EXPECT_EQ(msg([](CirParams& p) { p.tap_s = 0; }), "tap_s: must be > 0");
  EXPECT_EQ(msg([](CirParams& p) { p.tap_s = NAN; }), "tap_s: must be > 0");
  EXPECT_EQ(msg([](CirParams& p) { p.fp_index_nominal = 1016; }),
            "fp_index_nominal: must be within [0, taps)");
  EXPECT_EQ(msg([](CirParams& p) { p.fp_index_nominal = -1; }),
            "fp_index_nominal: must be within [0, taps)");
  EXPECT_EQ(msg([](CirParams& p) { p.window = -1; }), "window: must be >= 0");
  EXPECT_EQ(msg([](CirParams& p) { p.window = 300; }).rfind("window: ", 0), 0u);
  EXPECT_EQ(msg([](CirParams& p) { p.fp_index_nominal = 3, p.window = 16; }).rfind("window: ", 0),
            0u);
  EXPECT_EQ(msg([](CirParams& p) { p.window = 276; }), "(no exception)");  // 740 + 276 = 1016
  EXPECT_EQ(msg([](CirParams& p) { p.pulse_width_s = -1e-9; }), "pulse_width_s: must be > 0");
  EXPECT_EQ(msg([](CirParams& p) { p.direct_amplitude_1m = 0; }),
            "direct_amplitude_1m: must be > 0");
  EXPECT_EQ(msg([](CirParams& p) { p.wall_reflection = 1.5; }),
            "wall_reflection: must be within [0, 1]");
  EXPECT_EQ(msg([](CirParams& p) { p.scatterer_rcs_m2 = -0.1; }),
            "scatterer_rcs_m2: must be >= 0");
  EXPECT_EQ(msg([](CirParams& p) { p.noise_sigma = -1; }), "noise_sigma: must be >= 0");
  EXPECT_EQ(msg([](CirParams& p) { p.carrier_hz = INFINITY; }), "carrier_hz: must be >= 0");
  EXPECT_EQ(msg([](CirParams& p) { p.rxpacc = 0; }), "rxpacc: must be > 0");

  // synthesize_cir validates its parameters and its geometry.
  CirParams bad;
  bad.taps = -3;
  EXPECT_EQ(message_of([&] { run(bad, Vec3::Zero(), Vec3::UnitX()); }),
            "taps: must be within [1, 65536]");
  const CirParams p;
  EXPECT_EQ(message_of([&] { run(p, Vec3(NAN, 0, 0), Vec3::UnitX()); }), "p_tx: must be finite");
  EXPECT_EQ(message_of([&] { run(p, Vec3::Zero(), Vec3(0, INFINITY, 0)); }),
            "p_rx: must be finite");
  EXPECT_EQ(message_of([&] { run(p, Vec3::Zero(), Vec3::UnitX(), Box{}); }),
            "room: max must exceed min on every axis");
  EXPECT_EQ(message_of([&] {
              run(p, Vec3::Zero(), Vec3::UnitX(), kOpen, {Vec3::Zero(), Vec3(0, 0, NAN)});
            }),
            "scatterers[1]: must be finite");
  EXPECT_EQ(message_of([&] { run(p, Vec3::Zero(), Vec3::UnitX(), kOpen, {}, NAN); }),
            "fp_error_m: must be finite");
}

TEST(Cir, DeterministicForASeed) {
  const CirParams p;  // with noise
  const Vec3 tx(0.5, 0.5, 1.2), rx(3.0, 2.5, 1.8);
  const Box room{Vec3(0, 0, 0), Vec3(5, 4, 3)};
  const std::vector<Vec3> people = {Vec3(2, 1, 1.0)};
  const CirRecord a = run(p, tx, rx, room, people, 0.1, 42);
  const CirRecord b = run(p, tx, rx, room, people, 0.1, 42);
  const CirRecord c = run(p, tx, rx, room, people, 0.1, 43);
  EXPECT_EQ(a.re, b.re);
  EXPECT_EQ(a.im, b.im);
  EXPECT_NE(a.re, c.re);
  // Magnitude mode draws the same noise: mag = |re + j im| of the complex CIR.
  CirParams pm = p;
  pm.complex = false;
  const CirRecord m = run(pm, tx, rx, room, people, 0.1, 42);
  ASSERT_EQ(m.mag.size(), a.re.size());
  for (std::size_t k = 0; k < m.mag.size(); ++k)
    ASSERT_DOUBLE_EQ(m.mag[k], std::hypot(a.re[k], a.im[k])) << "tap " << k;
}

// The noise (noisy CIR minus the noise-free one) has zero mean and per-component standard
// deviation noise_sigma. With N = 40 CIRs x 1016 taps x 2 components = 81280 samples, the sample
// std's relative standard error is 1 / sqrt(2 N) = 0.25 %; we allow 5 of them (1.25 %), and 5
// standard errors of the mean (5 sigma / sqrt(N)).
TEST(Cir, NoiseStdMatchesSigma) {
  const std::uint64_t seed = 20240917;
  uwb::test::print_seed(seed);
  CirParams p;
  p.noise_sigma = 50;
  const Vec3 tx(0.5, 0.5, 1.2), rx(3.0, 2.5, 1.8);
  const Box room{Vec3(0, 0, 0), Vec3(5, 4, 3)};
  const std::vector<Vec3> people = {Vec3(2, 1, 1.0)};
  CirParams clean = p;
  clean.noise_sigma = 0;
  const CirRecord truth = run(clean, tx, rx, room, people);
  Rng rng(seed, "cir_noise_test");
  double sum = 0, sum2 = 0;
  long n = 0;
  for (int i = 0; i < 40; ++i) {
    const CirRecord r = synthesize_cir(p, tx, rx, room, people, 0, rng);
    for (std::size_t k = 0; k < r.re.size(); ++k) {
      for (double v : {r.re[k] - truth.re[k], r.im[k] - truth.im[k]}) {
        sum += v;
        sum2 += v * v;
        ++n;
      }
    }
  }
  const double mean = sum / n;
  const double sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
  EXPECT_NEAR(mean, 0.0, 5 * 50 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(sd, 50.0, 5 * 50 / std::sqrt(2.0 * n));
}

}  // namespace
}  // namespace uwb::sim
