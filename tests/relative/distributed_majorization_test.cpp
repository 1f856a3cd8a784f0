// The swarm's distributed majorization (relative/distributed_majorization.hpp), thesis
// (3.28)-(3.31): each agent's update uses only its own row (other rows garbage: same result);
// one update never increases the agent's own cost (majorization); noise-free ranges with
// hovering agents at the truth and no prior converge to the truth; with noise and the thesis's
// priors (gamma 4 moving, 100 hovering) the distributed result equals the centralised minimiser
// of F; the two stopping rules; missing links; invalid and under-linked agents.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_util.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/relative/distributed_majorization.hpp"

namespace uwb::relative {
namespace {

using testing::print_seed;
using testing::random_points;
using testing::ranges_of;

// q = 6 UAVs, 3 moving and 3 hovering (the thesis's 3.3.3 set-up), w = 1 / sigma^2.
SwarmProblem<2> make_problem(uwb::Rng& rng, double sigma_m, double prior_error_m,
                             Points<2>* truth_out) {
  const Points<2> truth = random_points<2>(6, 20.0, rng);
  SwarmProblem<2> pb;
  pb.range_m = testing::with_noise(ranges_of<2>(truth), sigma_m, rng);
  const double w = 1.0 / (0.1 * 0.1);
  pb.weight = MatX::Constant(6, 6, w);
  pb.weight.diagonal().setZero();
  pb.moving = {true, true, true, false, false, false};
  pb.gamma.resize(6);
  pb.gamma << 4, 4, 4, 100, 100, 100;
  pb.prior = truth;
  for (int i = 0; i < 3; ++i) pb.prior.col(i) += prior_error_m * rng.normal_vector<2>();
  *truth_out = truth;
  return pb;
}

TEST(SwarmMajorization, AgentUsesOnlyItsOwnRow) {
  const std::uint64_t seed = 61;
  print_seed(seed);
  uwb::Rng rng(seed);
  Points<2> truth;
  const SwarmProblem<2> pb = make_problem(rng, 0.1, 0.5, &truth);
  for (int i = 0; i < 3; ++i) {
    SwarmProblem<2> other = pb;
    for (int r = 0; r < 6; ++r) {
      if (r == i) continue;
      other.range_m.row(r).setConstant(std::numeric_limits<double>::quiet_NaN());
      for (int c = 0; c < 6; ++c)
        if (c != i) other.weight(r, c) = 7.0;  // never read by agent i
    }
    const VecD<2> a = agent_update<2>(i, pb, pb.prior);
    const VecD<2> b = agent_update<2>(i, other, pb.prior);
    EXPECT_EQ(a, b);
    EXPECT_EQ(agent_cost<2>(i, pb, pb.prior), agent_cost<2>(i, other, pb.prior));
  }
}

TEST(SwarmMajorization, OneUpdateNeverIncreasesTheAgentsCost) {
  for (std::uint64_t seed = 62; seed < 72; ++seed) {
    print_seed(seed);
    uwb::Rng rng(seed);
    Points<2> truth;
    const SwarmProblem<2> pb = make_problem(rng, 0.3, 2.0, &truth);
    Points<2> x = pb.prior;
    for (int it = 0; it < 20; ++it)
      for (int i = 0; i < 3; ++i) {
        const double before = agent_cost<2>(i, pb, x);
        x.col(i) = agent_update<2>(i, pb, x);
        EXPECT_LE(agent_cost<2>(i, pb, x), before * (1 + 1e-12) + 1e-12);
      }
  }
}

TEST(SwarmMajorization, NoiseFreeConvergesToTheTruth) {
  const std::uint64_t seed = 73;
  print_seed(seed);
  uwb::Rng rng(seed);
  Points<2> truth;
  SwarmProblem<2> pb = make_problem(rng, 0.0, 0.5, &truth);
  pb.gamma.head(3).setZero();  // no pull towards the (wrong) prior
  SwarmOptions o;
  o.delta = 1e-16;
  o.max_iterations = 5000;
  const SwarmResult<2> r = swarm_distributed<2>(pb, o);
  EXPECT_TRUE(usable(r.status));
  EXPECT_LT((r.points - truth).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(r.points.rightCols(3), truth.rightCols(3));  // hovering agents untouched
  // The printed accumulated-cost rule stops here too: the cost falls below delta.
  o.rule = StopRule::kAccumulatedAsPrinted;
  o.delta = 1e-12;
  const SwarmResult<2> p = swarm_distributed<2>(pb, o);
  EXPECT_EQ(p.status, SolveStatus::kOk);
  EXPECT_LE(p.cost.maxCoeff(), 1e-12);
  EXPECT_GT(p.accumulated_cost.head(3).minCoeff(), 0);
}

TEST(SwarmMajorization, DistributedEqualsCentralised) {
  for (std::uint64_t seed = 74; seed < 84; ++seed) {
    print_seed(seed);
    uwb::Rng rng(seed);
    Points<2> truth;
    const SwarmProblem<2> pb = make_problem(rng, 0.1, 0.5, &truth);
    SwarmOptions o;
    o.delta = 1e-14;
    o.max_iterations = 20000;
    const SwarmResult<2> d = swarm_distributed<2>(pb, o);
    const SwarmResult<2> c = swarm_centralised<2>(pb);
    ASSERT_TRUE(usable(d.status));
    ASSERT_EQ(c.status, SolveStatus::kOk);
    EXPECT_LT((d.points - c.points).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_NEAR(swarm_cost<2>(pb, d.points), swarm_cost<2>(pb, c.points),
                1e-8 * swarm_cost<2>(pb, c.points));
    EXPECT_LT((d.points - truth).cwiseAbs().maxCoeff(), 1.0);
  }
}

TEST(SwarmMajorization, ThesisStoppingRuleAndDefaults) {
  // Delta = 0.1 with w = 100 (sigma 0.1 m): the steady-cost rule stops within a few rounds; the
  // rule as printed (cost below Delta) cannot be met with noise and runs to the limit.
  const std::uint64_t seed = 85;
  print_seed(seed);
  uwb::Rng rng(seed);
  Points<2> truth;
  const SwarmProblem<2> pb = make_problem(rng, 0.1, 0.5, &truth);
  const SwarmResult<2> r = swarm_distributed<2>(pb);
  EXPECT_EQ(r.status, SolveStatus::kOk);
  EXPECT_LT(r.rounds, 100);
  SwarmOptions printed;
  printed.rule = StopRule::kAccumulatedAsPrinted;
  printed.max_iterations = 50;
  const SwarmResult<2> p = swarm_distributed<2>(pb, printed);
  EXPECT_EQ(p.status, SolveStatus::kMaxIterations);
  EXPECT_TRUE(p.points.allFinite());
  // Both near the centralised optimum.
  const SwarmResult<2> c = swarm_centralised<2>(pb);
  EXPECT_LT((r.points - c.points).cwiseAbs().maxCoeff(), 0.1);
}

TEST(SwarmMajorization, MissingLinksStillConverge) {
  const std::uint64_t seed = 86;
  print_seed(seed);
  uwb::Rng rng(seed);
  Points<2> truth;
  SwarmProblem<2> pb = make_problem(rng, 0.1, 0.5, &truth);
  pb.weight(0, 1) = pb.weight(1, 0) = 0;
  pb.weight(2, 5) = pb.weight(5, 2) = 0;
  pb.range_m(0, 1) = pb.range_m(1, 0) = std::numeric_limits<double>::quiet_NaN();
  SwarmOptions o;
  o.delta = 1e-14;
  o.max_iterations = 20000;
  const SwarmResult<2> d = swarm_distributed<2>(pb, o);
  const SwarmResult<2> c = swarm_centralised<2>(pb);
  ASSERT_TRUE(usable(d.status));
  EXPECT_LT((d.points - c.points).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(SwarmMajorization, InvalidAndUnderLinked) {
  uwb::Rng rng(87);
  print_seed(87);
  Points<2> truth;
  SwarmProblem<2> pb = make_problem(rng, 0.1, 0.5, &truth);
  SwarmProblem<2> bad = pb;
  bad.gamma(1) = -1;
  EXPECT_EQ(swarm_distributed<2>(bad).status, SolveStatus::kInvalidInput);
  bad = pb;
  bad.range_m(0, 3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(swarm_distributed<2>(bad).status, SolveStatus::kInvalidInput);
  bad = pb;  // agent 2: no link and no prior weight
  bad.weight.row(2).setZero();
  bad.weight.col(2).setZero();
  bad.gamma(2) = 0;
  const SwarmResult<2> r = swarm_distributed<2>(bad);
  EXPECT_EQ(r.status, SolveStatus::kTooFewMeasurements);
  EXPECT_TRUE(r.points.allFinite());
  bad = pb;
  bad.moving.pop_back();
  EXPECT_THROW(swarm_distributed<2>(bad), PreconditionError);
  SwarmOptions o;
  o.max_iterations = 0;
  EXPECT_EQ(o.validate(), "max_iterations: must be >= 1");
}

}  // namespace
}  // namespace uwb::relative
