// EKF scalar range updates per second: uwbkit's ExtendedKalmanFilter<9> + RangeMeasurement<9>
// against a peer in the same process, reported as a ratio.
//
// Peer: the Crazyflie firmware's EKF scalar update (bitcraze/crazyflie-firmware,
// src/modules/src/kalman_core/kalman_core.c, kalmanCoreScalarUpdate, called by
// mm_distance.c kalmanCoreUpdateWithDistance), re-implemented here in plain C-style C++ with
// the same arithmetic: a 9-state filter (position, body velocity, attitude error) in float, h =
// unit vector to the anchor (1, 0, 0 at the anchor), P H^T, H P H^T + R, K = P H^T / (H P H^T + R),
// state update, then the Joseph form through generic row-by-column matrix products as CMSIS's
// arm_mat_mult_f32 computes them on a PC: K H - I, its transpose, (K H - I) P, ((K H - I) P)
// (K H - I)^T, and the symmetrising pass that adds K R K^T and clamps the entries to
// [1e-6 (diagonal), 100]. (Written from the algorithm, not copied.) The peer's functions are
// forced inline so that the compiler sees the constant 9 x 9 sizes: its fastest build here
// (out of line, with run-time sizes as arm_mat_mult_f32 takes them, it runs about 2x slower).
//
// uwbkit: ExtendedKalmanFilter<9>::update(RangeMeasurement<9>{anchor, sigma}, range): double
// precision, Cholesky solve of S, Joseph form in O(N^2) (gaussian_filter.hpp), chi-square gate
// (default options) and, as a second line, with the gate off.
//
// Problem: 8 anchors at the corners of a 10 x 8 x 3 m hall, a tag at rest at (4, 3, 1.2),
// ranges with sigma 0.1 m (seed 1), cycled through; both filters restart from the same prior
// every kRestart updates (a copy of x and P, the same for both, so that P does not shrink to the
// clamps over a long run). Each path is timed in --rounds rounds of at least
// --min-seconds / rounds, interleaved, and the best round is kept (the machine is shared).
// Printed: ns per update of each path, allocations per update (malloc counted), the ratio
// peer / uwbkit, and the largest difference between the peer's and uwbkit's final positions.
//
// The agreement check and --output run once through all measurements without restarts. With
// --input FILE (n, then "ax ay az range" per line) the measurements come from FILE and
// --output FILE writes uwbkit's final state and covariance (gate off) for
// bench/compare_numpy_ekf.py.
// Usage: uwb_ekf_range_rate [--n N] [--min-seconds S] [--rounds R] [--input F --output F]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "uwb/filter/extended_kalman_filter.hpp"
#include "uwb/filter/range_measurement.hpp"

#include "malloc_count.hpp"


namespace {

constexpr int kStates = 9;             // Crazyflie KC_STATE_DIM: x y z px py pz d0 d1 d2
constexpr double kSigma_m = 0.1;       // range noise [m]
constexpr std::size_t kRestart = 64;  // updates between restarts from the prior
constexpr std::uint64_t kSeed = 1;

struct Meas {
  double anchor[3];
  double range_m;
};

// ---- the peer: a C-style re-implementation of the Crazyflie scalar update ----
namespace peer {

constexpr float kMaxCovariance = 100.0f;  // kalman_core.c MAX_COVARIANCE
constexpr float kMinCovariance = 1e-6f;   // kalman_core.c MIN_COVARIANCE

struct Core {
  float S[kStates];
  float P[kStates][kStates];
};

struct Mat {  // arm_matrix_instance_f32: rows, columns, row-major data
  int rows, cols;
  float* data;
};

// C = A B, the plain row-by-column product (what arm_mat_mult_f32 computes).
[[gnu::always_inline]] inline void mat_mult(const Mat* a, const Mat* b, Mat* c) {
  for (int i = 0; i < a->rows; ++i)
    for (int j = 0; j < b->cols; ++j) {
      float sum = 0.0f;
      for (int k = 0; k < a->cols; ++k) sum += a->data[i * a->cols + k] * b->data[k * b->cols + j];
      c->data[i * c->cols + j] = sum;
    }
}

[[gnu::always_inline]] inline void mat_trans(const Mat* a, Mat* t) {
  for (int i = 0; i < a->rows; ++i)
    for (int j = 0; j < a->cols; ++j) t->data[j * t->cols + i] = a->data[i * a->cols + j];
}

[[gnu::always_inline]] inline void scalar_update(Core* core, Mat* H, float error, float std_meas) {
  static float K[kStates];
  static float tmp1[kStates * kStates], tmp2[kStates * kStates], tmp3[kStates * kStates];
  static float HT[kStates], PHT[kStates];
  Mat Km = {kStates, 1, K}, T1 = {kStates, kStates, tmp1}, T2 = {kStates, kStates, tmp2},
      T3 = {kStates, kStates, tmp3}, HTm = {kStates, 1, HT}, PHTm = {kStates, 1, PHT};
  Mat Pm = {kStates, kStates, &core->P[0][0]};

  // innovation covariance H P H^T + R
  mat_trans(H, &HTm);
  mat_mult(&Pm, &HTm, &PHTm);
  const float R = std_meas * std_meas;
  float HPHR = R;
  for (int i = 0; i < kStates; ++i) HPHR += H->data[i] * PHT[i];

  // gain and state
  for (int i = 0; i < kStates; ++i) {
    K[i] = PHT[i] / HPHR;
    core->S[i] = core->S[i] + K[i] * error;
  }

  // Joseph form (K H - I) P (K H - I)^T + K R K^T
  mat_mult(&Km, H, &T1);
  for (int i = 0; i < kStates; ++i) tmp1[kStates * i + i] -= 1.0f;
  mat_trans(&T1, &T2);
  mat_mult(&T1, &Pm, &T3);
  mat_mult(&T3, &T2, &Pm);
  for (int i = 0; i < kStates; ++i)
    for (int j = i; j < kStates; ++j) {
      const float v = K[i] * R * K[j];
      const float p = 0.5f * core->P[i][j] + 0.5f * core->P[j][i] + v;
      if (std::isnan(p) || p > kMaxCovariance)
        core->P[i][j] = core->P[j][i] = kMaxCovariance;
      else if (i == j && p < kMinCovariance)
        core->P[i][j] = core->P[j][i] = kMinCovariance;
      else
        core->P[i][j] = core->P[j][i] = p;
    }
}

// mm_distance.c: h = d(range)/d(state) = unit vector from the anchor, error = measured - predicted.
void update_with_distance(Core* core, float ax, float ay, float az, float range, float std_dev) {
  float h[kStates] = {0};
  Mat H = {1, kStates, h};
  const float dx = core->S[0] - ax, dy = core->S[1] - ay, dz = core->S[2] - az;
  const float predicted = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (predicted != 0.0f) {
    h[0] = dx / predicted;
    h[1] = dy / predicted;
    h[2] = dz / predicted;
  } else {
    h[0] = 1.0f;
  }
  scalar_update(core, &H, range - predicted, std_dev);
}

}  // namespace peer

using State = Eigen::Matrix<double, kStates, 1>;
using Cov = Eigen::Matrix<double, kStates, kStates>;

// Start: 0.5 m off the tag, sd 1 m in position, 0.1 m/s in velocity, 0.01 rad in attitude.
State start_state() {
  State x = State::Zero();
  x.head<3>() << 4.5, 2.5, 1.0;
  return x;
}
Cov start_cov() {
  State d;
  d << 1, 1, 1, 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4;
  return d.asDiagonal();
}

std::vector<Meas> make_measurements(int n) {
  const double ax[2] = {0, 10}, ay[2] = {0, 8}, az[2] = {0.2, 2.8};
  std::vector<Meas> anchors;
  for (int i = 0; i < 8; ++i) anchors.push_back({{ax[i & 1], ay[(i >> 1) & 1], az[(i >> 2) & 1]}, 0});
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> n01(0, 1);
  const double tag[3] = {4, 3, 1.2};
  std::vector<Meas> out;
  for (int k = 0; k < n; ++k) {
    Meas m = anchors[static_cast<std::size_t>(k % 8)];
    const double dx = tag[0] - m.anchor[0], dy = tag[1] - m.anchor[1], dz = tag[2] - m.anchor[2];
    m.range_m = std::sqrt(dx * dx + dy * dy + dz * dz) + kSigma_m * n01(rng);
    out.push_back(m);
  }
  return out;
}

struct Uwb {
  const uwb::filter::ExtendedKalmanFilter<kStates> prior;
  uwb::filter::ExtendedKalmanFilter<kStates> ekf;
  explicit Uwb(const uwb::filter::KalmanOptions& o) : prior(start_state(), start_cov(), o), ekf(prior) {}
  double pass(const std::vector<Meas>& ms, bool restart = true) {
    double c = 0;
    for (std::size_t k = 0; k < ms.size(); ++k) {
      if (restart && k % kRestart == 0) ekf = prior;
      const Meas& m = ms[k];
      const uwb::filter::RangeMeasurement<kStates> h{uwb::Vec3(m.anchor[0], m.anchor[1], m.anchor[2]), kSigma_m};
      c += ekf.update(h, m.range_m).mahalanobis2;
    }
    return c;
  }
};

struct Peer {
  peer::Core prior, core;
  Peer() {
    std::memset(&prior, 0, sizeof prior);
    const State x = start_state();
    const Cov P = start_cov();
    for (int i = 0; i < kStates; ++i) {
      prior.S[i] = static_cast<float>(x(i));
      for (int j = 0; j < kStates; ++j) prior.P[i][j] = static_cast<float>(P(i, j));
    }
    core = prior;
  }
  double pass(const std::vector<Meas>& ms, bool restart = true) {
    for (std::size_t k = 0; k < ms.size(); ++k) {
      if (restart && k % kRestart == 0) core = prior;
      const Meas& m = ms[k];
      peer::update_with_distance(&core, static_cast<float>(m.anchor[0]), static_cast<float>(m.anchor[1]),
                                 static_cast<float>(m.anchor[2]), static_cast<float>(m.range_m),
                                 static_cast<float>(kSigma_m));
    }
    return core.S[0];
  }
};

template <class F>
double time_slice(std::size_t n, double min_s, F&& pass, double& checksum) {
  std::size_t passes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double el = 0;
  do {
    checksum += pass();
    ++passes;
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (el < min_s);
  return el * 1e9 / static_cast<double>(n * passes);  // ns per update
}

std::vector<Meas> read_measurements(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  in >> n;
  std::vector<Meas> ms(n);
  for (Meas& m : ms) in >> m.anchor[0] >> m.anchor[1] >> m.anchor[2] >> m.range_m;
  if (!in) {
    std::fprintf(stderr, "uwb_ekf_range_rate: %s: cannot read %zu measurements\n", path.c_str(), n);
    std::exit(2);
  }
  return ms;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 4096, rounds = 5;
  double min_seconds = 3.0;
  std::string input, output;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--n" && has) n = std::stoi(argv[++i]);
    else if (a == "--min-seconds" && has) min_seconds = std::stod(argv[++i]);
    else if (a == "--rounds" && has) rounds = std::stoi(argv[++i]);
    else if (a == "--input" && has) input = argv[++i];
    else if (a == "--output" && has) output = argv[++i];
    else {
      std::fprintf(stderr, "usage: uwb_ekf_range_rate [--n N] [--min-seconds S] [--rounds R] [--input F --output F]\n");
      return 2;
    }
  }
  const std::vector<Meas> ms = input.empty() ? make_measurements(n) : read_measurements(input);
  uwb::filter::KalmanOptions gate_off;
  gate_off.gate.enabled = false;

  // One pass each from the start for the agreement check and the allocation count.
  Uwb u0(uwb::filter::KalmanOptions{}), u1(gate_off);
  Peer p0;
  long b = uwb_bench::malloc_count();
  u0.pass(ms, false);
  const double allocs_uwb = static_cast<double>(uwb_bench::malloc_count() - b) / static_cast<double>(ms.size());
  u1.pass(ms, false);
  b = uwb_bench::malloc_count();
  p0.pass(ms, false);
  const double allocs_peer = static_cast<double>(uwb_bench::malloc_count() - b) / static_cast<double>(ms.size());
  double max_dp = 0;
  for (int i = 0; i < 3; ++i) max_dp = std::max(max_dp, std::abs(u1.ekf.state()(i) - p0.core.S[i]));
  if (!output.empty()) {
    std::FILE* f = std::fopen(output.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "uwb_ekf_range_rate: cannot write %s\n", output.c_str());
      return 2;
    }
    for (int i = 0; i < kStates; ++i) std::fprintf(f, "%.17g\n", u1.ekf.state()(i));
    for (int i = 0; i < kStates; ++i)
      for (int j = 0; j < kStates; ++j) std::fprintf(f, "%.17g\n", u1.ekf.covariance()(i, j));
    std::fclose(f);
  }

  Uwb ug(uwb::filter::KalmanOptions{}), un(gate_off);
  Peer pp;
  double ns_gate = 1e300, ns_nogate = 1e300, ns_peer = 1e300, checksum = 0;
  const double slice = min_seconds / rounds / 3;
  for (int r = 0; r < rounds; ++r) {
    ns_peer = std::min(ns_peer, time_slice(ms.size(), slice, [&] { return pp.pass(ms); }, checksum));
    ns_gate = std::min(ns_gate, time_slice(ms.size(), slice, [&] { return ug.pass(ms); }, checksum));
    ns_nogate = std::min(ns_nogate, time_slice(ms.size(), slice, [&] { return un.pass(ms); }, checksum));
  }
  std::printf("EKF scalar range update, 9 states, %zu measurements from 8 anchors, sigma %.2f m, best of %d rounds\n",
              ms.size(), kSigma_m, rounds);
  std::printf("  crazyflie-peer  kalmanCoreScalarUpdate (float, O(N^3) Joseph)  %8.1f ns/update  %.1f allocs/update\n",
              ns_peer, allocs_peer);
  std::printf("  uwbkit          ExtendedKalmanFilter<9>, gate on (default)    %8.1f ns/update  %.1f allocs/update\n",
              ns_gate, allocs_uwb);
  std::printf("  uwbkit          ExtendedKalmanFilter<9>, gate off             %8.1f ns/update\n", ns_nogate);
  std::printf("  ratio peer / uwbkit = %.2fx (gate on), %.2fx (gate off); final position |uwbkit - peer| %.2e m"
              "  [checksum %.3g]\n",
              ns_peer / ns_gate, ns_peer / ns_nogate, max_dp, checksum);
  std::printf("uwbkit_ns_per_update %.3f %.3f\n", ns_gate, ns_nogate);
  return 0;
}
