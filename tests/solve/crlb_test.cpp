// Cramer-Rao lower bounds: range_crlb against sigma^2 (P^T P)^-1 and the hand Fisher matrix;
// tdoa_crlb against the pseudorange model with an unknown clock (the two are equal when the noise
// is independent per-anchor TOA noise, whichever pairs span the differences); and a Monte-Carlo
// check that the NLLS TDoA estimator attains the bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <Eigen/LU>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/solve/dop.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::solve {
namespace {

std::vector<Vec3> random_anchors(uwb::Rng& rng, int n) {
  std::vector<Vec3> a;
  for (int i = 0; i < n; ++i) {
    const double x = rng.uniform(0, 10), y = rng.uniform(0, 10), z = rng.uniform(0, 3);
    a.emplace_back(x, y, z);
  }
  return a;
}

/// Unit vectors anchor -> p over the solved coordinates, as the mode measures distance.
MatX unit_rows(const std::vector<Vec3>& a, const Vec3& p, const Options& o) {
  const bool planar = o.dim == 2 && !o.known_height_m;
  MatX P(a.size(), o.dim);
  for (size_t i = 0; i < a.size(); ++i) {
    Vec3 d = p - a[i];
    if (planar) d.z() = 0;
    P.row(i) = (d / d.norm()).head(o.dim).transpose();
  }
  return P;
}

/// Pseudorange CRLB: unknowns [position, clock], rows [u_i, 1] / sigma_i; position block.
MatX pseudorange_crlb(const std::vector<Vec3>& a, const std::vector<double>& s, const Vec3& p,
                      const Options& o) {
  const MatX P = unit_rows(a, p, o);
  MatX H(a.size(), o.dim + 1);
  H << P, VecX::Ones(a.size());
  for (size_t i = 0; i < a.size(); ++i) H.row(i) /= s[i];
  return (H.transpose() * H).inverse().topLeftCorner(o.dim, o.dim);
}

std::vector<Options> modes() {
  Options o3, o2, oh;
  o2.dim = 2;
  oh.dim = 2;
  oh.known_height_m = 1.1;
  return {o3, o2, oh};
}

TEST(RangeCrlb, EqualSigmaIsSigmaSquaredQ) {
  const unsigned seed = 515;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  for (const Options& o : modes())
    for (int t = 0; t < 20; ++t) {
      const auto a = random_anchors(rng, 5);
      const Vec3 p(4, 6, o.known_height_m.value_or(1.3));
      const MatX P = unit_rows(a, p, o);
      const MatX Q = 0.09 * (P.transpose() * P).inverse();
      SolveStatus st;
      const Mat3 c = range_crlb(a, std::vector<double>(5, 0.3), p, o, &st);
      ASSERT_EQ(st, SolveStatus::kOk);
      EXPECT_LT((c.topLeftCorner(o.dim, o.dim) - Q).norm(), 1e-12 * Q.norm());
      if (o.dim == 2) {
        EXPECT_EQ(c.row(2).norm() + c.col(2).norm(), 0.0);
      }
      // and the unit-sigma ranging PDOP is sqrt(trace(Q)) / sigma
      EXPECT_NEAR(range_dop(a, p, o).pdop, std::sqrt(Q.trace()) / 0.3, 1e-9);
    }
}

TEST(RangeCrlb, PerAnchorSigmaIsInverseFisher) {
  const unsigned seed = 516;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  const auto a = random_anchors(rng, 6);
  std::vector<double> s(6);
  for (double& v : s) v = rng.uniform(0.05, 0.5);
  const Vec3 p(2, 3, 1);
  const MatX P = unit_rows(a, p, Options{});
  MatX F = MatX::Zero(3, 3);
  for (int i = 0; i < 6; ++i) F += P.row(i).transpose() * P.row(i) / (s[i] * s[i]);
  const Mat3 c = range_crlb(a, s, p);
  EXPECT_LT((c - F.inverse()).norm(), 1e-12 * c.norm());
  SolveStatus st;
  s[2] = -1;
  range_crlb(a, s, p, {}, &st);
  EXPECT_EQ(st, SolveStatus::kInvalidInput);
  range_crlb(a, {0.1, 0.1}, p, {}, &st);
  EXPECT_EQ(st, SolveStatus::kInvalidInput);
  range_crlb({a[0], a[1]}, {}, p, {}, &st);
  EXPECT_EQ(st, SolveStatus::kTooFewMeasurements);
}

// The identity: TDoA with per-anchor TOA noise = pseudorange with an unknown common clock, for any
// reference, a chain without a common anchor, and the redundant set of all pairs.
TEST(TdoaCrlb, EqualsPseudorangeWithUnknownClock) {
  const unsigned seed = 517;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  for (const Options& o : modes())
    for (int t = 0; t < 20; ++t) {
      TdoaProblem pb;
      pb.anchors = random_anchors(rng, 6);
      pb.anchor_sigma_m.resize(6);
      for (double& v : pb.anchor_sigma_m) v = rng.uniform(0.05, 0.5);
      const double x = rng.uniform(-15, 25), y = rng.uniform(-15, 25);
      const Vec3 p(x, y, o.known_height_m.value_or(1.5));
      const MatX ref = pseudorange_crlb(pb.anchors, pb.anchor_sigma_m, p, o);
      for (int kind = 0; kind < 4; ++kind) {
        pb.pairs.clear();
        for (int i = 0; i < 6; ++i)
          for (int j = 0; j < 6; ++j) {
            const bool take = kind == 0 ? (i == 0 && j > 0)
                              : kind == 1 ? (j == 4 && i != 4)
                              : kind == 2 ? (j == i + 1)
                                          : (j > i);
            if (take) pb.pairs.push_back({i, j, 0.0});
          }
        SolveStatus st;
        const Mat3 c = tdoa_crlb(pb, p, o, &st);
        ASSERT_EQ(st, SolveStatus::kOk) << kind;
        // Points up to 15 m outside give condition numbers near 1e8 (z above 3 m of anchor
        // height): 1e-7 relative is rounding there, while a wrong model is off by O(1).
        EXPECT_LT((c.topLeftCorner(o.dim, o.dim) - ref).norm(), 1e-7 * ref.norm())
            << "kind " << kind << " dim " << o.dim << " p " << p.transpose();
      }
      // And its unit-sigma form is the TDoA PDOP.
      std::vector<double> ones(6, 1.0);
      const double pd = std::sqrt(pseudorange_crlb(pb.anchors, ones, p, o).trace());
      EXPECT_NEAR(pd, tdoa_dop(pb.anchors, p, o).pdop, 1e-7 * pd);
    }
}

TEST(TdoaCrlb, DegenerateAndInvalid) {
  TdoaProblem pb;
  pb.anchors = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0)};
  pb.pairs = {{0, 1, 0}, {0, 2, 0}, {0, 3, 0}};
  Options o2;
  o2.dim = 2;
  SolveStatus st;
  EXPECT_EQ(tdoa_crlb(pb, Vec3(1.5, 0, 0), o2, &st), Mat3::Zero());
  EXPECT_EQ(st, SolveStatus::kDegenerateGeometry);
  pb.pairs[0].b = 9;
  tdoa_crlb(pb, Vec3(1.5, 1, 0), o2, &st);
  EXPECT_EQ(st, SolveStatus::kInvalidInput);
  pb.pairs = {{0, 1, 0}};
  tdoa_crlb(pb, Vec3(1.5, 1, 0), o2, &st);
  EXPECT_EQ(st, SolveStatus::kTooFewMeasurements);
}

struct McCase {
  const char* name;
  Options opts;
  Vec3 truth;
  int pair_kind;  // 0: reference 0, 2: chain, 3: all pairs
};

// sigma = 0.1 m per anchor TOA: the sample covariance of solve_tdoa over 4000 trials must be
// within 10 % of tdoa_crlb (relative Frobenius distance, and the trace ratio). The relative
// standard error of a variance from 4000 samples is sqrt(2/4000) = 2.2 %.
TEST(TdoaMonteCarlo, NllsAttainsCrlb) {
  const unsigned seed = 20240612;
  uwb::test::print_seed(seed);
  const std::vector<Vec3> anchors = {Vec3(0, 0, 0.3), Vec3(10, 0, 2.9), Vec3(10, 10, 0.4),
                                     Vec3(0, 10, 2.7), Vec3(5, -1, 1.6), Vec3(-1, 6, 2.2)};
  Options o3, oh, o2;
  oh.dim = 2;
  oh.known_height_m = 1.2;
  o2.dim = 2;
  const std::vector<McCase> cases = {{"3d ref", o3, Vec3(4, 6, 1.5), 0},
                                     {"3d all-pairs", o3, Vec3(6, 3, 2.0), 3},
                                     {"known-height chain", oh, Vec3(3, 7, 1.2), 2},
                                     {"planar outside", o2, Vec3(18, 14, 0), 0}};
  constexpr int kTrials = 4000;
  constexpr double kSigma_m = 0.1;
  uwb::Rng rng(seed);
  for (const McCase& c : cases) {
    TdoaProblem pb;
    pb.anchors = anchors;
    pb.anchor_sigma_m.assign(anchors.size(), kSigma_m);
    const int na = static_cast<int>(anchors.size());
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < na; ++j) {
        const bool take = c.pair_kind == 0 ? (i == 0 && j > 0) : c.pair_kind == 2 ? (j == i + 1) : (j > i);
        if (take) pb.pairs.push_back({i, j, 0.0});
      }
    const bool planar = c.opts.dim == 2 && !c.opts.known_height_m;
    const auto dist = [&](int i) {
      Vec3 d = c.truth - anchors[i];
      if (planar) d.z() = 0;
      return d.norm();
    };
    const int n = c.opts.dim;
    MatX samples(kTrials, n);
    int failures = 0;
    long iterations = 0;
    std::vector<double> toa(na);
    for (int t = 0; t < kTrials; ++t) {
      for (int i = 0; i < na; ++i) toa[i] = dist(i) + kSigma_m * rng.normal();
      for (auto& pr : pb.pairs) pr.ddiff_m = toa[pr.b] - toa[pr.a];
      const Result r = solve_tdoa(pb, c.opts);
      iterations += r.iterations;
      failures += r.status != SolveStatus::kOk;
      samples.row(t) = r.p_world.head(n).transpose();
    }
    EXPECT_EQ(failures, 0) << c.name;
    const VecX mean = samples.colwise().mean().transpose();
    const MatX centred = samples.rowwise() - mean.transpose();
    const MatX S = centred.transpose() * centred / (kTrials - 1);
    const MatX B = tdoa_crlb(pb, c.truth, c.opts).topLeftCorner(n, n);
    const double rel = (S - B).norm() / B.norm();
    const double trace_ratio = S.trace() / B.trace();
    std::printf("%-20s trace(S)/trace(CRLB) = %.4f  |S-CRLB|/|CRLB| = %.4f  bias = %.2e m  "
                "mean iterations %.2f\n",
                c.name, trace_ratio, rel, (mean - c.truth.head(n)).norm(),
                static_cast<double>(iterations) / kTrials);
    EXPECT_LT(rel, 0.10) << c.name;
    EXPECT_NEAR(trace_ratio, 1.0, 0.10) << c.name;
  }
}

}  // namespace
}  // namespace uwb::solve
