// TDoA solvers: noise-free truth to 1e-9 m in 2-D, 3-D and known-height modes, with reference
// pairs and arbitrary pairs, inside and well outside the anchors' convex hull; the degenerate and
// invalid cases each with its status; the robust solver against an outlier.
#include "uwb/solve/tdoa.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/solve/dop.hpp"
#include "uwb/solve/robust.hpp"

namespace uwb::solve {
namespace {

constexpr double kTruthTol_m = 1e-9;

enum class Mode { k3d, kPlanar, kKnownHeight };
enum class Pairs { kRef0, kRefLast, kChain, kAll };

const char* name(Mode m) {
  return m == Mode::k3d ? "3d" : m == Mode::kPlanar ? "planar" : "known-height";
}
const char* name(Pairs p) {
  return p == Pairs::kRef0 ? "ref0" : p == Pairs::kRefLast ? "ref-last" : p == Pairs::kChain ? "chain" : "all";
}

constexpr double kHeight_m = 1.2;

Options options(Mode m) {
  Options o;
  if (m != Mode::k3d) o.dim = 2;
  if (m == Mode::kKnownHeight) o.known_height_m = kHeight_m;
  return o;
}

// 10 m square room, anchors at mixed heights so the 3-D problem is not coplanar.
std::vector<Vec3> room() {
  return {Vec3(0, 0, 0.3), Vec3(10, 0, 2.9), Vec3(10, 10, 0.4), Vec3(0, 10, 2.7), Vec3(5, -1, 1.6)};
}

/// The point the solver should return for a truth in that mode.
Vec3 expected(const Vec3& truth, Mode m) {
  if (m == Mode::kPlanar) return Vec3(truth.x(), truth.y(), 0);
  if (m == Mode::kKnownHeight) return Vec3(truth.x(), truth.y(), kHeight_m);
  return truth;
}

/// Distance as the mode measures it (planar ignores z).
double dist(const Vec3& p, const Vec3& a, Mode m) {
  if (m == Mode::kPlanar) return (p.head<2>() - a.head<2>()).norm();
  return (p - a).norm();
}

TdoaProblem make_problem(const std::vector<Vec3>& anchors, const Vec3& truth, Pairs kind, Mode m,
                         const std::vector<double>& toa_noise_m = {}) {
  TdoaProblem pb;
  pb.anchors = anchors;
  const int na = static_cast<int>(anchors.size());
  const auto add = [&](int a, int b) { pb.pairs.push_back({a, b, 0.0}); };
  switch (kind) {
    case Pairs::kRef0:
      for (int i = 1; i < na; ++i) add(0, i);
      break;
    case Pairs::kRefLast:
      for (int i = 0; i < na - 1; ++i) add(i, na - 1);  // reference as the b of each pair
      break;
    case Pairs::kChain:
      for (int i = 0; i + 1 < na; ++i) add(i + 1, i);  // no common anchor
      break;
    case Pairs::kAll:
      for (int i = 0; i < na; ++i)
        for (int j = i + 1; j < na; ++j) add(i, j);
      break;
  }
  const Vec3 p = expected(truth, m);
  for (auto& pr : pb.pairs) {
    const double na_m = toa_noise_m.empty() ? 0 : toa_noise_m[pr.a];
    const double nb_m = toa_noise_m.empty() ? 0 : toa_noise_m[pr.b];
    pr.ddiff_m = dist(p, anchors[pr.b], m) + nb_m - dist(p, anchors[pr.a], m) - na_m;
  }
  return pb;
}

std::vector<Vec3> truths(uwb::Rng& rng, bool outside, Mode m) {
  std::vector<Vec3> t;
  for (int i = 0; i < 8; ++i) {
    const double px = rng.uniform(1.0, 9.0), py = rng.uniform(1.0, 9.0), pz = rng.uniform(0.5, 2.5);
    Vec3 p(px, py, pz);
    if (outside) {  // 10-20 m out of the 10 m square, in a random direction from its centre
      const double a = rng.uniform(0, 6.283185307179586);
      const double r = 5.0 * std::sqrt(2.0) + rng.uniform(10.0, 20.0);
      p.head<2>() = Vec2(5 + r * std::cos(a), 5 + r * std::sin(a));
    }
    if (m == Mode::k3d && outside) p.z() = rng.uniform(0.5, 2.5);
    t.push_back(p);
  }
  return t;
}

// The main noise-free property: every mode, pair set, inside and outside the hull.
TEST(Tdoa, NoiseFreeTruthEverywhere) {
  const unsigned seed = 7031;
  std::printf("seed %u\n", seed);
  uwb::Rng rng(seed);
  const auto anchors = room();
  for (Mode m : {Mode::k3d, Mode::kPlanar, Mode::kKnownHeight})
    for (Pairs k : {Pairs::kRef0, Pairs::kRefLast, Pairs::kChain, Pairs::kAll})
      for (bool outside : {false, true})
        for (const Vec3& t : truths(rng, outside, m)) {
          SCOPED_TRACE(testing::Message() << name(m) << " " << name(k) << (outside ? " outside " : " inside ")
                                          << t.transpose());
          const TdoaProblem pb = make_problem(anchors, t, k, m);
          const Options o = options(m);
          const Result lin = solve_tdoa_linear(pb, o);
          ASSERT_EQ(lin.status, SolveStatus::kOk);
          EXPECT_EQ(lin.iterations, 0);
          EXPECT_LT((lin.p_world - expected(t, m)).norm(), kTruthTol_m);
          const Result gn = solve_tdoa(pb, o);
          ASSERT_EQ(gn.status, SolveStatus::kOk);
          EXPECT_LT((gn.p_world - expected(t, m)).norm(), kTruthTol_m);
          EXPECT_LT(gn.residuals_m.cwiseAbs().maxCoeff(), 1e-9);
          EXPECT_LT(gn.cost, 1e-15);
          ASSERT_EQ(gn.residuals_m.size(), static_cast<long>(pb.pairs.size()));
          // Reported covariance is the CRLB at the solution.
          const Mat3 crlb = tdoa_crlb(pb, gn.p_world, o);
          EXPECT_LT((gn.cov - crlb).norm(), 1e-9 * crlb.norm());
        }
}

// Started far away (outside, on the other side) Gauss-Newton/LM still gets there.
TEST(Tdoa, FromPoorInitialGuess) {
  const auto anchors = room();
  const Vec3 t(-12, 17, 1.0);
  const TdoaProblem pb = make_problem(anchors, t, Pairs::kRef0, Mode::kKnownHeight);
  const Vec3 start(5, 5, 0);
  const Result r = solve_tdoa(pb, options(Mode::kKnownHeight), &start);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_LT((r.p_world - expected(t, Mode::kKnownHeight)).norm(), kTruthTol_m);
}

// Equidistant from all anchors: every difference is zero and Chan's step 1 is singular; the
// spherical-intersection root carries it.
TEST(Tdoa, SquareCentreWhereChanStepOneIsSingular) {
  const std::vector<Vec3> sq = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 10, 0), Vec3(0, 10, 0)};
  const TdoaProblem pb = make_problem(sq, Vec3(5, 5, 0), Pairs::kRef0, Mode::kPlanar);
  const Result r = solve_tdoa_linear(pb, options(Mode::kPlanar));
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_LT((r.p_world - Vec3(5, 5, 0)).norm(), kTruthTol_m);
}

// Minimal case (n pairs for n unknowns): the chosen root reproduces the data.
TEST(Tdoa, MinimalCaseRootConsistentWithData) {
  const std::vector<Vec3> tri = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(3, 9, 0)};
  const unsigned seed = 99;
  std::printf("seed %u\n", seed);
  uwb::Rng rng(seed);
  for (int i = 0; i < 50; ++i) {
    const double tx = rng.uniform(-5, 15), ty = rng.uniform(-5, 15);
    const Vec3 t(tx, ty, 0);
    const TdoaProblem pb = make_problem(tri, t, Pairs::kRef0, Mode::kPlanar);
    const Result r = solve_tdoa(pb, options(Mode::kPlanar));
    if (r.status == SolveStatus::kDegenerateGeometry) continue;  // on a singular hyperbola branch
    ASSERT_EQ(r.status, SolveStatus::kOk) << t.transpose();
    EXPECT_LT(r.residuals_m.cwiseAbs().maxCoeff(), 1e-8) << t.transpose();
  }
}

// A tag exactly on an anchor (the reference or another one) must not NaN.
TEST(Tdoa, TagOnAnchorIsFinite) {
  const auto anchors = room();
  for (int on : {0, 2})
    for (Mode m : {Mode::k3d, Mode::kPlanar}) {
      const Vec3 t = anchors[on];
      const TdoaProblem pb = make_problem(anchors, t, Pairs::kRef0, m);
      for (const Result& r : {solve_tdoa_linear(pb, options(m)), solve_tdoa(pb, options(m))}) {
        EXPECT_TRUE(r.p_world.allFinite());
        EXPECT_TRUE(r.cov.allFinite());
        EXPECT_TRUE(r.residuals_m.allFinite());
        EXPECT_EQ(r.status, SolveStatus::kOk) << on << " " << name(m);
        EXPECT_LT((r.p_world - expected(t, m)).norm(), 1e-6) << on << " " << name(m);
      }
    }
}

TEST(Tdoa, GivenCovarianceEqualsModel) {
  const auto anchors = room();
  std::vector<double> noise = {0.05, -0.02, 0.01, 0.03, -0.04};
  TdoaProblem pb = make_problem(anchors, Vec3(3, 4, 1), Pairs::kChain, Mode::k3d, noise);
  pb.anchor_sigma_m = {0.1, 0.2, 0.1, 0.3, 0.15};
  const Result a = solve_tdoa(pb);
  pb.covariance = tdoa_covariance(pb);
  const Result b = solve_tdoa(pb);
  ASSERT_EQ(a.status, SolveStatus::kOk);
  EXPECT_LT((a.p_world - b.p_world).norm(), 1e-12);
  // The covariance formula on a hand case: pairs (0,1) and (0,2) share anchor 0; (1,2) vs (0,1):
  // cov(d_12, d_01) = -s_1^2.
  TdoaProblem h;
  h.anchors = anchors;
  h.anchor_sigma_m = {1, 2, 3, 4, 5};
  h.pairs = {{0, 1, 0}, {0, 2, 0}, {1, 2, 0}};
  const MatX C = tdoa_covariance(h);
  EXPECT_DOUBLE_EQ(C(0, 0), 1 + 4);
  EXPECT_DOUBLE_EQ(C(0, 1), 1);
  EXPECT_DOUBLE_EQ(C(2, 0), -4);
  EXPECT_DOUBLE_EQ(C(2, 1), 9);
  EXPECT_DOUBLE_EQ(C(2, 2), 4 + 9);
}

TEST(Tdoa, DegenerateAndInvalidCasesReturnTheirStatus) {
  const auto anchors = room();
  const Options o3;
  // Too few: 2 pairs in 3-D; pairs that only repeat one difference.
  TdoaProblem few = make_problem(anchors, Vec3(3, 3, 1), Pairs::kRef0, Mode::k3d);
  few.pairs.resize(2);
  EXPECT_EQ(solve_tdoa(few, o3).status, SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(solve_tdoa_linear(few, o3).status, SolveStatus::kTooFewMeasurements);
  TdoaProblem rep = few;
  rep.pairs = {few.pairs[0], few.pairs[0], few.pairs[0]};
  EXPECT_EQ(solve_tdoa(rep, o3).status, SolveStatus::kTooFewMeasurements);
  // Collinear anchors in 2-D (a tag on their line).
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(9, 0, 0), Vec3(15, 0, 0)};
  const TdoaProblem col = make_problem(line, Vec3(6, 0, 0), Pairs::kRef0, Mode::kPlanar);
  EXPECT_EQ(solve_tdoa_linear(col, options(Mode::kPlanar)).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(solve_tdoa(col, options(Mode::kPlanar)).status, SolveStatus::kDegenerateGeometry);
  // Coplanar anchors in 3-D: the closed form cannot see z.
  std::vector<Vec3> flat = anchors;
  for (Vec3& a : flat) a.z() = 2.5;
  const TdoaProblem fl = make_problem(flat, Vec3(3, 4, 1), Pairs::kRef0, Mode::k3d);
  EXPECT_EQ(solve_tdoa_linear(fl, o3).status, SolveStatus::kDegenerateGeometry);
  // Duplicated anchors: all at one point.
  const std::vector<Vec3> dup(5, Vec3(1, 1, 1));
  const TdoaProblem du = make_problem(dup, Vec3(3, 4, 1), Pairs::kRef0, Mode::k3d);
  EXPECT_EQ(solve_tdoa(du, o3).status, SolveStatus::kDegenerateGeometry);
  // Diverged: the solution is beyond max_distance_m from the anchors' centroid.
  Options near = o3;
  near.max_distance_m = 5.0;
  const TdoaProblem far = make_problem(anchors, Vec3(30, 30, 1), Pairs::kRef0, Mode::k3d);
  const Result dv = solve_tdoa(far, near);
  EXPECT_EQ(dv.status, SolveStatus::kDiverged);
  EXPECT_TRUE(dv.p_world.allFinite());
  EXPECT_EQ(dv.cov, Mat3::Zero());
  // Max iterations: one iteration from a far start.
  Options one = o3;
  one.max_iterations = 1;
  const Vec3 start(40, -30, 5);
  const TdoaProblem ok = make_problem(anchors, Vec3(3, 4, 1), Pairs::kRef0, Mode::k3d);
  EXPECT_EQ(solve_tdoa(ok, one, &start).status, SolveStatus::kMaxIterations);
  // Invalid input.
  const auto invalid = [&](auto edit) {
    TdoaProblem b = ok;
    edit(b);
    const Result r = solve_tdoa(b, o3);
    EXPECT_TRUE(r.p_world.allFinite());
    return r.status;
  };
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.pairs[1].ddiff_m = NAN; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.anchors[2].x() = INFINITY; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.anchor_sigma_m = {1, 1, 0, 1, 1}; }),
            SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.anchor_sigma_m = {1, 1}; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.pairs[0].b = 7; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.pairs[0].a = b.pairs[0].b; }), SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.covariance = MatX::Identity(2, 2); }),
            SolveStatus::kInvalidInput);
  EXPECT_EQ(invalid([](TdoaProblem& b) { b.covariance = -MatX::Identity(4, 4); }),
            SolveStatus::kInvalidInput);
  Options bad;
  bad.dim = 3;
  bad.known_height_m = 1.0;
  EXPECT_EQ(solve_tdoa(ok, bad).status, SolveStatus::kInvalidInput);
  const Vec3 nan_start(NAN, 0, 0);
  EXPECT_EQ(solve_tdoa(ok, o3, &nan_start).status, SolveStatus::kInvalidInput);
}

// One anchor's time of arrival is 2 m late (NLoS-like): the robust solver rejects the pair that
// carries it and recovers the truth from the rest; the plain solver does not.
TEST(TdoaRobust, RejectsOutlierAnchor) {
  const unsigned seed = 4242;
  std::printf("seed %u\n", seed);
  uwb::Rng rng(seed);
  std::vector<Vec3> anchors = room();
  anchors.emplace_back(-1, 5, 2.0);
  anchors.emplace_back(11, 5, 0.8);
  const double sigma = 0.05;
  std::vector<double> noise(anchors.size());
  for (double& v : noise) v = sigma * rng.normal();
  noise[3] += 2.0;
  const Vec3 t(4, 6, 1.3);
  TdoaProblem pb = make_problem(anchors, t, Pairs::kRef0, Mode::k3d, noise);
  pb.anchor_sigma_m.assign(anchors.size(), sigma);
  const Result plain = solve_tdoa(pb);
  const Result rob = solve_tdoa_robust(pb);
  ASSERT_TRUE(usable(rob.status)) << to_string(rob.status);
  ASSERT_EQ(rob.rejected.size(), 1u);
  EXPECT_EQ(rob.rejected[0], 2);  // pair (0, 3)
  EXPECT_EQ(rob.weights(2), 0.0);
  EXPECT_EQ(rob.n_used, static_cast<int>(pb.pairs.size()) - 1);
  EXPECT_EQ(rob.residuals_m.size(), static_cast<long>(pb.pairs.size()));
  EXPECT_GT(std::abs(rob.residuals_m(2)), 1.0);  // against the robust estimate
  EXPECT_LT((rob.p_world - t).norm(), 0.3);
  EXPECT_GT((plain.p_world - t).norm(), 2.0 * (rob.p_world - t).norm());
  for (Loss l : {Loss::kHuber, Loss::kCauchy, Loss::kTukey}) {
    RobustOptions ro;
    ro.loss = l;
    ro.k = l == Loss::kHuber ? 1.345 : l == Loss::kCauchy ? 2.385 : 4.685;
    const Result r = solve_tdoa_robust(pb, {}, ro);
    ASSERT_TRUE(usable(r.status));
    EXPECT_LT((r.p_world - t).norm(), 0.3) << static_cast<int>(l);
  }
  // Clean data: nothing rejected, all weights near one, same answer as the plain solver.
  noise[3] -= 2.0;
  TdoaProblem clean = make_problem(anchors, t, Pairs::kRef0, Mode::k3d, noise);
  clean.anchor_sigma_m.assign(anchors.size(), sigma);
  const Result rc = solve_tdoa_robust(clean);
  ASSERT_TRUE(usable(rc.status));
  EXPECT_TRUE(rc.rejected.empty());
  RobustOptions bad;
  bad.gate_sigma = -1;
  // Robust options are set by the program: a broken one is a precondition (as for solve_robust).
  EXPECT_THROW(solve_tdoa_robust(clean, {}, bad), PreconditionError);
}

}  // namespace
}  // namespace uwb::solve
