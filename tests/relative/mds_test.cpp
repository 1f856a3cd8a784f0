// Classical MDS (2.3)-(2.7) and SMACOF (relative/classical_mds.hpp, smacof.hpp): noise-free maps
// recovered up to the isometry (rotation, flip, translation) to 1e-9, complete and with missing
// links; SMACOF equal to classical MDS on complete noise-free matrices and from a perturbed
// start; the stress never increases; the weighted path (V + 11^T/n)^{-1} equal to the
// unweighted 1/n path with uniform weights; collinear, too-few, disconnected, under-linked and
// invalid inputs reported by status.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_util.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/relative/classical_mds.hpp"
#include "uwb/relative/rigidity.hpp"
#include "uwb/relative/smacof.hpp"

namespace uwb::relative {
namespace {

using testing::print_seed;
using testing::random_points;
using testing::ranges_of;
using testing::rms_up_to_isometry;

// Drops links at random with probability p, keeping each node at >= 3 links and the graph
// connected (re-drawn until so).
MatX random_link_mask(int n, double p, uwb::Rng& rng) {
  for (;;) {
    MatX w = MatX::Ones(n, n);
    w.diagonal().setZero();
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < j; ++i)
        if (rng.bernoulli(p)) w(i, j) = w(j, i) = 0;
    if (links_connected(w, n) && underdetermined_nodes<2>(w, n).empty()) return w;
  }
}

TEST(ClassicalMds, NoiseFreeMapRecoveredUpToIsometry2D) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    print_seed(seed);
    uwb::Rng rng(seed);
    for (int n : {3, 6, 20, 100}) {
      const Points<2> truth = random_points<2>(n, 15.0, rng);
      const MatX r = ranges_of<2>(truth);
      const Embedding<2> e = classical_mds<2>(r.cwiseProduct(r));
      ASSERT_EQ(e.status, SolveStatus::kOk) << "n " << n;
      EXPECT_LT(rms_up_to_isometry<2>(e.points, truth), 1e-9) << "n " << n;
      EXPECT_LT((ranges_of<2>(e.points) - r).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_LT(e.stress, 1e-18);
      EXPECT_EQ(e.iterations, 0);
      EXPECT_EQ(e.eigenvalues.size(), n <= 24 ? n : 4);  // full solver, or the subspace
      EXPECT_LT(e.points.rowwise().sum().norm(), 1e-9);  // centred on the centroid
    }
  }
}

TEST(ClassicalMds, NoiseFreeMapRecoveredUpToIsometry3D) {
  const std::uint64_t seed = 4;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Points<3> truth = random_points<3>(12, 10.0, rng);
  const MatX r = ranges_of<3>(truth);
  const Embedding<3> e = classical_mds<3>(r.cwiseProduct(r));
  ASSERT_EQ(e.status, SolveStatus::kOk);
  EXPECT_LT(rms_up_to_isometry<3>(e.points, truth), 1e-9);
}

TEST(ClassicalMds, CollinearNodesAreDegenerate) {
  Points<2> line(2, 5);
  line << 0, 1, 2.5, 4, 7, 0, 0.5, 1.25, 2, 3.5;  // y = x / 2
  const MatX r = ranges_of<2>(line);
  const Embedding<2> e = classical_mds<2>(r.cwiseProduct(r));
  EXPECT_EQ(e.status, SolveStatus::kDegenerateGeometry);
  EXPECT_TRUE(e.points.allFinite());
  // Coplanar nodes in 3-D.
  Points<3> plane(3, 5);
  plane << 0, 1, 0, 1, 3, 0, 0, 1, 1, 2, 0, 0, 0, 0, 0;
  const MatX r3 = ranges_of<3>(plane);
  EXPECT_EQ(classical_mds<3>(r3.cwiseProduct(r3)).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(classical_mds<2>(r3.cwiseProduct(r3)).status, SolveStatus::kOk);
}

TEST(ClassicalMds, TooFewAndInvalid) {
  EXPECT_EQ(classical_mds<2>(MatX::Zero(2, 2)).status, SolveStatus::kTooFewMeasurements);
  MatX d2 = MatX::Ones(4, 4);
  d2.diagonal().setZero();
  d2(1, 2) = d2(2, 1) = std::numeric_limits<double>::quiet_NaN();
  const Embedding<2> e = classical_mds<2>(d2);
  EXPECT_EQ(e.status, SolveStatus::kInvalidInput);
  EXPECT_TRUE(e.points.allFinite());
  d2(1, 2) = d2(2, 1) = -1;
  EXPECT_EQ(classical_mds<2>(d2).status, SolveStatus::kInvalidInput);
  EXPECT_THROW(classical_mds<2>(MatX::Zero(3, 4)), PreconditionError);
}

TEST(ClassicalMds, IncompleteNeedsAConnectedGraph) {
  const MatX r = MatX::Ones(6, 6) - MatX::Identity(6, 6);
  MatX w = MatX::Zero(6, 6);  // two triangles, no link between them
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) w(i, j) = w(i + 3, j + 3) = 1;
  EXPECT_EQ(classical_mds_incomplete<2>(r, w).status, SolveStatus::kNotRigid);
  EXPECT_EQ(smacof<2>(r, w).status, SolveStatus::kNotRigid);
}

TEST(Smacof, EqualsClassicalOnCompleteNoiseFreeMatrices) {
  const std::uint64_t seed = 5;
  print_seed(seed);
  uwb::Rng rng(seed);
  for (int n : {6, 30}) {
    const Points<2> truth = random_points<2>(n, 15.0, rng);
    const MatX r = ranges_of<2>(truth);
    const Embedding<2> cl = classical_mds<2>(r.cwiseProduct(r));
    const Embedding<2> sm = smacof<2>(r, MatX());  // classical start: already exact
    ASSERT_EQ(sm.status, SolveStatus::kOk);
    EXPECT_LT((sm.points - cl.points).cwiseAbs().maxCoeff(), 1e-9);
    // From a start 0.3 m off, SMACOF walks back to the classical map (up to the isometry).
    Points<2> start = cl.points;
    for (Eigen::Index k = 0; k < start.size(); ++k) start(k) += rng.normal(0.0, 0.3);
    SmacofOptions o;
    o.max_iterations = 20000;
    const Embedding<2> back = smacof<2>(r, MatX(), o, &start);
    EXPECT_TRUE(usable(back.status));
    EXPECT_LT(rms_up_to_isometry<2>(back.points, cl.points), 1e-7) << "n " << n;
    EXPECT_GT(back.iterations, 1);
  }
}

TEST(Smacof, MissingLinksNoiseFreeRecovered) {
  for (std::uint64_t seed : {6u, 7u, 8u}) {
    print_seed(seed);
    uwb::Rng rng(seed);
    for (int n : {8, 40}) {
      const Points<2> truth = random_points<2>(n, 15.0, rng);
      MatX r = ranges_of<2>(truth);
      const MatX w = random_link_mask(n, n > 10 ? 0.5 : 0.2, rng);
      for (int j = 0; j < n; ++j)  // a missing link's range is never read
        for (int i = 0; i < n; ++i)
          if (i != j && w(i, j) == 0) r(i, j) = std::numeric_limits<double>::quiet_NaN();
      SmacofOptions o;
      o.max_iterations = 20000;
      const Embedding<2> e = smacof<2>(r, w, o);
      ASSERT_TRUE(usable(e.status)) << to_string(e.status);
      EXPECT_LT(rms_up_to_isometry<2>(e.points, truth), 1e-7)
          << "n " << n << " stress " << e.stress << " iterations " << e.iterations;
      EXPECT_TRUE(e.points.allFinite());
    }
  }
}

TEST(Smacof, StressNeverIncreases) {
  const std::uint64_t seed = 9;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Points<2> truth = random_points<2>(25, 15.0, rng);
  const MatX r = testing::with_noise(ranges_of<2>(truth), 0.2, rng);
  const MatX w = random_link_mask(25, 0.3, rng);
  const Points<2> start = random_points<2>(25, 15.0, rng);
  double prev = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 40; ++k) {
    SmacofOptions o;
    o.max_iterations = k;
    o.relative_tolerance = 0;
    const Embedding<2> e = smacof<2>(r, w, o, &start);
    EXPECT_LE(e.stress, prev * (1 + 1e-12)) << "iteration " << k;
    prev = e.stress;
  }
}

TEST(Smacof, UniformWeightsTakeTheSamePathAsNoWeights) {
  const std::uint64_t seed = 10;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Points<2> truth = random_points<2>(15, 15.0, rng);
  const MatX r = testing::with_noise(ranges_of<2>(truth), 0.1, rng);
  MatX w = MatX::Constant(15, 15, 2.0);  // uniform weights: the (V + 11^T/n)^{-1} path
  w.diagonal().setZero();
  const Points<2> start = random_points<2>(15, 15.0, rng);
  SmacofOptions o;
  o.max_iterations = 50;
  const Embedding<2> a = smacof<2>(r, MatX(), o, &start);
  const Embedding<2> b = smacof<2>(r, w, o, &start);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_LT((a.points - b.points).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(2 * a.stress, b.stress, 1e-9);  // the stress scales with the weights
}

TEST(Smacof, NoisyStressBelowClassical) {
  const std::uint64_t seed = 11;
  print_seed(seed);
  uwb::Rng rng(seed);
  const Points<2> truth = random_points<2>(30, 15.0, rng);
  const MatX r = testing::with_noise(ranges_of<2>(truth), 0.1, rng);
  const Embedding<2> cl = classical_mds<2>(r.cwiseProduct(r));
  const Embedding<2> sm = smacof<2>(r, MatX());
  ASSERT_EQ(sm.status, SolveStatus::kOk);
  EXPECT_LT(sm.stress, cl.stress);
  EXPECT_NEAR(sm.stress, raw_stress<2>(r, MatX(), sm.points), 1e-12);
  EXPECT_LT(rms_up_to_isometry<2>(sm.points, truth), 0.2);
}

TEST(Smacof, UnderLinkedNodeAndInvalidInput) {
  uwb::Rng rng(12);
  print_seed(12);
  const Points<2> truth = random_points<2>(7, 15.0, rng);
  MatX r = ranges_of<2>(truth);
  MatX w = MatX::Ones(7, 7);
  w.diagonal().setZero();
  for (int j = 2; j < 7; ++j) w(0, j) = w(j, 0) = 0;  // node 0 keeps 2 links: a mirror remains
  EXPECT_EQ(underdetermined_nodes<2>(w, 7), std::vector<int>{0});
  const Embedding<2> e = smacof<2>(r, w);
  EXPECT_EQ(e.status, SolveStatus::kNotRigid);
  EXPECT_TRUE(e.points.allFinite());
  MatX w2 = MatX::Ones(7, 7);
  w2.diagonal().setZero();
  r(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(smacof<2>(r, w2).status, SolveStatus::kInvalidInput);
  w2(1, 2) = w2(2, 1) = 0;  // the same bad range on a missing link is ignored
  r(2, 1) = r(1, 2);
  EXPECT_TRUE(usable(smacof<2>(r, w2).status));
  MatX neg = r;  // a negative range (noise on a short link) counts as 0, not as an error
  neg(3, 4) = neg(4, 3) = -0.05;
  EXPECT_TRUE(usable(smacof<2>(neg, w2).status));
  w2(3, 4) = -1;
  EXPECT_EQ(smacof<2>(r, w2).status, SolveStatus::kInvalidInput);
  SmacofOptions bad;
  bad.max_iterations = 0;
  EXPECT_EQ(bad.validate(), "max_iterations: must be >= 1");
  bad = SmacofOptions{};
  bad.classical.degenerate_eigen_ratio = 2;
  EXPECT_EQ(bad.validate(), "classical.degenerate_eigen_ratio: must be in [0, 1)");
}

TEST(Rigidity, FoldableGraphsAreReportedNotMapped) {
  // Two K4s glued on nodes 0 and 1 (a 2-separator): every node has >= 3 links, yet one K4 can
  // fold over the line 0-1 and both maps fit every link exactly.
  const int n = 6;
  MatX w = MatX::Zero(n, n);
  auto link = [&w](int i, int j) { w(i, j) = w(j, i) = 1; };
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) link(i, j);  // K4 on 0 1 2 3
  const std::pair<int, int> second[] = {{0, 4}, {0, 5}, {1, 4}, {1, 5}, {4, 5}};  // K4 0 1 4 5
  for (auto [i, j] : second) link(i, j);
  EXPECT_TRUE(underdetermined_nodes<2>(w, n).empty());
  EXPECT_FALSE(globally_rigid<2>(w, n));
  uwb::Rng rng(13);
  print_seed(13);
  const Points<2> truth = random_points<2>(n, 15.0, rng);
  EXPECT_EQ(smacof<2>(ranges_of<2>(truth), w).status, SolveStatus::kNotRigid);
  SmacofOptions unchecked;
  unchecked.check_rigidity = false;
  EXPECT_NE(smacof<2>(ranges_of<2>(truth), w, unchecked).status, SolveStatus::kNotRigid);
  // Linking 2 to 4 makes it 3-connected and redundantly rigid: globally rigid.
  link(2, 4);
  EXPECT_TRUE(globally_rigid<2>(w, n));
  // A wheel (hub 0, rim 1..7) is globally rigid in 2-D with 14 of 28 links; a rim alone is not.
  MatX wheel = MatX::Zero(8, 8);
  for (int i = 1; i < 8; ++i) {
    wheel(0, i) = wheel(i, 0) = 1;
    const int j = i % 7 + 1;
    wheel(i, j) = wheel(j, i) = 1;
  }
  EXPECT_TRUE(globally_rigid<2>(wheel, 8));
  MatX rim = wheel;
  rim.row(0).setZero();
  rim.col(0).setZero();
  EXPECT_FALSE(globally_rigid<2>(rim.bottomRightCorner(7, 7), 7));
  EXPECT_TRUE(globally_rigid<2>(MatX(), 5));
}

TEST(Smacof, CollinearSolutionIsDegenerate) {
  Points<2> line(2, 5);
  line << 0, 1, 2.5, 4, 7, 0, 0, 0, 0, 0;
  const MatX r = ranges_of<2>(line);
  EXPECT_EQ(smacof<2>(r, MatX()).status, SolveStatus::kDegenerateGeometry);
}

}  // namespace
}  // namespace uwb::relative
