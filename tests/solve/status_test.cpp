// Every status each solver family can return, each from a problem built to reach it (issue 22
// part 5): ranges (Gauss-Newton, Levenberg-Marquardt), TDoA (the fixed DTDoA path and the
// general path), and the robust solvers. `stalled` is built at a kink of the cost, the tag
// started on an anchor whose measurement the others cannot explain there: no damped step lowers
// the cost, yet the gradient is not zero; the old code called that `ok`.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "uwb/solve/fixed_tdoa.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::solve {
namespace {

const std::vector<Vec3> kRoom = {{0, 0, 0.3}, {10, 0, 2.8}, {10, 8, 0.4}, {0, 8, 2.7}, {5, -1, 1.5}, {5, 9, 2.2}};
const std::vector<Vec3> kSquare = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}, {5, 12, 0}};

std::vector<RangeObs> ranges(const std::vector<Vec3>& a, const Vec3& p, double sigma = 0.1) {
  std::vector<RangeObs> obs;
  for (const Vec3& x : a) obs.push_back({x, (p - x).norm(), sigma});
  return obs;
}

TdoaProblem star(const std::vector<Vec3>& a, const Vec3& p, bool general) {
  TdoaProblem pb;
  pb.anchors = a;
  pb.anchor_sigma_m.assign(a.size(), 0.1);
  for (int i = 1; i < static_cast<int>(a.size()); ++i)
    pb.pairs.push_back({0, i, (p - a[i]).norm() - (p - a[0]).norm()});
  if (general) pb.covariance = tdoa_covariance(pb);  // an explicit covariance: the general path
  return pb;
}

Options planar() {
  Options o;
  o.dim = 2;
  return o;
}

using RangeSolver = Result (*)(std::span<const RangeObs>, const Options&, const Vec3*);

TEST(SolverStatus, RangesEveryStatus) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vec3 truth(4, 3, 1.2);
  for (RangeSolver solve : {RangeSolver(&solve_gauss_newton), RangeSolver(&solve_levenberg_marquardt)}) {
    const bool lm = solve == RangeSolver(&solve_levenberg_marquardt);
    SCOPED_TRACE(lm ? "levenberg-marquardt" : "gauss-newton");
    EXPECT_EQ(solve(ranges(kRoom, truth), {}, nullptr).status, SolveStatus::kOk);
    Options one;
    one.max_iterations = 1;
    const Vec3 far(40, -30, 9);
    EXPECT_EQ(solve(ranges(kRoom, truth), one, &far).status, SolveStatus::kMaxIterations);
    // Four coplanar anchors and the tag in their plane: J^T W J is singular at the solution.
    const std::vector<Vec3> flat = {{0, 0, 0}, {10, 0, 0}, {10, 8, 0}, {0, 8, 0}};
    EXPECT_EQ(solve(ranges(flat, Vec3(4, 3, 0)), {}, nullptr).status, SolveStatus::kDegenerateGeometry);
    EXPECT_EQ(solve(ranges({kRoom.begin(), kRoom.begin() + 3}, truth), {}, nullptr).status,
              SolveStatus::kTooFewMeasurements);
    Options tiny;
    tiny.max_distance_m = 1e-3;
    EXPECT_EQ(solve(ranges(kRoom, truth), tiny, nullptr).status, SolveStatus::kDiverged);
    auto bad = ranges(kRoom, truth);
    bad[1].range_m = nan;
    EXPECT_EQ(solve(bad, {}, nullptr).status, SolveStatus::kInvalidInput);
    // Stalled: started on anchor 0 whose range is negative (-2 m: no point explains it, and
    // every step away lengthens it), the others fitting a point 0.4 m away.
    auto kink = ranges(kSquare, Vec3(0.3, 0.3, 0), 0.1);
    kink[0].range_m = -2.0;
    Options o = planar();
    o.max_iterations = 100;
    const Vec3 on_anchor = kSquare[0];
    const Result r = solve(kink, o, &on_anchor);
    if (lm) {
      EXPECT_EQ(r.status, SolveStatus::kStalled);
      EXPECT_EQ(r.p_world, on_anchor);
      EXPECT_EQ(r.cov, Mat3::Zero());
    } else {
      // Gauss-Newton takes its step without a cost test (Newton's, when it raises the cost, is
      // replaced by it): it leaves the kink, so stalled is not reachable there.
      EXPECT_NE(r.status, SolveStatus::kStalled);
    }
  }
}

TEST(SolverStatus, TdoaEveryStatusOnBothPaths) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vec3 truth(4, 3, 1.2);
  for (bool general : {false, true}) {
    SCOPED_TRACE(general ? "general path" : "fixed path");
    ASSERT_EQ(FixedTdoa<3>::fits(star(kRoom, truth, general)), !general);
    EXPECT_EQ(solve_tdoa(star(kRoom, truth, general), {}).status, SolveStatus::kOk);
    Options one;
    one.max_iterations = 1;
    const Vec3 far(40, -30, 9);
    EXPECT_EQ(solve_tdoa(star(kRoom, truth, general), one, &far).status, SolveStatus::kMaxIterations);
    // Collinear anchors in 2-D: the closed form has no solution and the normal matrix is singular.
    const std::vector<Vec3> line = {{0, 0, 0}, {4, 0, 0}, {8, 0, 0}, {12, 0, 0}};
    EXPECT_EQ(solve_tdoa(star(line, Vec3(5, 3, 0), general), planar()).status,
              SolveStatus::kDegenerateGeometry);
    EXPECT_EQ(solve_tdoa(star({kRoom.begin(), kRoom.begin() + 3}, truth, general), {}).status,
              SolveStatus::kTooFewMeasurements);
    Options tiny;
    tiny.max_distance_m = 1e-3;
    EXPECT_EQ(solve_tdoa(star(kRoom, truth, general), tiny).status, SolveStatus::kDiverged);
    auto bad = star(kRoom, truth, general);
    bad.pairs[2].ddiff_m = nan;
    EXPECT_EQ(solve_tdoa(bad, {}).status, SolveStatus::kInvalidInput);
    // Stalled: started on anchor 1, whose difference is 2 m shorter than any point near it can
    // give (every step away lengthens d(p, a_1)); the others fit a point 0.3 m away. The old
    // code returned ok here once the damping passed its cap.
    auto kink = star(kSquare, Vec3(9.8, 0.2, 0), general);
    kink.pairs[0].ddiff_m = -kSquare[1].norm() - 2.0;
    if (general) kink.covariance = tdoa_covariance(TdoaProblem{kink.anchors, kink.anchor_sigma_m, kink.pairs, std::nullopt});
    Options o = planar();
    o.max_iterations = 200;
    const Vec3 on_anchor = kSquare[1];
    const Result r = solve_tdoa(kink, o, &on_anchor);
    EXPECT_EQ(r.status, SolveStatus::kStalled);
    EXPECT_EQ(r.cov, Mat3::Zero());
    EXPECT_FALSE(usable(r.status));
  }
}

TEST(SolverStatus, RobustEveryStatus) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vec3 truth(4, 3, 1.2);
  EXPECT_EQ(solve_robust(ranges(kRoom, truth)).status, SolveStatus::kOk);
  EXPECT_EQ(solve_tdoa_robust(star(kRoom, truth, false)).status, SolveStatus::kOk);
  // IRLS stopped after one round while the Huber weights still move the estimate.
  auto noisy = ranges(kRoom, truth);
  const double e[] = {0.25, -0.2, 0.1, -0.3, 0.05, 0.2};
  for (std::size_t i = 0; i < noisy.size(); ++i) noisy[i].range_m += e[i];
  RobustOptions one;
  one.max_irls_iterations = 1;
  one.k = 0.1;  // (most residuals beyond k: every weight moves)
  EXPECT_EQ(solve_robust(noisy, {}, one).status, SolveStatus::kMaxIterations);
  // Inconsistent: every range off by metres and nothing may be rejected.
  auto wild = ranges(kRoom, truth);
  const double w[] = {2.0, -1.5, 3.0, -2.5, 1.0, 2.2};
  for (std::size_t i = 0; i < wild.size(); ++i) wild[i].range_m += w[i];
  RobustOptions none;
  none.max_rejected = 0;
  const Result ri = solve_robust(wild, {}, none);
  EXPECT_EQ(ri.status, SolveStatus::kInconsistent);
  EXPECT_EQ(ri.cov, Mat3::Zero());
  auto wild_tdoa = star(kRoom, truth, false);
  for (std::size_t k = 0; k < wild_tdoa.pairs.size(); ++k) wild_tdoa.pairs[k].ddiff_m += w[k];
  EXPECT_EQ(solve_tdoa_robust(wild_tdoa, {}, none).status, SolveStatus::kInconsistent);
  const std::vector<Vec3> flat = {{0, 0, 0}, {10, 0, 0}, {10, 8, 0}, {0, 8, 0}, {5, 4, 0}};
  EXPECT_EQ(solve_robust(ranges(flat, Vec3(4, 3, 0))).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(solve_robust(ranges({kRoom.begin(), kRoom.begin() + 3}, truth)).status,
            SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(solve_tdoa_robust(star({kRoom.begin(), kRoom.begin() + 3}, truth, false)).status,
            SolveStatus::kTooFewMeasurements);
  Options tiny;
  tiny.max_distance_m = 1e-3;
  EXPECT_EQ(solve_robust(ranges(kRoom, truth), tiny).status, SolveStatus::kDiverged);
  auto bad = ranges(kRoom, truth);
  bad[0].range_m = nan;
  EXPECT_EQ(solve_robust(bad).status, SolveStatus::kInvalidInput);
  auto bad_tdoa = star(kRoom, truth, false);
  bad_tdoa.pairs[0].ddiff_m = nan;
  EXPECT_EQ(solve_tdoa_robust(bad_tdoa).status, SolveStatus::kInvalidInput);
}

}  // namespace
}  // namespace uwb::solve
