// The TDoA algorithm (detail::TdoaCore) on its two storages, the fixed-size FixedTdoa
// (fixed_tdoa.hpp) and the dense one of tdoa.cpp: noise-free random problems (3-D, planar 2-D,
// known height; per-anchor sigma; reference as a or as b; other pair graphs and an explicit
// covariance on the dense one) recover the truth and its closed-form covariance, noisy ones end
// on the same stationary point, the degenerate and invalid cases have the same statuses, the DTDoA-native load equal to the TdoaProblem one, the routing of solve_tdoa, and
// zero heap allocations per fixed solve; and warm starts near the solution (as DTDoA makes
// them) that converge in few iterations to the minimum a 1 nm step finds.
#include "uwb/solve/fixed_tdoa.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

#include "uwb/core/random.hpp"
#include "uwb/solve/tdoa.hpp"

// Allocation counter. fixed_test.cpp in this binary already replaces the global operator new
// (with std::malloc), so this file counts one level lower: malloc / calloc / realloc are
// interposed and forwarded to glibc's implementation, which every operator new reaches. Skipped
// under AddressSanitizer, which owns malloc.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define UWB_COUNT_MALLOC 1
namespace {
std::atomic<long> g_mallocs{0};
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

namespace uwb::solve {
namespace {

constexpr double kAgree_m = 1e-9;
constexpr double kHeight_m = 1.2;

enum class Mode { k3d, kPlanar, kKnownHeight };
const char* name(Mode m) { return m == Mode::k3d ? "3d" : m == Mode::kPlanar ? "planar" : "known-height"; }

Options options(Mode m) {
  Options o;
  if (m != Mode::k3d) o.dim = 2;
  if (m == Mode::kKnownHeight) o.known_height_m = kHeight_m;
  return o;
}

Vec3 expected(const Vec3& t, Mode m) {
  if (m == Mode::kPlanar) return Vec3(t.x(), t.y(), 0);
  if (m == Mode::kKnownHeight) return Vec3(t.x(), t.y(), kHeight_m);
  return t;
}

double dist(const Vec3& p, const Vec3& a, Mode m) {
  return m == Mode::kPlanar ? (p.head<2>() - a.head<2>()).norm() : (p - a).norm();
}

// The lab of thesis 2.5.3 (scenarios/lab-2.5.yaml): master first, then A1..A5.
const std::vector<Vec3> kLab = {{0.300, 0.300, 2.600}, {4.135, 4.500, 0.500}, {7.753, 8.700, 2.600},
                                {9.500, 2.983, 1.000}, {0.300, 7.652, 1.200}, {3.926, 0.300, 0.800}};

/// Reference-shared problem: ref = `ref`, as pair.a (forward) or pair.b; per-anchor TOA noise.
TdoaProblem make(const std::vector<Vec3>& anchors, const Vec3& truth, Mode m, int ref, bool forward,
                 const std::vector<double>& toa_noise_m, const std::vector<double>& sigma_m) {
  TdoaProblem pb;
  pb.anchors = anchors;
  pb.anchor_sigma_m = sigma_m;
  const Vec3 p = expected(truth, m);
  for (int i = 0; i < static_cast<int>(anchors.size()); ++i) {
    if (i == ref) continue;
    TdoaProblem::Pair pr = forward ? TdoaProblem::Pair{ref, i, 0} : TdoaProblem::Pair{i, ref, 0};
    const double na = toa_noise_m.empty() ? 0 : toa_noise_m[pr.a];
    const double nb = toa_noise_m.empty() ? 0 : toa_noise_m[pr.b];
    pr.ddiff_m = dist(p, anchors[pr.b], m) + nb - dist(p, anchors[pr.a], m) - na;
    pb.pairs.push_back(pr);
  }
  return pb;
}

/// The covariance of the estimate in closed form at the truth, (J^T C^-1 J)^-1 with J the
/// Jacobian of the differences (u_b - u_a per pair, unit vectors from the anchors to the tag,
/// in the solved coordinates) and C = tdoa_covariance(pb): what a noise-free solve must return.
Mat3 closed_form_cov(const TdoaProblem& pb, const Vec3& p, Mode m) {
  const int dim = m == Mode::k3d ? 3 : 2;
  const auto unit = [&](const Vec3& a) {
    Vec3 d = p - a;
    if (m == Mode::kPlanar) d.z() = 0;
    return Vec3(d / d.norm());
  };
  MatX J(static_cast<Eigen::Index>(pb.pairs.size()), dim);
  for (std::size_t k = 0; k < pb.pairs.size(); ++k) {
    const auto& pr = pb.pairs[k];
    J.row(static_cast<Eigen::Index>(k)) = (unit(pb.anchors[pr.b]) - unit(pb.anchors[pr.a])).head(dim).transpose();
  }
  // C^+ (every pair of anchors makes C singular; the differences lie in its range).
  const Eigen::SelfAdjointEigenSolver<MatX> es(tdoa_covariance(pb));
  const VecX& l = es.eigenvalues();
  VecX li = VecX::Zero(l.size());
  for (Eigen::Index i = 0; i < l.size(); ++i)
    if (l(i) > 1e-12 * l.maxCoeff()) li(i) = 1.0 / l(i);
  const MatX N = J.transpose() * es.eigenvectors() * li.asDiagonal() * es.eigenvectors().transpose() * J;
  Mat3 cov = Mat3::Zero();
  cov.topLeftCorner(dim, dim) = N.inverse();
  return cov;
}

/// Noise-free differences of `truth` over the given pairs (anchor indices a, b).
TdoaProblem pairs_problem(const std::vector<Vec3>& anchors, const Vec3& truth, Mode m,
                          const std::vector<std::pair<int, int>>& pairs, const std::vector<double>& sigma_m) {
  TdoaProblem pb;
  pb.anchors = anchors;
  pb.anchor_sigma_m = sigma_m;
  const Vec3 p = expected(truth, m);
  for (const auto& [a, b] : pairs) pb.pairs.push_back({a, b, dist(p, anchors[b], m) - dist(p, anchors[a], m)});
  return pb;
}

// One algorithm (detail::TdoaCore), two storages: FixedTdoa (differences against a shared
// reference, Sherman-Morrison) through solve_tdoa's routing, and the dense storage of tdoa.cpp
// (any pair graph, a whitener of any covariance) through solve_tdoa_general. On random
// noise-free problems both must return the truth to 1e-9 m and its closed-form covariance
// (J^T C^-1 J)^-1 to 1e-6 relative, from the closed form (solve_tdoa_linear: iterations 0) and
// from the refinement with and without a start; the dense storage also on pair graphs the
// fixed one does not take (a chain, every pair, an explicit covariance).
TEST(TdoaSolver, BothStoragesRecoverTheTruthAndItsCovarianceOnRandomGeometries) {
  const std::uint64_t seed = 20261223;
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  RecordProperty("seed", std::to_string(seed));
  Rng rng(seed);
  int solves = 0;
  double worst_p = 0, worst_cov = 0;
  const auto check = [&](const Result& r, const TdoaProblem& pb, const Vec3& truth, Mode m, bool linear) {
    ++solves;
    ASSERT_EQ(r.status, SolveStatus::kOk) << to_string(r.status);
    if (linear) {
      EXPECT_EQ(r.iterations, 0);
    }
    const Vec3 want = expected(truth, m);
    const double dp = (r.p_world - want).norm();
    EXPECT_LT(dp, 1e-9) << r.p_world.transpose() << " vs " << want.transpose();
    const Mat3 cov = closed_form_cov(pb, want, m);
    const double dc = (r.cov - cov).norm() / cov.norm();
    EXPECT_LT(dc, 1e-6) << "\n" << r.cov << "\nvs\n" << cov;
    EXPECT_LT(r.cost, 1e-12);
    ASSERT_EQ(r.residuals_m.size(), static_cast<Eigen::Index>(pb.pairs.size()));
    EXPECT_LT(r.residuals_m.cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(r.n_used, static_cast<int>(pb.pairs.size()));
    worst_p = std::max(worst_p, dp);
    worst_cov = std::max(worst_cov, dc);
  };
  for (int t = 0; t < 120; ++t) {
    std::vector<Vec3> anchors = kLab;
    if (t % 3 != 0) {
      anchors.clear();
      const int na = 5 + t % 4;
      for (int i = 0; i < na; ++i) {  // one draw per statement: z, y, x (GCC's order of old)
        const double z = rng.uniform(0.3, 2.8);
        const double y = rng.uniform(-1, 11);
        anchors.emplace_back(rng.uniform(-1, 11), y, z);
      }
    }
    const int na = static_cast<int>(anchors.size());
    const double tz = rng.uniform(0.5, 2.5);
    const double ty = rng.uniform(1, 9);
    const Vec3 truth(rng.uniform(1, 9), ty, tz);
    std::vector<double> sigma(static_cast<std::size_t>(na));
    for (double& s : sigma) s = rng.uniform(0.05, 0.3);
    const int ref = t % 7 == 0 ? na - 1 : 0;
    const bool forward = t % 6 != 3;
    for (Mode m : {Mode::k3d, Mode::kPlanar, Mode::kKnownHeight}) {
      SCOPED_TRACE(testing::Message() << "trial " << t << " " << name(m) << " truth " << truth.transpose());
      const Options o = options(m);
      const Vec3 start = expected(truth, m) + Vec3(1.5, -1, 0.4);
      // Reference-shared: both storages.
      const TdoaProblem shared = make(anchors, truth, m, ref, forward, {}, sigma);
      ASSERT_TRUE(FixedTdoa<3>::fits(shared));
      check(solve_tdoa(shared, o), shared, truth, m, false);
      check(solve_tdoa(shared, o, &start), shared, truth, m, false);
      check(solve_tdoa_linear(shared, o), shared, truth, m, true);
      check(solve_tdoa_general(shared, o), shared, truth, m, false);
      check(solve_tdoa_general(shared, o, &start), shared, truth, m, false);
      check(solve_tdoa_linear_general(shared, o), shared, truth, m, true);
      // Other pair graphs: the dense storage only.
      std::vector<std::pair<int, int>> chain, all;
      for (int i = 0; i + 1 < na; ++i) chain.emplace_back(i, i + 1);
      for (int i = 0; i < na; ++i)
        for (int j = i + 1; j < na; ++j) all.emplace_back(i, j);
      for (const auto* graph : {&chain, &all}) {
        const TdoaProblem pb = pairs_problem(anchors, truth, m, *graph, sigma);
        ASSERT_FALSE(FixedTdoa<3>::fits(pb));
        check(solve_tdoa(pb, o), pb, truth, m, false);
        check(solve_tdoa(pb, o, &start), pb, truth, m, false);
        check(solve_tdoa_linear(pb, o), pb, truth, m, true);
      }
      TdoaProblem cov = shared;
      cov.covariance = tdoa_covariance(shared);
      check(solve_tdoa(cov, o), cov, truth, m, false);
    }
  }
  std::printf("[ truth    ] %d solves, worst |p - truth| %.1e m, worst covariance %.1e relative\n", solves, worst_p,
              worst_cov);
}

// The same noisy problem on both storages: one algorithm, so the same status and iteration
// count and estimates that agree to rounding (the storages sum in another order), and a
// stationary point: the whitened gradient J^T C^-1 r at the estimate is zero to rounding.
TEST(TdoaSolver, BothStoragesEndOnTheSameStationaryPointOfNoisyProblems) {
  const std::uint64_t seed = 20261224;
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  RecordProperty("seed", std::to_string(seed));
  Rng rng(seed);
  int compared = 0, mismatches = 0;
  for (int t = 0; t < 200; ++t) {
    const int na = static_cast<int>(kLab.size());
    const double tz = rng.uniform(0.5, 2.5);
    const double ty = rng.uniform(0.5, 8.5);
    const Vec3 truth(rng.uniform(0.5, 9.5), ty, tz);
    std::vector<double> sigma(static_cast<std::size_t>(na)), noise;
    for (double& s : sigma) s = rng.uniform(0.05, 0.3);
    for (int i = 0; i < na; ++i) noise.push_back(sigma[static_cast<std::size_t>(i)] * rng.normal());
    const TdoaProblem pb = make(kLab, truth, Mode::k3d, 0, true, noise, sigma);
    const Result f = solve_tdoa(pb), g = solve_tdoa_general(pb);
    ASSERT_EQ(f.status, g.status) << "trial " << t;
    if (f.status != SolveStatus::kOk) continue;
    ++compared;
    mismatches += f.iterations != g.iterations;
    EXPECT_LT((f.p_world - g.p_world).norm(), 1e-9) << "trial " << t;
    // Stationary: J^T C^-1 r = 0 at the estimate, relative to |J^T C^-1| |r|.
    MatX J(static_cast<Eigen::Index>(pb.pairs.size()), 3);
    for (std::size_t k = 0; k < pb.pairs.size(); ++k) {
      const auto& pr = pb.pairs[k];
      const Vec3 ub = (f.p_world - pb.anchors[pr.b]).normalized(), ua = (f.p_world - pb.anchors[pr.a]).normalized();
      J.row(static_cast<Eigen::Index>(k)) = (ub - ua).transpose();
    }
    const MatX CiJ = tdoa_covariance(pb).ldlt().solve(J);
    const Vec3 grad = CiJ.transpose() * f.residuals_m;
    EXPECT_LT(grad.norm(), 1e-6 * CiJ.norm() * std::max(1.0, f.residuals_m.norm())) << "trial " << t;
  }
  std::printf("[ noisy    ] %d solves compared, %d with another iteration count\n", compared, mismatches);
  EXPECT_GE(compared, 190);
  EXPECT_LE(mismatches, compared / 50);
}

TEST(FixedTdoa, DegenerateAndInvalidCasesHaveTheGeneralStatuses) {
  const auto same = [](const TdoaProblem& pb, const Options& o, const Vec3* start = nullptr) {
    const Result f = solve_tdoa(pb, o, start), g = solve_tdoa_general(pb, o, start);
    EXPECT_EQ(f.status, g.status) << to_string(f.status) << " vs " << to_string(g.status);
    EXPECT_LT((f.p_world - g.p_world).norm(), kAgree_m);
    EXPECT_EQ(f.residuals_m.size(), g.residuals_m.size());
    EXPECT_EQ(f.n_used, g.n_used);
    EXPECT_TRUE(f.p_world.allFinite() && f.cov.allFinite());
    const Result fl = solve_tdoa_linear(pb, o), gl = solve_tdoa_linear_general(pb, o);
    EXPECT_EQ(fl.status, gl.status) << to_string(fl.status) << " vs " << to_string(gl.status);
    EXPECT_LT((fl.p_world - gl.p_world).norm(), kAgree_m);
    return f.status;
  };
  const Options o3;
  const Vec3 t(3, 4, 1.1);
  const TdoaProblem ok = make(kLab, t, Mode::k3d, 0, true, {}, {});
  // Too few differences.
  TdoaProblem few = ok;
  few.pairs.resize(2);
  EXPECT_EQ(same(few, o3), SolveStatus::kTooFewMeasurements);
  // Collinear anchors in 2-D with the tag on their line, coplanar anchors in 3-D, one point.
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(9, 0, 0), Vec3(15, 0, 0)};
  EXPECT_EQ(same(make(line, Vec3(6, 0, 0), Mode::kPlanar, 0, true, {}, {}), options(Mode::kPlanar)),
            SolveStatus::kDegenerateGeometry);
  std::vector<Vec3> flat = kLab;
  for (Vec3& a : flat) a.z() = 2.5;
  same(make(flat, t, Mode::k3d, 0, true, {}, {}), o3);
  EXPECT_EQ(same(make(std::vector<Vec3>(5, Vec3(1, 1, 1)), t, Mode::k3d, 0, true, {}, {}), o3),
            SolveStatus::kDegenerateGeometry);
  // Tag on the reference and on another anchor.
  for (int on : {0, 2})
    for (Mode m : {Mode::k3d, Mode::kPlanar}) EXPECT_EQ(same(make(kLab, kLab[on], m, 0, true, {}, {}), options(m)), SolveStatus::kOk);
  // Equidistant from all anchors (Chan's step 1 singular).
  const std::vector<Vec3> sq = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 10, 0), Vec3(0, 10, 0)};
  EXPECT_EQ(same(make(sq, Vec3(5, 5, 0), Mode::kPlanar, 0, true, {}, {}), options(Mode::kPlanar)), SolveStatus::kOk);
  // Diverged, max iterations, invalid start.
  Options near = o3;
  near.max_distance_m = 5.0;
  EXPECT_EQ(same(make(kLab, Vec3(30, 30, 1), Mode::k3d, 0, true, {}, {}), near), SolveStatus::kDiverged);
  Options one = o3;
  one.max_iterations = 1;
  const Vec3 far_start(40, -30, 5);
  EXPECT_EQ(same(ok, one, &far_start), SolveStatus::kMaxIterations);
  const Vec3 nan_start(NAN, 0, 0);
  EXPECT_EQ(same(ok, o3, &nan_start), SolveStatus::kInvalidInput);
  // Invalid input.
  const auto invalid = [&](auto edit, const Options& o = {}) {
    TdoaProblem b = ok;
    edit(b);
    return same(b, o);
  };
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.pairs[1].ddiff_m = NAN; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.anchors[2].x() = INFINITY; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.anchor_sigma_m = {1, 1, 0, 1, 1, 1}; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.anchor_sigma_m = {1, 1}; }), SolveStatus::kInvalidInput);
  Options bad;
  bad.known_height_m = 1.0;
  EXPECT_EQ(invalid([](TdoaProblem&) {}, bad), SolveStatus::kInvalidInput);
  // Not the fixed form: the general path answers (no common anchor, repeated anchor, covariance).
  TdoaProblem chain = ok;
  chain.pairs[1] = {1, 2, chain.pairs[1].ddiff_m};
  EXPECT_FALSE(FixedTdoa<3>::fits(chain));
  TdoaProblem rep = ok;
  rep.pairs[1] = rep.pairs[0];
  EXPECT_FALSE(FixedTdoa<3>::fits(rep));
  TdoaProblem cov = ok;
  cov.covariance = tdoa_covariance(ok);
  EXPECT_FALSE(FixedTdoa<3>::fits(cov));
  EXPECT_FALSE(solve_tdoa_fixed(cov).has_value());
  EXPECT_TRUE(solve_tdoa_fixed(ok).has_value());
  EXPECT_LT((solve_tdoa(cov).p_world - solve_tdoa(ok).p_world).norm(), 1e-12);
}

TEST(FixedTdoa, DtdoaLoadEqualsProblemLoad) {
  uwb::Rng rng(77);
  for (Mode m : {Mode::k3d, Mode::kKnownHeight}) {
    std::vector<double> noise;
    for (std::size_t i = 0; i < kLab.size(); ++i) noise.push_back(0.1 * rng.normal());
    const TdoaProblem pb = make(kLab, Vec3(6, 3, 1.2), m, 0, true, noise, std::vector<double>(kLab.size(), 0.1));
    std::vector<FixedTdoaObs> obs;
    for (const auto& p : pb.pairs) obs.push_back({kLab[p.b], p.ddiff_m, 0.1});
    const Result r = solve_tdoa(pb, options(m));
    Vec3 p;
    if (m == Mode::k3d) {
      FixedTdoa<3> s;
      ASSERT_EQ(s.load(kLab[0], 0.1, obs, options(m)), SolveStatus::kOk);
      const auto sol = s.solve();
      ASSERT_EQ(sol.status, r.status);
      p = s.to_world(sol.p);
    } else {
      FixedTdoa<2> s;
      ASSERT_EQ(s.load(kLab[0], 0.1, obs, options(m)), SolveStatus::kOk);
      const auto sol = s.solve();
      ASSERT_EQ(sol.status, r.status);
      p = s.to_world(sol.p);
    }
    EXPECT_LT((p - r.p_world).norm(), kAgree_m) << name(m);
  }
  FixedTdoa<3, 4> tiny;
  std::vector<FixedTdoaObs> five(5, FixedTdoaObs{Vec3(1, 2, 3), 0.5, 0.1});
  EXPECT_EQ(tiny.load(kLab[0], 0.1, five, Options{}), SolveStatus::kInvalidInput);  // over capacity
  EXPECT_EQ(tiny.load(kLab[0], -1.0, std::span(five).first(3), Options{}), SolveStatus::kInvalidInput);
}

// Warm starts as DTDoA makes them: a tag in the lab, per-anchor TOA noise of 0.1 m, and a
// start one fix-noise away (0.3 m per axis; in the plane at the known height in 2-D).
/// A test's seed, printed and recorded (the test's XML property) before its first draw.
unsigned announced(unsigned seed) {
  std::printf("[ seed     ] %u\n", seed);
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  return seed;
}

struct WarmStarts {
  explicit WarmStarts(unsigned seed) : rng(seed) {}
  static constexpr double kToaSigma_m = 0.1, kStartSigma_m = 0.3;
  uwb::Rng rng;
  Vec3 truth = Vec3::Zero();  ///< of the last problem
  /// The next problem and its start.
  std::pair<TdoaProblem, Vec3> next(Mode m) {
    const double x = rng.uniform(0.5, 11.5), y = rng.uniform(0.5, 8.5), z = rng.uniform(0.8, 2.0);
    truth = Vec3(x, y, z);
    std::vector<double> noise;
    for (std::size_t i = 0; i < kLab.size(); ++i) noise.push_back(kToaSigma_m * rng.normal());
    TdoaProblem pb = make(kLab, truth, m, 0, true, noise, std::vector<double>(kLab.size(), kToaSigma_m));
    Vec3 start = expected(truth, m) + kStartSigma_m * rng.normal_vector<3>();
    if (m == Mode::kKnownHeight) start.z() = kHeight_m;
    return {std::move(pb), start};
  }
};

// A DTDoA tag starts each solve from its last fix, one fix-noise from the new solution. A
// Newton step that overshoots there is cut back by the line search of gn_impl (the minimum of
// the parabola along it) rather than by raising the damping from 1e-3 several times over:
// few solves should run long, and every one should end where a solve to a 1 nm step ends.
// Without the line search 272 of these 3000 3-D solves took 8 or more iterations (9 %), with
// it 87 (3 %); 81 and 18 in 2-D. A rejected Newton step is first retried on Gauss-Newton's
// model (near a singular Hessian the Newton step runs metres to tens of metres, and shortening
// it took several more trials): 50 and 9.
TEST(FixedTdoa, WarmStartsOneFixNoiseAwayConvergeQuicklyAndToTheTightMinimum) {
  WarmStarts warm(announced(20261221));
  constexpr int kTags = 3000;
  for (Mode m : {Mode::k3d, Mode::kKnownHeight}) {
    Options loose = options(m), tight = options(m);
    loose.step_tolerance_m = 1e-4;  // DtdoaOptions' solver step
    int solved = 0, long_solves = 0, longest = 0;
    double iterations = 0, max_dp = 0;
    for (int t = 0; t < kTags; ++t) {
      const auto [pb, start] = warm.next(m);
      const Result a = solve_tdoa(pb, loose, &start), b = solve_tdoa(pb, tight, &start);
      if (a.status != SolveStatus::kOk || b.status != SolveStatus::kOk) continue;
      ++solved;
      iterations += a.iterations;
      long_solves += a.iterations >= 8;
      longest = std::max(longest, a.iterations);
      max_dp = std::max(max_dp, (a.p_world - b.p_world).norm());
    }
    std::printf("[ warm     ] %s: %d / %d ok, %.2f iterations per solve, %d with 8 or more, the longest %d, max "
                "|dp| to the 1 nm solve %.2e m\n", name(m), solved, kTags, iterations / solved, long_solves, longest,
                max_dp);
    EXPECT_GE(solved, kTags * 99 / 100) << name(m);
    EXPECT_LE(long_solves, kTags * 25 / 1000) << name(m);
    EXPECT_LT(max_dp, 1e-3) << name(m);
  }
}

// At DTDoA's step tolerance (1e-4 m) most warm-started solves end on the chord stop of
// gn_impl: the last short step's factorisation applied to the new gradient, taken as the final
// step when under half the tolerance. Both solvers must take it at the same iterate (the same
// iteration count and estimate to 1e-9 m), and it must end within the tolerance of the tight
// minimum (seen: 3e-6 m). With the chord stop left out of the general path the estimates
// differ by 3e-6 m and this fails (the iteration counts agree: the chord step counts as one,
// like the final step under the tolerance it replaces).
TEST(FixedTdoa, TheChordStopEndsBothSolversAlikeAndWithinTheTolerance) {
  WarmStarts warm(announced(20261222));
  constexpr int kTags = 1000;
  constexpr double kTol_m = 1e-4;
  for (Mode m : {Mode::k3d, Mode::kKnownHeight}) {
    Options loose = options(m), tight = options(m);
    loose.step_tolerance_m = kTol_m;
    int compared = 0, mismatches = 0;
    double max_general = 0, max_tight = 0, max_cov = 0;
    for (int t = 0; t < kTags; ++t) {
      const auto [pb, start] = warm.next(m);
      const Result f = solve_tdoa(pb, loose, &start), g = solve_tdoa_general(pb, loose, &start);
      const Result b = solve_tdoa(pb, tight, &start);
      ASSERT_EQ(f.status, g.status) << name(m) << " case " << t;
      if (f.status != SolveStatus::kOk || b.status != SolveStatus::kOk) continue;
      ++compared;
      mismatches += f.iterations != g.iterations;
      max_general = std::max(max_general, (f.p_world - g.p_world).norm());
      max_tight = std::max(max_tight, (f.p_world - b.p_world).norm());
      // FixedTdoa's covariance is taken at the iterate before the last step (under kTol_m),
      // the general path's after it (seen: up to 6e-4 relative).
      max_cov = std::max(max_cov, (f.cov - g.cov).norm() / g.cov.norm());
    }
    std::printf("[ chord    ] %s: %d solves, %d with another iteration count, max |dp| fixed - general %.2e m, "
                "to the 1 nm solve %.2e m, covariance %.1e relative\n",
                name(m), compared, mismatches, max_general, max_tight, max_cov);
    EXPECT_GE(compared, kTags * 99 / 100) << name(m);
    EXPECT_LE(mismatches, compared / 100) << name(m);
    EXPECT_LT(max_general, kAgree_m) << name(m);
    EXPECT_LT(max_tight, kTol_m) << name(m);
    EXPECT_LT(max_cov, 1e-3) << name(m);
  }
}

// FixedTdoaLinearization from a converged solve: h is what the model predicts at the solution, j
// its gradient (against central differences of the distances), cov the solve's covariance; and
// predict(), the Gauss-Newton step it gives for new differences, is the solution's sensitivity
// to them: noise-free, the solution fits every difference, so Gauss-Newton's first-order change
// is the true one, here against a central difference of 1 nm solves with one difference moved
// by 1 mm.
TEST(FixedTdoa, TheLinearizationPredictsTheSolutionsChangeWithItsDifferences) {
  for (Mode m : {Mode::k3d, Mode::kPlanar, Mode::kKnownHeight}) {
    const Vec3 truth(6.1, 3.3, kHeight_m);
    std::vector<FixedTdoaObs> obs;
    const Vec3 p = expected(truth, m);
    const auto frame = [&](const Vec3& a) { return m == Mode::kPlanar ? Vec3(a.x(), a.y(), 0) : a; };
    for (std::size_t k = 1; k < kLab.size(); ++k)
      obs.push_back({kLab[k], dist(p, kLab[k], m) - dist(p, kLab[0], m), 0.1 * static_cast<double>(k)});
    const auto run = [&](auto solver) {
      constexpr int D = decltype(solver)::VecD::RowsAtCompileTime;
      ASSERT_EQ(solver.load(kLab[0], 0.15, obs, options(m)), SolveStatus::kOk);
      typename decltype(solver)::Linearization lin;
      const auto sol = solver.solve(nullptr, &lin);
      ASSERT_EQ(sol.status, SolveStatus::kOk) << name(m);
      ASSERT_TRUE(lin.valid) << name(m);
      EXPECT_EQ(lin.dim, D);
      ASSERT_EQ(lin.m, static_cast<int>(obs.size()));
      EXPECT_LT((lin.p_world - p).norm(), 1e-6) << name(m);
      EXPECT_EQ(lin.ref, frame(kLab[0])) << name(m);
      EXPECT_LT((lin.cov.template topLeftCorner<D, D>() - sol.cov).norm(), 1e-15) << name(m);
      EXPECT_LT((solver.predict(lin) - lin.p_world).norm(), 1e-9) << name(m);  // its own differences: no step
      double max_h = 0, max_j = 0, max_k = 0;
      constexpr double kEps_m = 1e-3, kStep_m = 1e-6;
      const auto h_at = [&](const Vec3& q, int k) { return dist(q, kLab[k + 1], m) - dist(q, kLab[0], m); };
      for (int k = 0; k < lin.m; ++k) {
        const auto& row = lin.rows[k];
        max_h = std::max(max_h, std::abs(row.h - h_at(lin.p_world, k)));
        for (int i = 0; i < D; ++i) {
          Vec3 e = Vec3::Zero();
          e(i) = kStep_m;
          max_j = std::max(max_j, std::abs(row.j[i] - (h_at(lin.p_world + e, k) - h_at(lin.p_world - e, k)) / (2 * kStep_m)));
        }
        EXPECT_EQ(Vec3(row.ax, row.ay, row.az), frame(kLab[k + 1])) << name(m);
        Vec3 side[2], predicted[2];
        for (int sgn = 0; sgn < 2; ++sgn) {
          std::vector<FixedTdoaObs> moved = obs;
          moved[static_cast<std::size_t>(k)].ddiff_m += sgn ? kEps_m : -kEps_m;
          ASSERT_EQ(solver.load(kLab[0], 0.15, moved), SolveStatus::kOk);
          predicted[sgn] = solver.predict(lin);
          const auto s2 = solver.solve(&lin.p_world);
          ASSERT_EQ(s2.status, SolveStatus::kOk) << name(m);
          side[sgn] = solver.to_world(s2.p);
        }
        const Vec3 numeric = (side[1] - side[0]) / (2 * kEps_m);
        const Vec3 linear = (predicted[1] - predicted[0]) / (2 * kEps_m);
        max_k = std::max(max_k, (linear - numeric).cwiseAbs().maxCoeff());
      }
      std::printf("[ linear   ] %s: |h - model| max %.1e m, |j - central difference| max %.1e, |dp/ddelta "
                  "predicted - solved| max %.1e\n", name(m), max_h, max_j, max_k);
      EXPECT_LT(max_h, 1e-9) << name(m);
      EXPECT_LT(max_j, 1e-8) << name(m);
      EXPECT_LT(max_k, 1e-4) << name(m);
    };
    if (m == Mode::k3d) run(FixedTdoa<3>{});
    else run(FixedTdoa<2>{});
  }
}

// A tag's next cycle: solve(lin) takes the step the last solve's linear model predicts before
// evaluating anything. It must end where solve(&lin.p_world) ends (both within the tolerance of the
// 1 nm solve), and a prediction it refuses leaves exactly solve(&lin.p_world)'s path, one iteration
// later. Each case is one static tag over two cycles with independent noise.
TEST(FixedTdoa, ASolveFromTheLastLinearizationEndsWhereASolveFromItsPointEnds) {
  WarmStarts warm(announced(20261223));
  constexpr int kTags = 1000;
  constexpr double kTol_m = 1e-4;
  for (Mode m : {Mode::k3d, Mode::kKnownHeight}) {
    Options loose = options(m), tight = options(m);
    loose.step_tolerance_m = kTol_m;
    const auto run = [&](auto solver) {
      using Solver = decltype(solver);
      int compared = 0, refused = 0, far = 0;
      double it_lin = 0, it_point = 0, max_tight = 0;
      for (int t = 0; t < kTags; ++t) {
        // Cycle 1, then cycle 2 of the same tag: the same truth, new noise.
        const auto [pb1, start] = warm.next(m);
        std::vector<double> noise;
        for (std::size_t i = 0; i < kLab.size(); ++i) noise.push_back(WarmStarts::kToaSigma_m * warm.rng.normal());
        const TdoaProblem pb2 = make(kLab, warm.truth, m, 0, true, noise,
                                     std::vector<double>(kLab.size(), WarmStarts::kToaSigma_m));
        typename Solver::Linearization lin;
        ASSERT_EQ(solver.load(pb1, loose), SolveStatus::kOk);
        if (solver.solve(&start, &lin).status != SolveStatus::kOk) continue;
        ASSERT_TRUE(lin.valid);
        ASSERT_EQ(solver.load(pb2, loose), SolveStatus::kOk);
        const auto a = solver.solve(lin), b = solver.solve(&lin.p_world);
        ASSERT_EQ(solver.load(pb2, tight), SolveStatus::kOk);
        const auto c = solver.solve(&lin.p_world);
        if (a.status != SolveStatus::kOk || b.status != SolveStatus::kOk || c.status != SolveStatus::kOk) continue;
        ++compared;
        it_lin += a.iterations;
        it_point += b.iterations;
        if (a.p == b.p) {
          ++refused;
          EXPECT_EQ(a.iterations, b.iterations + 1) << name(m) << " case " << t;
        }
        const double d = (a.p - c.p).norm();
        far += d > 1e-3;  // another minimum (ambiguous geometry): counted, not compared
        if (d <= 1e-3) max_tight = std::max(max_tight, d);
      }
      std::printf("[ from lin ] %s: %d solves, %.2f iterations from the linearization (the predicted step one of "
                  "them), %.2f from its point; %d refused, %d at another minimum, max |dp| to the 1 nm solve %.2e m\n",
                  name(m), compared, it_lin / compared, it_point / compared, refused, far, max_tight);
      EXPECT_GE(compared, kTags * 98 / 100) << name(m);
      EXPECT_LE(far, compared / 200) << name(m);
      EXPECT_LT(max_tight, kTol_m) << name(m);
      EXPECT_LT(refused, compared / 10) << name(m);
    };
    if (m == Mode::k3d) run(FixedTdoa<3>{});
    else run(FixedTdoa<2>{});
  }
}

// solve(lin) falls back to solve(&lin.p_world) exactly when its prediction cannot be used: taken on
// other anchors (or another reference or height), or a step that raises the cost (here a model
// turned around); and to the closed-form start when it is not valid.
TEST(FixedTdoa, ALinearizationThatDoesNotApplyLeavesThePlainSolve) {
  uwb::Rng rng(11);
  std::printf("[ seed     ] 11\n");
  std::vector<double> noise;
  for (std::size_t i = 0; i < kLab.size(); ++i) noise.push_back(0.1 * rng.normal());
  const std::vector<double> sigma(kLab.size(), 0.1);
  const Options o;
  FixedTdoa<3> s;
  const TdoaProblem pb = make(kLab, Vec3(6, 3, 1.2), Mode::k3d, 0, true, noise, sigma);
  ASSERT_EQ(s.load(pb, o), SolveStatus::kOk);
  FixedTdoa<3>::Linearization lin;
  const Vec3 start(5, 4, 1.5);
  ASSERT_EQ(s.solve(&start, &lin).status, SolveStatus::kOk);
  ASSERT_TRUE(lin.valid);
  const auto same = [](const FixedSolution<3>& a, const FixedSolution<3>& b) {
    return a.status == b.status && a.p == b.p && a.cov == b.cov && a.iterations == b.iterations;
  };
  // Other anchors: A3 moved 1 cm.
  std::vector<Vec3> moved = kLab;
  moved[3].x() += 0.01;
  TdoaProblem other = make(moved, Vec3(6.2, 3.1, 1.1), Mode::k3d, 0, true, noise, sigma);
  ASSERT_EQ(s.load(other, o), SolveStatus::kOk);
  EXPECT_TRUE(same(s.solve(lin), s.solve(&lin.p_world)));
  // Another reference (A1), the same anchors otherwise.
  other = make(kLab, Vec3(6.2, 3.1, 1.1), Mode::k3d, 1, true, noise, sigma);
  ASSERT_EQ(s.load(other, o), SolveStatus::kOk);
  EXPECT_TRUE(same(s.solve(lin), s.solve(&lin.p_world)));
  EXPECT_EQ(s.predict(lin), lin.p_world);  // (other anchors: no prediction)
  // The right anchors, a model that points the wrong way: refused, one iteration later.
  other = make(kLab, Vec3(6.3, 3.2, 1.0), Mode::k3d, 0, true, noise, sigma);
  ASSERT_EQ(s.load(other, o), SolveStatus::kOk);
  FixedTdoa<3>::Linearization wrong = lin;
  for (auto& row : wrong.rows)
    for (double& v : row.j) v *= -3;
  const auto refused = s.solve(wrong), plain = s.solve(&lin.p_world);
  EXPECT_EQ(refused.p, plain.p);
  EXPECT_EQ(refused.iterations, plain.iterations + 1);
  const auto kept = s.solve(lin);  // the true model: kept, and the same minimum
  EXPECT_EQ(kept.status, SolveStatus::kOk);
  EXPECT_NE(kept.p, plain.p);
  EXPECT_LT((kept.p - plain.p).norm(), 1e-6);
  // assign() keeps the rows in use: the copy predicts as the original does.
  FixedTdoa<3>::Linearization copy;
  copy.assign(lin);
  EXPECT_EQ(s.solve(copy).p, kept.p);
  // Not valid: the closed-form start, as solve() without a start.
  FixedTdoa<3>::Linearization none;
  EXPECT_TRUE(same(s.solve(none), s.solve()));
  // A solve that does not converge leaves its output not valid.
  Options one = o;
  one.max_iterations = 1;
  ASSERT_EQ(s.load(other, one), SolveStatus::kOk);
  FixedTdoa<3>::Linearization out = lin;
  EXPECT_NE(s.solve(&start, &out).status, SolveStatus::kOk);
  EXPECT_FALSE(out.valid);
}

TEST(FixedTdoa, ZeroAllocationsPerSolve) {
#ifndef UWB_COUNT_MALLOC
  GTEST_SKIP() << "malloc not interposable here";
#else
  uwb::Rng rng(5);
  std::vector<double> noise;
  for (std::size_t i = 0; i < kLab.size(); ++i) noise.push_back(0.1 * rng.normal());
  const std::vector<double> sigma(kLab.size(), 0.1);
  const TdoaProblem pb3 = make(kLab, Vec3(6, 3, 1.2), Mode::k3d, 0, true, noise, sigma);
  const TdoaProblem pb2 = make(kLab, Vec3(6, 3, 1.2), Mode::kKnownHeight, 0, false, noise, sigma);
  std::vector<FixedTdoaObs> obs;
  for (const auto& p : pb3.pairs) obs.push_back({kLab[p.b], p.ddiff_m, 0.1});
  const Options o3, o2 = options(Mode::kKnownHeight);
  FixedTdoa<3> s3;
  FixedTdoa<2> s2;
  const Vec3 start(1, 1, 1);
  FixedTdoa<3>::Linearization lin3, lin3b;
  double sink = 0;
  const long before = g_mallocs.load();
  for (int k = 0; k < 100; ++k) {
    s3.load(pb3, o3);
    sink += s3.solve().p.sum() + s3.linear().p.sum() + s3.solve(&start).p.sum();
    s3.load(kLab[0], 0.1, obs, o3);
    sink += s3.solve(nullptr, &lin3).p.sum() + s3.solve(lin3, &lin3b).p.sum();
    s2.load(pb2, o2);
    sink += s2.solve().p.sum() + s2.linear().p.sum();
  }
  const long during = g_mallocs.load() - before;
  EXPECT_EQ(during, 0) << "allocations in 100 x 7 fixed TDoA solves";
  EXPECT_TRUE(std::isfinite(sink));
  // The routed solve_tdoa allocates only the Result's two vectors (the general path: dozens).
  const long b2 = g_mallocs.load();
  const Result r = solve_tdoa(pb3, o3);
  const long routed = g_mallocs.load() - b2;
  const long b3 = g_mallocs.load();
  const Result rg = solve_tdoa_general(pb3, o3);
  const long general = g_mallocs.load() - b3;
  std::printf("[ allocs   ] routed solve_tdoa %ld, general path %ld per solve\n", routed, general);
  EXPECT_LE(routed, 2);
  EXPECT_EQ(r.status, SolveStatus::kOk);
  EXPECT_EQ(rg.status, SolveStatus::kOk);
#endif
}

}  // namespace
}  // namespace uwb::solve
