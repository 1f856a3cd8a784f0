// Range multilateration: noise-free recovery (linear, WLS, GN, LM; 2-D, 3-D, known height;
// inside and outside the hull), every degenerate status, and Monte-Carlo checks against the
// CRLB and the thesis's LLS-vs-NLLS bias behaviour (Fig. 3.7).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "seed.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/solve/dop.hpp"
#include "uwb/solve/multilateration.hpp"

namespace uwb::solve {
namespace {

constexpr double kExact_m = 1e-9;

std::vector<RangeObs> ranges(const std::vector<Vec3>& anchors, const Vec3& p, double sigma = 0.1,
                             std::optional<double> height = {}, bool planar = false) {
  std::vector<RangeObs> obs;
  for (const Vec3& a : anchors) {
    Vec3 d = p - a;
    if (planar) d.z() = 0;
    if (height) d.z() = *height - a.z();
    obs.push_back({a, d.norm(), sigma});
  }
  return obs;
}

const std::vector<Vec3> kRoom = {{0, 0, 0.2}, {8, 0, 2.8}, {8, 6, 0.3}, {0, 6, 2.6},
                                 {4, -1, 1.5}, {4, 7, 2.9}};

bool finite_result(const Result& r) {
  return r.p_world.allFinite() && r.cov.allFinite() && r.residuals_m.allFinite() &&
         r.weights.allFinite() && std::isfinite(r.cost);
}

using Solver = Result (*)(std::span<const RangeObs>, const Options&);
Result gn(std::span<const RangeObs> o, const Options& opt) { return solve_gauss_newton(o, opt); }
Result lm(std::span<const RangeObs> o, const Options& opt) {
  return solve_levenberg_marquardt(o, opt);
}
struct Named {
  const char* name;
  Solver f;
};
const Named kAll[] = {{"linear", &solve_linear}, {"wls", &solve_wls}, {"gn", &gn}, {"lm", &lm}};

TEST(Multilateration, NoiseFree3DInsideAndOutsideHull) {
  for (const Vec3& truth : {Vec3(3.1, 2.2, 1.1), Vec3(15.0, -9.0, 4.0), Vec3(0.5, 5.0, -3.0)}) {
    const auto obs = ranges(kRoom, truth);
    for (const Named& s : kAll) {
      SCOPED_TRACE(s.name);
      const Result r = s.f(obs, {});
      ASSERT_EQ(r.status, SolveStatus::kOk);
      EXPECT_LT((r.p_world - truth).norm(), kExact_m) << r.p_world.transpose();
      EXPECT_LT(r.residuals_m.cwiseAbs().maxCoeff(), kExact_m);
      EXPECT_GT(r.cov.trace(), 0);
      EXPECT_EQ(r.n_used, 6);
    }
  }
}

TEST(Multilateration, NoiseFree2DPlanar) {
  const std::vector<Vec3> a = {{0, 0, 5}, {10, 0, -2}, {10, 8, 1}, {0, 8, 0}};
  Options o;
  o.dim = 2;
  for (const Vec3& truth : {Vec3(2.5, 6.0, 0), Vec3(-7.0, 20.0, 0)}) {
    const auto obs = ranges(a, truth, 0.1, {}, /*planar=*/true);
    for (const Named& s : kAll) {
      SCOPED_TRACE(s.name);
      const Result r = s.f(obs, o);
      ASSERT_EQ(r.status, SolveStatus::kOk);
      EXPECT_LT((r.p_world - truth).norm(), kExact_m);
      EXPECT_EQ(r.cov.row(2).norm(), 0);
    }
  }
}

TEST(Multilateration, NoiseFreeKnownHeight) {
  // Three planar anchors on a UAV-like frame plus one, ranges 3-D, tag on a known plane z = -1.3.
  const std::vector<Vec3> a = {{0, 0, 0}, {0.6, 0, 0.1}, {0.3, 0.5, -0.1}, {-0.4, 0.3, 0.2}};
  Options o;
  o.dim = 2;
  o.known_height_m = -1.3;
  const Vec3 truth(3.0, 0.7, -1.3);
  const auto obs = ranges(a, truth, 0.05, o.known_height_m);
  for (const Named& s : kAll) {
    SCOPED_TRACE(s.name);
    const Result r = s.f(obs, o);
    ASSERT_EQ(r.status, SolveStatus::kOk);
    EXPECT_LT((r.p_world - truth).norm(), 1e-8);  // far outside a 0.7 m frame
    EXPECT_DOUBLE_EQ(r.p_world.z(), -1.3);
  }
}

TEST(Multilateration, RepeatedAnchorsUseAllMeasurements) {
  // Reference anchor measured three times, another twice; noise-free must still be exact and
  // noisy repeated measurements must shrink the covariance.
  const Vec3 truth(2, 3, 1);
  auto obs = ranges(kRoom, truth);
  obs.insert(obs.begin() + 1, obs[0]);
  obs.push_back(obs[0]);
  obs.push_back(obs[3]);
  for (const Named& s : kAll) {
    SCOPED_TRACE(s.name);
    const Result r = s.f(obs, {});
    ASSERT_EQ(r.status, SolveStatus::kOk);
    EXPECT_LT((r.p_world - truth).norm(), kExact_m);
    EXPECT_EQ(r.residuals_m.size(), 9);
  }
}

TEST(Multilateration, CollinearIn2DIsDegenerateForLinear) {
  const std::vector<Vec3> a = {{0, 0, 0}, {3, 0, 0}, {7, 0, 0}, {9, 0, 0}};
  Options o;
  o.dim = 2;
  const Vec3 truth(4, 3, 0);
  const auto obs = ranges(a, truth, 0.1, {}, true);
  EXPECT_EQ(solve_linear(obs, o).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(solve_wls(obs, o).status, SolveStatus::kDegenerateGeometry);
  EXPECT_TRUE(finite_result(solve_linear(obs, o)));
  // NLLS: the lifted start (towards +y, the origin lies on the line) reaches the truth since J
  // is full rank off the line.
  const Result r = solve_gauss_newton(obs, o);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_LT((r.p_world - truth).norm(), kExact_m);
  // Tag on the line: J is rank one there.
  const auto on_line = ranges(a, Vec3(5, 0, 0), 0.1, {}, true);
  const Result d = solve_gauss_newton(on_line, o);
  EXPECT_EQ(d.status, SolveStatus::kDegenerateGeometry);
  EXPECT_TRUE(finite_result(d));
  EXPECT_EQ(d.cov.norm(), 0);
}

TEST(Multilateration, CoplanarIn3DLinearDegenerateNllsSolves) {
  // Four anchors on a ceiling at z = 3; the tag below. Linear 3-D is degenerate; GN/LM start
  // from the lifted plane solution (towards the origin side, i.e. down) and converge.
  const std::vector<Vec3> a = {{0, 0, 3}, {6, 0, 3}, {6, 5, 3}, {0, 5, 3}, {3, 2, 3}};
  const Vec3 truth(2, 1.5, 1.0);
  const auto obs = ranges(a, truth);
  EXPECT_EQ(solve_linear(obs, {}).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(solve_wls(obs, {}).status, SolveStatus::kDegenerateGeometry);
  for (Result r : {solve_gauss_newton(obs, {}), solve_levenberg_marquardt(obs, {})}) {
    ASSERT_EQ(r.status, SolveStatus::kOk);
    EXPECT_LT((r.p_world - truth).norm(), kExact_m);
    EXPECT_GT(r.cov(2, 2), 0);
  }
  // The mirror solution is reached from a start above the plane.
  const Vec3 above(2, 1.5, 5.0);
  const Result m = solve_gauss_newton(obs, {}, &above);
  ASSERT_EQ(m.status, SolveStatus::kOk);
  EXPECT_LT((m.p_world - Vec3(2, 1.5, 5.0)).norm(), kExact_m);
  // Tag in the anchors' plane: J^T J is rank two.
  const Result d = solve_gauss_newton(ranges(a, Vec3(2, 1.5, 3.0)), {});
  EXPECT_EQ(d.status, SolveStatus::kDegenerateGeometry);
  EXPECT_TRUE(finite_result(d));
}

TEST(Multilateration, TooFewAndDuplicateAnchors) {
  const Vec3 truth(1, 2, 1);
  auto obs = ranges({kRoom[0], kRoom[1], kRoom[2]}, truth);
  for (const Named& s : kAll) {
    SCOPED_TRACE(s.name);
    EXPECT_EQ(s.f(obs, {}).status, SolveStatus::kTooFewMeasurements);
    EXPECT_EQ(s.f({}, {}).status, SolveStatus::kTooFewMeasurements);
    // Six measurements but only three distinct anchors.
    auto dup = obs;
    dup.insert(dup.end(), obs.begin(), obs.end());
    const Result r = s.f(dup, {});
    EXPECT_EQ(r.status, SolveStatus::kTooFewMeasurements);
    EXPECT_TRUE(finite_result(r));
    EXPECT_EQ(r.residuals_m.size(), 6);
  }
}

TEST(Multilateration, TagOnAnchorNeverNaN) {
  for (int k = 0; k < 3; ++k) {  // on the reference anchor and on others
    const Vec3 truth = kRoom[static_cast<std::size_t>(k * 2)];
    const auto obs = ranges(kRoom, truth);
    for (const Named& s : kAll) {
      SCOPED_TRACE(std::string(s.name) + " anchor " + std::to_string(k * 2));
      const Result r = s.f(obs, {});
      EXPECT_TRUE(finite_result(r));
      ASSERT_EQ(r.status, SolveStatus::kOk);
      EXPECT_LT((r.p_world - truth).norm(), 1e-7);
    }
    const Result g = solve_gauss_newton(obs, {}, &truth);  // start exactly on the anchor
    EXPECT_TRUE(finite_result(g));
    EXPECT_EQ(g.status, SolveStatus::kOk);
    EXPECT_LT((g.p_world - truth).norm(), kExact_m);
  }
}

TEST(Multilateration, InvalidInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto good = ranges(kRoom, Vec3(1, 1, 1));
  for (const Named& s : kAll) {
    SCOPED_TRACE(s.name);
    for (int what = 0; what < 5; ++what) {
      auto obs = good;
      if (what == 0) obs[2].range_m = nan;
      if (what == 1) obs[1].anchor.y() = inf;
      if (what == 2) obs[3].sigma_m = 0;
      if (what == 3) obs[4].sigma_m = -0.1;
      if (what == 4) obs[0].sigma_m = nan;
      const Result r = s.f(obs, {});
      EXPECT_EQ(r.status, SolveStatus::kInvalidInput) << what;
      EXPECT_TRUE(finite_result(r)) << what;
    }
  }
  const Vec3 bad(nan, 0, 0);
  EXPECT_EQ(solve_gauss_newton(good, {}, &bad).status, SolveStatus::kInvalidInput);
  Options o;
  o.dim = 4;  // programmer error
  EXPECT_THROW(solve_linear(good, o), uwb::PreconditionError);
}

TEST(Multilateration, DivergedAndMaxIterations) {
  const Vec3 truth(3, 2, 1);
  const auto obs = ranges(kRoom, truth);
  Options tiny;
  tiny.max_distance_m = 1e-3;
  for (Result r : {solve_gauss_newton(obs, tiny), solve_levenberg_marquardt(obs, tiny)}) {
    EXPECT_EQ(r.status, SolveStatus::kDiverged);
    EXPECT_TRUE(finite_result(r));
    EXPECT_EQ(r.cov.norm(), 0);
  }
  Options one;
  one.max_iterations = 1;
  const Vec3 far(80, -60, 40);
  for (Result r : {solve_gauss_newton(obs, one, &far), solve_levenberg_marquardt(obs, one, &far)}) {
    EXPECT_EQ(r.status, SolveStatus::kMaxIterations);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_TRUE(finite_result(r));
  }
  // From the same far start with the default budget both converge to the truth.
  EXPECT_LT((solve_gauss_newton(obs, {}, &far).p_world - truth).norm(), kExact_m);
  EXPECT_LT((solve_levenberg_marquardt(obs, {}, &far).p_world - truth).norm(), kExact_m);
}

// CRLB of ranges at p with equal sigma (dop.hpp; its own tests check it in closed form).
Mat3 crlb(const std::vector<Vec3>& anchors, const Vec3& p, double sigma) {
  SolveStatus st = SolveStatus::kInvalidInput;
  const Mat3 c = range_crlb(anchors, std::vector<double>(anchors.size(), sigma), p, {}, &st);
  EXPECT_EQ(st, SolveStatus::kOk);
  return c;
}

TEST(MultilaterationMonteCarlo, NllsCovarianceMatchesCrlb) {
  const std::uint64_t seed = 20260314;
  uwb::test::print_seed(seed);
  RecordProperty("seed", std::to_string(seed));
  uwb::Rng rng(seed);
  const double sigma = 0.1;
  const std::vector<Vec3> a = {{0, 0, 0}, {6, 0, 3}, {6, 6, 0}, {0, 6, 3}, {3, -1, 1.5}};
  const Vec3 truth(3, 3, 1.5);
  const Mat3 C = crlb(a, truth, sigma);
  const int trials = 4000;
  Mat3 S_gn = Mat3::Zero(), S_lin = Mat3::Zero(), S_wls = Mat3::Zero();
  Mat3 cov_lin = Mat3::Zero(), cov_wls = Mat3::Zero();
  for (int t = 0; t < trials; ++t) {
    auto obs = ranges(a, truth, sigma);
    for (auto& o : obs) o.range_m += sigma * rng.normal();
    const Result g = solve_gauss_newton(obs, {});
    const Result l = solve_linear(obs, {});
    const Result w = solve_wls(obs, {});
    ASSERT_EQ(g.status, SolveStatus::kOk);
    const Vec3 eg = g.p_world - truth, el = l.p_world - truth, ew = w.p_world - truth;
    S_gn += eg * eg.transpose() / trials;
    S_lin += el * el.transpose() / trials;
    S_wls += ew * ew.transpose() / trials;
    cov_lin += l.cov / trials;
    cov_wls += w.cov / trials;
  }
  const double ratio = S_gn.trace() / C.trace();
  std::printf("[ MC       ] trace ratios vs CRLB: GN %.3f  WLS %.3f  LLS %.3f; "
              "reported/sample cov: LLS %.3f WLS %.3f\n",
              ratio, S_wls.trace() / C.trace(), S_lin.trace() / C.trace(),
              cov_lin.trace() / S_lin.trace(), cov_wls.trace() / S_wls.trace());
  EXPECT_NEAR(ratio, 1.0, 0.10);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(S_gn(k, k) / C(k, k), 1.0, 0.10) << k;
  // The linear estimators' reported (propagated) covariances are honest to first order.
  EXPECT_NEAR(cov_lin.trace() / S_lin.trace(), 1.0, 0.15);
  EXPECT_NEAR(cov_wls.trace() / S_wls.trace(), 1.0, 0.15);
  // And the linear solve is no better than the bound.
  EXPECT_GE(S_lin.trace() / C.trace(), 0.95);
}

TEST(MultilaterationMonteCarlo, CommonBiasHurtsLinearMoreThanNlls) {
  // Thesis Fig. 3.7: with a +0.2 m bias on every range, LLS is worse than NLLS. Geometry: a
  // 10 m square of anchors with the tag inside it near the reference anchor (the first, at the
  // origin). Differencing squared ranges turns a common bias b into 2 b (rho_i - rho_ref) + ...
  // on each row's right-hand side, which grows with the spread between the reference range and
  // the others (large here: 1.4 m against up to 12.7 m), while in NLLS a common bias only moves
  // the solution along the sum of the anchors' unit vectors, which is short when the anchors
  // surround the tag. (Not every geometry shows it: outside the hull, where the unit vectors
  // add up, NLLS absorbs the common bias worse; measured noise-free at (12, 2): LLS 0.18 m,
  // NLLS 0.26 m.)
  const std::uint64_t seed = 7;
  uwb::test::print_seed(seed);
  RecordProperty("seed", std::to_string(seed));
  uwb::Rng rng(seed);
  const std::vector<Vec3> a = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
  Options o;
  o.dim = 2;
  const Vec3 truth(1.0, 1.0, 0);
  double e_lin = 0, e_nlls = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    auto obs = ranges(a, truth, 0.1, {}, true);
    for (auto& r : obs) r.range_m += 0.2 + 0.1 * rng.normal();
    e_lin += (solve_linear(obs, o).p_world - truth).squaredNorm() / trials;
    e_nlls += (solve_gauss_newton(obs, o).p_world - truth).squaredNorm() / trials;
  }
  std::printf("[ bias     ] RMS error LLS %.3f m, NLLS %.3f m\n", std::sqrt(e_lin),
              std::sqrt(e_nlls));
  EXPECT_GT(std::sqrt(e_lin), 1.2 * std::sqrt(e_nlls));
}

}  // namespace
}  // namespace uwb::solve
