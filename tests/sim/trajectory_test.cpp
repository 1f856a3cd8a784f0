// Trajectories (include/uwb/sim/trajectory.hpp): exact shapes and timings worked out by hand,
// velocity and acceleration of every kind against numerical derivatives of position and
// velocity, yaw along the motion, random trajectories inside their area and reproducible from
// their (printed) seed, rigid-body offsets, and the field named by each bad parameter.
#include "uwb/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "uwb/core/random.hpp"

namespace uwb::sim {
namespace {

constexpr double kPi = std::numbers::pi;
/// Piecewise-linear and closed-form evaluations on O(10 m) coordinates: rounding only.
constexpr double kExact = 1e-12;
/// Step of the central differences. Their rounding error is eps |p| / h <= 2e-16 * 1e3 / 1e-5
/// = 2e-8 m/s (1e3 m bounds the walker's unfolded plane over these runs) and their truncation
/// error h^2 |p'''| / 6 is below 1e-10 for these shapes (|p'''| < 10 m/s^3).
constexpr double kH = 1e-5;
/// Velocity vs central difference of position: 50x the worst rounding above. A wrong factor
/// (a missing w, a wrong Hermite basis derivative) gives errors of 1e-2 or more.
constexpr double kVelTol = 1e-6;
/// Acceleration vs central difference of velocity; 10x kVelTol because the offset's angular
/// term uses a one-sided yaw acceleration (error <= 0.5e-7 s * |yaw'''| * lever; < 1e-6 seen).
constexpr double kAccTol = 1e-5;
/// Yaw rate vs central difference of yaw (eps * pi / h ~ 1e-10 rounding).
constexpr double kYawRateTol = 1e-6;
/// The walker's sample interval (header: 20 Hz); its acceleration steps at these instants.
constexpr double kWalkerDt_s = 0.05;
/// Instants whose +-h window comes this close to a wall are skipped for walkers (a reflection
/// flips the velocity); within h the walker moves < 1e-4 m.
constexpr double kWallMargin_m = 1e-3;
/// The UAV's yaw rate limit documented in src/sim/trajectory.cpp (make_uav has no parameter).
constexpr double kUavMaxYawRate_rps = 1.0;

double wrap(double a) { return std::remainder(a, 2 * kPi); }

/// A body turning in place with constant angular acceleration: yaw = y0 + w0 t + alpha t^2 / 2.
class Spinner final : public Trajectory {
 public:
  Spinner(const Vec3& c, double yaw0, double w0, double alpha)
      : c_(c), yaw0_(yaw0), w0_(w0), alpha_(alpha) {}
  Pose at(double t) const override {
    t = std::max(t, 0.0);
    Pose p;
    p.p = c_;
    p.yaw_rad = wrap(yaw0_ + w0_ * t + 0.5 * alpha_ * t * t);
    p.yaw_rate_rps = w0_ + alpha_ * t;
    return p;
  }
  double yaw_rate(double t) const { return w0_ + alpha_ * t; }
  double alpha() const { return alpha_; }

 private:
  Vec3 c_;
  double yaw0_, w0_, alpha_;
};

enum class Shape { kSmooth, kPiecewiseLinear, kWalker };

/// One trajectory under test. `body` is what decides the instants to skip (the trajectory
/// itself, or the parent of an offset), of shape `shape`.
struct Case {
  std::string name;
  TrajectoryPtr traj;
  double t_max;
  Shape shape;
  TrajectoryPtr body;
  Box area{};  // walkers: their area
  bool yaw_along_motion = true;
};

constexpr std::uint64_t kRandomSeed = 20240917;
const Box kWalkArea{Vec3(-6, -4, 0), Vec3(6, 4, 3)};
const Box kRwpArea{Vec3(0, 0, 0.5), Vec3(20, 10, 2.5)};

std::vector<Case> all_cases() {
  std::vector<Case> cs;
  auto add = [&](std::string name, TrajectoryPtr t, double t_max, Shape shape,
                 bool along = true) {
    cs.push_back({std::move(name), t, t_max, shape, t, {}, along});
  };
  add("static", make_static(Vec3(1, 2, 3), 0.5), 10, Shape::kSmooth, false);
  add("line_back_and_forth", make_line(Vec3(0, 0, 1), Vec3(5, 0, 1), 1.0, true), 30,
      Shape::kPiecewiseLinear);
  add("line_once", make_line(Vec3(0, 0, 1), Vec3(3, 4, 1), 1.0, false), 10,
      Shape::kPiecewiseLinear);
  add("waypoints",
      make_waypoints({Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 3, 1), Vec3(0, 3, 1)}, 2.0, true, 0.5),
      40, Shape::kPiecewiseLinear);
  add("figure8", make_figure8(Vec3(1, 2, 1.2), 4, 2, 20), 60, Shape::kSmooth);
  add("zshape", make_zshape(Vec3(1, -1, 0.8), 3, 2, 1.5), 60, Shape::kPiecewiseLinear);
  add("random_waypoint", make_random_waypoint(kRwpArea, 0.5, 1.5, 3, 120, kRandomSeed), 125,
      Shape::kPiecewiseLinear);
  add("uav_follow",
      make_uav({Vec3(0, 0, 1), Vec3(4, 0, 2), Vec3(4, 4, 2), Vec3(0, 4, 1)}, 2.0, true, true), 40,
      Shape::kPiecewiseLinear);
  add("uav_fixed", make_uav({Vec3(1, 1, 0), Vec3(1, 1, 5), Vec3(6, 1, 5)}, 1.0, false, false, 2.0),
      15, Shape::kPiecewiseLinear, false);
  const TrajectoryPtr walker = make_walker(kWalkArea, 1.1, {}, 300, kRandomSeed);
  cs.push_back({"walker", walker, 299, Shape::kWalker, walker, kWalkArea, true});

  // Offsets, skipped where their body is.
  const TrajectoryPtr fig = cs[4].traj, uav_fixed = cs[8].traj;
  cs.push_back({"offset_figure8", make_offset(fig, Vec3(0.2, 0.1, 0.3)), 60, Shape::kSmooth, fig,
                {}, false});
  cs.push_back({"offset_walker", make_offset(walker, Vec3(0.2, -0.1, 0.4)), 299, Shape::kWalker,
                walker, kWalkArea, false});
  cs.push_back({"offset_uav_fixed", make_offset(uav_fixed, Vec3(0.3, 0.2, -0.1)), 15,
                Shape::kPiecewiseLinear, uav_fixed, {}, false});
  const auto spinner = std::make_shared<const Spinner>(Vec3(2, 3, 1), 0.3, 0.8, 0.1);
  cs.push_back({"offset_spinner", make_offset(spinner, Vec3(0.2, 0, 0)), 20, Shape::kSmooth,
                spinner, {}, false});
  return cs;
}

bool near_wall(const Box& area, const Vec3& p) {
  return (p - area.min).head<2>().minCoeff() < kWallMargin_m ||
         (area.max - p).head<2>().minCoeff() < kWallMargin_m;
}

/// Instants where the derivatives legitimately jump within +-h: corners of piecewise-linear
/// paths (the velocity, or a UAV's yaw rate, differs on the two sides), the walker's 20 Hz
/// samples (its acceleration steps there) and its wall contacts.
bool skip(const Case& c, double t) {
  switch (c.shape) {
    case Shape::kSmooth:
      return false;
    case Shape::kPiecewiseLinear: {
      const Pose a = c.body->at(t - kH), b = c.body->at(t + kH);
      return a.v != b.v || a.yaw_rate_rps != b.yaw_rate_rps;
    }
    case Shape::kWalker: {
      const double k = std::round(t / kWalkerDt_s);
      if (std::abs(t - k * kWalkerDt_s) < 2 * kH) return true;
      for (double s : {t - kH, t, t + kH})
        if (near_wall(c.area, c.body->position(s))) return true;
      return false;
    }
  }
  return false;
}

TEST(Static, NeverMoves) {
  const TrajectoryPtr s = make_static(Vec3(1, 2, 3), 0.7);
  EXPECT_TRUE(s->is_static());
  for (double t : {-1.0, 0.0, 0.5, 1e3}) {
    const Pose p = s->at(t);
    EXPECT_EQ(p.p, Vec3(1, 2, 3));
    EXPECT_EQ(p.v, Vec3::Zero());
    EXPECT_EQ(p.a, Vec3::Zero());
    EXPECT_EQ(p.yaw_rad, 0.7);
    EXPECT_EQ(p.yaw_rate_rps, 0.0);
    EXPECT_EQ(s->position(t), Vec3(1, 2, 3));
  }
}

// Thesis 2.5: a carriage at 1 m/s along 5 m reaches the end after 5 s; back and forth it is back
// at the start after 10 s and repeats with period 10 s, facing the way it goes.
TEST(Line, CarriageAtOneMeterPerSecond) {
  const Vec3 from(0, 0, 1), to(5, 0, 1);
  const TrajectoryPtr once = make_line(from, to, 1.0, false);
  EXPECT_FALSE(once->is_static());
  EXPECT_LT((once->at(0).p - from).norm(), kExact);
  EXPECT_LT((once->at(2.5).p - Vec3(2.5, 0, 1)).norm(), kExact);
  EXPECT_LT((once->at(2.5).v - Vec3(1, 0, 0)).norm(), kExact);
  EXPECT_LT((once->at(5.0 - 1e-6).p - Vec3(5.0 - 1e-6, 0, 1)).norm(), kExact);
  for (double t : {5.0, 6.0, 1e4}) {
    EXPECT_LT((once->at(t).p - to).norm(), kExact) << t;
    EXPECT_EQ(once->at(t).v, Vec3::Zero()) << t;
    EXPECT_NEAR(once->at(t).yaw_rad, 0.0, kExact) << "yaw held after stopping";
  }

  const TrajectoryPtr bf = make_line(from, to, 1.0, true);
  EXPECT_LT((bf->at(5.0).p - to).norm(), kExact);
  EXPECT_LT((bf->at(7.0).p - Vec3(3, 0, 1)).norm(), kExact);
  EXPECT_LT((bf->at(7.0).v - Vec3(-1, 0, 0)).norm(), kExact);
  EXPECT_NEAR(std::abs(bf->at(7.0).yaw_rad), kPi, kExact);
  EXPECT_LT((bf->at(10.0).p - from).norm(), kExact);
  EXPECT_LT((bf->at(12.3).p - bf->at(2.3).p).norm(), 1e-9);
  EXPECT_LT((bf->at(1002.3).p - bf->at(2.3).p).norm(), 1e-9);

  // Diagonal at 2 m/s: 5 m in 2.5 s, yaw atan2(4, 3).
  const TrajectoryPtr diag = make_line(Vec3(1, 1, 0), Vec3(4, 5, 0), 2.0, false);
  EXPECT_LT((diag->at(1.25).p - Vec3(2.5, 3, 0)).norm(), kExact);
  EXPECT_LT((diag->at(2.5).p - Vec3(4, 5, 0)).norm(), kExact);
  EXPECT_NEAR(diag->at(1.0).v.norm(), 2.0, kExact);
  EXPECT_NEAR(diag->at(1.0).yaw_rad, std::atan2(4, 3), kExact);
}

// Arrival times worked out independently: leg length / speed plus the pauses before.
TEST(Waypoints, PassThroughEachPointAtItsCumulativeTime) {
  const std::vector<Vec3> pts = {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 3, 1), Vec3(0, 3, 1)};
  const double speed = 2.0, pause = 0.5;
  for (bool loop : {false, true}) {
    SCOPED_TRACE(loop ? "loop" : "once");
    const TrajectoryPtr w = make_waypoints(pts, speed, loop, pause);
    std::vector<Vec3> visit = pts;
    if (loop) visit.push_back(pts.front());
    double t = 0;
    for (std::size_t i = 0; i < visit.size(); ++i) {
      if (i > 0) t += (visit[i] - visit[i - 1]).norm() / speed;
      EXPECT_LT((w->at(t).p - visit[i]).norm(), kExact) << "point " << i << " at t = " << t;
      const bool pauses = i > 0 && (loop || i + 1 < visit.size());
      if (pauses) {
        // Mid-pause: still there, zero velocity, yaw held from the leg that arrived.
        const Pose mid = w->at(t + pause / 2);
        const Vec3 leg = visit[i] - visit[i - 1];
        EXPECT_LT((mid.p - visit[i]).norm(), kExact);
        EXPECT_EQ(mid.v, Vec3::Zero());
        EXPECT_NEAR(wrap(mid.yaw_rad - std::atan2(leg.y(), leg.x())), 0.0, kExact);
        t += pause;
      }
      if (i + 1 < visit.size()) {  // leaving: velocity along the next leg at `speed`
        const Vec3 next = visit[i + 1] - visit[i];
        EXPECT_LT((w->at(t + 1e-3).v - next.normalized() * speed).norm(), kExact);
      }
    }
    if (loop) {
      const double period = t;
      for (double s : {0.3, 2.2, 5.0})
        EXPECT_LT((w->at(s + 3 * period).p - w->at(s).p).norm(), 1e-9);
    } else {
      EXPECT_LT((w->at(t + 100).p - pts.back()).norm(), kExact);
      EXPECT_EQ(w->at(t + 100).v, Vec3::Zero());
      EXPECT_NEAR(wrap(w->at(t + 100).yaw_rad - kPi), 0.0, kExact);  // last leg goes -x
    }
  }
}

// Gerono lemniscate scaled to the half-widths: x = cx + hx sin(wt), y = cy + hy sin(2wt).
TEST(Figure8, InsideItsRectangleReachesItAndIsPeriodic) {
  const Vec3 c(1, 2, 1.2);
  const double hx = 4, hy = 2, period = 20;
  const TrajectoryPtr f = make_figure8(c, hx, hy, period);
  const Box rect{c - Vec3(hx, hy, 0), c + Vec3(hx, hy, 0)};
  for (int i = 0; i <= 4000; ++i) {
    const double t = 2 * period * i / 4000.0;
    ASSERT_TRUE(rect.contains(f->at(t).p, kExact)) << "t = " << t;
    EXPECT_DOUBLE_EQ(f->at(t).p.z(), c.z());
  }
  // The extremes: x = cx + hx at T/4, y = cy + hy at T/8, y = cy - hy at 3T/8.
  EXPECT_LT((f->at(period / 4).p - (c + Vec3(hx, 0, 0))).norm(), 1e-9);
  EXPECT_NEAR(f->at(period / 8).p.y(), c.y() + hy, 1e-9);
  EXPECT_NEAR(f->at(3 * period / 8).p.y(), c.y() - hy, 1e-9);
  // The crossing of the 8 at t = 0 and T/2.
  EXPECT_LT((f->at(0).p - c).norm(), kExact);
  EXPECT_LT((f->at(period / 2).p - c).norm(), 1e-9);
  const std::uint64_t seed = 7;
  SCOPED_TRACE("seed " + std::to_string(seed));
  uwb::Rng rng(seed);
  for (int i = 0; i < 50; ++i) {
    const double t = rng.uniform(0, 100);
    const Pose a = f->at(t), b = f->at(t + 3 * period);
    EXPECT_LT((a.p - b.p).norm(), 1e-9);
    EXPECT_LT((a.v - b.v).norm(), 1e-9);
    EXPECT_LT((a.a - b.a).norm(), 1e-9);
  }
}

// Corners of the Z (thesis Fig. 2.34b) at center (1, -1), half-widths 3 x 2, 1.5 m/s: edges of
// 6 m (4 s) and a diagonal of sqrt(52) m, then the same Z backwards.
TEST(ZShape, VisitsTheCornersInOrderInsideAndWithoutJumps) {
  const Vec3 c(1, -1, 0.8);
  const double hx = 3, hy = 2, v = 1.5;
  const TrajectoryPtr z = make_zshape(c, hx, hy, v);
  const Vec3 tl(-2, 1, 0.8), tr(4, 1, 0.8), bl(-2, -3, 0.8), br(4, -3, 0.8);
  const double edge = 6 / v, diag = std::sqrt(52.0) / v;
  const std::vector<std::pair<double, Vec3>> corners = {
      {0, tl},
      {edge, tr},
      {edge + diag, bl},
      {2 * edge + diag, br},
      {3 * edge + diag, bl},
      {3 * edge + 2 * diag, tr},
      {4 * edge + 2 * diag, tl}};
  for (const auto& [t, p] : corners) EXPECT_LT((z->at(t).p - p).norm(), 1e-9) << "t = " << t;
  const double period = 4 * edge + 2 * diag;
  const Box rect{c - Vec3(hx, hy, 0), c + Vec3(hx, hy, 0)};
  const double dt = 0.01;
  for (int i = 0; i < static_cast<int>(2 * period / dt); ++i) {
    const double t = i * dt;
    const Pose p = z->at(t);
    ASSERT_TRUE(rect.contains(p.p, kExact)) << "t = " << t;
    EXPECT_NEAR(p.v.norm(), v, kExact);
    // Never jumps: it moves at most v dt in dt, across corners and the loop point.
    EXPECT_LE((z->at(t + dt).p - p.p).norm(), v * dt + 1e-9) << "t = " << t;
    EXPECT_LT((z->at(t + period).p - p.p).norm(), 1e-9) << "t = " << t;
  }
}

// Every kind: v is the derivative of p, a the derivative of v, yaw_rate that of yaw, and
// position() is at().p, at random instants away from legitimate jumps.
TEST(AllTrajectories, DerivativesMatchCentralDifferences) {
  const std::uint64_t seed = 99;
  SCOPED_TRACE("seed " + std::to_string(seed) + ", trajectories seed " +
               std::to_string(kRandomSeed));
  RecordProperty("seed", std::to_string(seed));
  uwb::Rng rng(seed);
  constexpr int kSamples = 400;
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(c.name);
    int checked = 0;
    for (int i = 0; i < kSamples; ++i) {
      const double t = rng.uniform(2 * kH, c.t_max);
      if (skip(c, t)) continue;
      ++checked;
      const Pose pm = c.traj->at(t - kH), p0 = c.traj->at(t), pp = c.traj->at(t + kH);
      const Vec3 v_num = (pp.p - pm.p) / (2 * kH);
      const Vec3 a_num = (pp.v - pm.v) / (2 * kH);
      const double w_num = wrap(pp.yaw_rad - pm.yaw_rad) / (2 * kH);
      EXPECT_LT((v_num - p0.v).norm(), kVelTol) << "t = " << t;
      EXPECT_LT((a_num - p0.a).norm(), kAccTol) << "t = " << t;
      EXPECT_NEAR(w_num, p0.yaw_rate_rps, kYawRateTol) << "t = " << t;
      EXPECT_LT((c.traj->position(t) - p0.p).norm(), kExact) << "t = " << t;
    }
    // The skips are rare: the test must not be vacuous.
    EXPECT_GE(checked, kSamples * 9 / 10);
  }
}

TEST(AllTrajectories, PureFunctionsOfTimeAndNegativeTimeIsZero) {
  const std::uint64_t seed = 5;
  SCOPED_TRACE("seed " + std::to_string(seed));
  uwb::Rng rng(seed);
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(c.name);
    std::vector<double> ts(100);
    for (double& t : ts) t = rng.uniform(0, c.t_max);
    std::vector<Vec3> fwd;
    for (double t : ts) fwd.push_back(c.traj->at(t).p);
    for (std::size_t i = ts.size(); i-- > 0;) EXPECT_EQ(c.traj->at(ts[i]).p, fwd[i]);
    EXPECT_EQ(c.traj->at(-1).p, c.traj->at(0).p);
    EXPECT_EQ(c.traj->at(-1).yaw_rad, c.traj->at(0).yaw_rad);
  }
}

TEST(AllTrajectories, YawFollowsTheMotion) {
  const std::uint64_t seed = 11;
  SCOPED_TRACE("seed " + std::to_string(seed));
  uwb::Rng rng(seed);
  for (const Case& c : all_cases()) {
    if (!c.yaw_along_motion) continue;
    SCOPED_TRACE(c.name);
    int moving = 0;
    for (int i = 0; i < 300; ++i) {
      const Pose p = c.traj->at(rng.uniform(0, c.t_max));
      if (std::hypot(p.v.x(), p.v.y()) < 1e-3) continue;
      ++moving;
      EXPECT_NEAR(wrap(p.yaw_rad - std::atan2(p.v.y(), p.v.x())), 0.0, kExact);
    }
    EXPECT_GT(moving, 100);
  }
}

TEST(RandomWaypoint, InsideAreaAtDrawnSpeedsAndReproducible) {
  const std::uint64_t seed = kRandomSeed;
  SCOPED_TRACE("seed " + std::to_string(seed));
  RecordProperty("seed", std::to_string(seed));
  const double duration = 600;
  const TrajectoryPtr a = make_random_waypoint(kRwpArea, 0.5, 1.5, 3, duration, seed);
  const TrajectoryPtr b = make_random_waypoint(kRwpArea, 0.5, 1.5, 3, duration, seed);
  const TrajectoryPtr other = make_random_waypoint(kRwpArea, 0.5, 1.5, 3, duration, seed + 1);
  int paused = 0, differ = 0;
  double path_m = 0;
  Vec3 prev = a->at(0).p;
  for (int i = 0; i <= 6100; ++i) {
    const double t = 0.1 * i;
    const Pose p = a->at(t);
    ASSERT_TRUE(kRwpArea.contains(p.p)) << "t = " << t;
    const double s = p.v.norm();
    if (s == 0) {
      ++paused;
    } else {
      EXPECT_GE(s, 0.5 - kExact) << "t = " << t;
      EXPECT_LE(s, 1.5 + kExact) << "t = " << t;
    }
    EXPECT_EQ(p.p, b->at(t).p) << "same seed, t = " << t;
    if ((p.p - other->at(t).p).norm() > 1e-3) ++differ;
    path_m += (p.p - prev).norm();
    prev = p.p;
  }
  EXPECT_GT(paused, 100);           // pauses are drawn (mean 1.5 s per leg)
  EXPECT_GT(path_m, 0.5 * duration * 0.5);  // it really travels (mean speed ~1 m/s minus pauses)
  EXPECT_GT(differ, 6000);          // a different seed is a different path
  // After duration_s it stays at the last point.
  EXPECT_EQ(a->at(duration + 5).p, a->at(duration + 500).p);
  EXPECT_EQ(a->at(duration + 5).v, Vec3::Zero());
  EXPECT_LT((a->at(duration + 5).p - a->at(duration - 1e-9).p).norm(), 1e-8);
}

TEST(Walker, InsideAreaAtMeanSpeedAndReproducible) {
  const std::uint64_t seed = kRandomSeed;
  SCOPED_TRACE("seed " + std::to_string(seed));
  RecordProperty("seed", std::to_string(seed));
  const double duration = 3600;
  const WalkerParams prm;
  const TrajectoryPtr w = make_walker(kWalkArea, 1.1, prm, duration, seed);
  const TrajectoryPtr same = make_walker(kWalkArea, 1.1, prm, duration, seed);
  const TrajectoryPtr other = make_walker(kWalkArea, 1.1, prm, duration, seed + 1);
  double sum_s = 0, sum_s2 = 0, sum_w2 = 0;
  Vec3 lo = w->at(0).p, hi = lo;
  int n = 0, differ = 0;
  for (double t = 0; t < duration; t += 0.1, ++n) {
    const Pose p = w->at(t);
    ASSERT_TRUE(kWalkArea.contains(p.p)) << "t = " << t;
    ASSERT_EQ(p.p.z(), 1.1);
    lo = lo.cwiseMin(p.p);
    hi = hi.cwiseMax(p.p);
    const double s = p.v.norm();
    sum_s += s;
    sum_s2 += s * s;
    sum_w2 += p.yaw_rate_rps * p.yaw_rate_rps;
    if (n % 10 == 0) {
      EXPECT_EQ(p.p, same->at(t).p) << "same seed, t = " << t;
      if ((p.p - other->at(t).p).norm() > 1e-3) ++differ;
    }
  }
  const double mean = sum_s / n, sd = std::sqrt(sum_s2 / n - mean * mean);
  // ~3600 / (2 tau) = 360 independent speeds: the sample mean is within 0.2 / sqrt(360) = 0.01
  // of 1.3, so 15% (0.2 m/s) fails only for a wrong model.
  EXPECT_NEAR(mean, prm.mean_speed_mps, 0.15 * prm.mean_speed_mps);
  EXPECT_NEAR(sd, prm.speed_sigma_mps, 0.25 * prm.speed_sigma_mps);
  // Turning rate: stationary sigma turn_sigma_rps (the walk's own rate, smooth at 20 Hz).
  EXPECT_NEAR(std::sqrt(sum_w2 / n), prm.turn_sigma_rps, 0.2 * prm.turn_sigma_rps);
  // In an hour it explores the whole area, walls included.
  EXPECT_LT(lo.x(), kWalkArea.min.x() + 0.2);
  EXPECT_GT(hi.x(), kWalkArea.max.x() - 0.2);
  EXPECT_LT(lo.y(), kWalkArea.min.y() + 0.2);
  EXPECT_GT(hi.y(), kWalkArea.max.y() - 0.2);
  EXPECT_GT(differ, n / 10 - 5);
  // After duration_s: still, at the last point.
  const Pose end = w->at(duration + 1), later = w->at(duration + 1e3);
  EXPECT_EQ(end.p, later.p);
  EXPECT_EQ(end.v, Vec3::Zero());
  EXPECT_EQ(end.a, Vec3::Zero());
  EXPECT_LT((end.p - w->at(duration - 1e-9).p).norm(), 1e-8);
}

TEST(Walker, OtherMeanSpeedAndStraightWithoutTurning) {
  const std::uint64_t seed = 3;
  SCOPED_TRACE("seed " + std::to_string(seed));
  WalkerParams slow;
  slow.mean_speed_mps = 0.6;
  slow.speed_sigma_mps = 0.1;
  const TrajectoryPtr w = make_walker(kWalkArea, 1.0, slow, 2000, seed);
  double sum = 0;
  int n = 0;
  for (double t = 0; t < 2000; t += 0.1, ++n) sum += w->at(t).v.norm();
  EXPECT_NEAR(sum / n, 0.6, 0.15 * 0.6);

  // No turning: straight lines between reflections, so |cos yaw| and |sin yaw| never change.
  WalkerParams straight;
  straight.turn_sigma_rps = 0;
  const TrajectoryPtr s = make_walker(kWalkArea, 1.0, straight, 600, seed);
  const double yaw0 = s->at(0).yaw_rad;
  for (double t = 0; t < 600; t += 0.37) {
    const Pose p = s->at(t);
    ASSERT_TRUE(kWalkArea.contains(p.p));
    EXPECT_NEAR(p.yaw_rate_rps, 0.0, 1e-9) << "t = " << t;
    EXPECT_NEAR(std::abs(std::cos(p.yaw_rad)), std::abs(std::cos(yaw0)), 1e-9) << "t = " << t;
  }
}

TEST(Uav, FollowsTheWaypointPath) {
  const std::vector<Vec3> pts = {Vec3(0, 0, 1), Vec3(4, 0, 2), Vec3(4, 4, 2), Vec3(0, 4, 1)};
  const TrajectoryPtr uav = make_uav(pts, 2.0, true, true);
  const TrajectoryPtr path = make_waypoints(pts, 2.0, true, 0);
  for (double t = 0; t < 30; t += 0.13) {
    EXPECT_LT((uav->at(t).p - path->at(t).p).norm(), kExact);
    EXPECT_EQ(uav->at(t).yaw_rad, path->at(t).yaw_rad);
  }
}

// Fixed yaw: the first leg is vertical, so the initial yaw is that of the next leg (+x, 0) and
// it turns at the limit (1 rad/s) to 2 rad, reached at t = 2 s, then holds it.
TEST(Uav, TurnsAtTheRateLimitTowardsTheFixedYaw) {
  const TrajectoryPtr u =
      make_uav({Vec3(1, 1, 0), Vec3(1, 1, 5), Vec3(6, 1, 5)}, 1.0, false, false, 2.0);
  EXPECT_NEAR(u->at(0).yaw_rad, 0.0, kExact);
  EXPECT_NEAR(u->at(1.0).yaw_rad, 1.0, kExact);
  EXPECT_NEAR(u->at(1.5).yaw_rate_rps, kUavMaxYawRate_rps, kExact);
  for (double t : {2.0, 3.0, 7.5, 100.0}) {
    EXPECT_NEAR(u->at(t).yaw_rad, 2.0, kExact) << t;
    EXPECT_EQ(u->at(t).yaw_rate_rps, 0.0) << t;
  }
  for (double t = 0; t < 12; t += 0.01) EXPECT_LE(std::abs(u->at(t).yaw_rate_rps), 1.0);
  EXPECT_LT((u->at(7.5).p - Vec3(3.5, 1, 5)).norm(), kExact);  // the path is the waypoints'

  // The short way round: from 3 rad to -3 rad is +0.283 rad through pi, not -6 rad.
  const TrajectoryPtr v = make_uav({Vec3(0, 0, 0), Vec3(std::cos(3.0), std::sin(3.0), 0)}, 0.1,
                                   false, false, -3.0);
  EXPECT_NEAR(v->at(0).yaw_rad, 3.0, kExact);
  EXPECT_GT(v->at(0.1).yaw_rate_rps, 0);
  EXPECT_NEAR(wrap(v->at(0.2).yaw_rad - 3.2), 0.0, kExact);
  EXPECT_NEAR(v->at(1.0).yaw_rad, -3.0, kExact);
}

// A tag 0.2 m ahead of a body turning in place draws a circle of radius 0.2 m: v = w z x r,
// a = alpha z x r - w^2 r.
TEST(Offset, TagAheadOfABodyTurningInPlaceMovesOnACircle) {
  const Vec3 c(2, 3, 1);
  const auto spin = std::make_shared<const Spinner>(c, 0.3, 0.8, 0.1);
  const TrajectoryPtr tag = make_offset(spin, Vec3(0.2, 0, 0));
  EXPECT_FALSE(tag->is_static());
  for (double t = 0; t < 20; t += 0.173) {
    const Pose p = tag->at(t);
    const Vec3 r = p.p - c;
    EXPECT_NEAR(r.head<2>().norm(), 0.2, kExact) << "t = " << t;
    EXPECT_NEAR(r.z(), 0.0, kExact);
    const Pose b = spin->at(t);
    EXPECT_LT((r - 0.2 * Vec3(std::cos(b.yaw_rad), std::sin(b.yaw_rad), 0)).norm(), kExact);
    const double w = spin->yaw_rate(t);
    const Vec3 z_x_r(-r.y(), r.x(), 0);
    EXPECT_LT((p.v - w * z_x_r).norm(), kExact) << "t = " << t;
    // alpha comes from a one-sided difference of an exactly linear yaw rate: rounding only.
    EXPECT_LT((p.a - (spin->alpha() * z_x_r - w * w * r)).norm(), 1e-7) << "t = " << t;
    EXPECT_EQ(p.yaw_rad, b.yaw_rad);
  }

  // The same with the library's own turning in place: a UAV climbing straight up (yaw 0, no
  // horizontal leg) turning to 1.5 rad.
  const TrajectoryPtr climb = make_uav({Vec3(2, 3, 1), Vec3(2, 3, 4)}, 1.0, false, false, 1.5);
  const TrajectoryPtr arm = make_offset(climb, Vec3(0.2, 0, 0));
  for (double t = 0; t < 3; t += 0.05) {
    const Vec3 r = arm->at(t).p - climb->at(t).p;
    EXPECT_NEAR(r.head<2>().norm(), 0.2, kExact);
    EXPECT_NEAR(std::atan2(r.y(), r.x()), std::min(t, 1.5), kExact);
  }
}

TEST(Offset, StaticParentAndZeroOffset) {
  const TrajectoryPtr base = make_static(Vec3(1, 1, 1), kPi / 2);
  const TrajectoryPtr mounted = make_offset(base, Vec3(0.2, 0, 0.1));
  EXPECT_TRUE(mounted->is_static());
  EXPECT_LT((mounted->position(3) - Vec3(1, 1.2, 1.1)).norm(), kExact);
  EXPECT_EQ(mounted->at(3).v, Vec3::Zero());
  const TrajectoryPtr fig = make_figure8(Vec3(0, 0, 1), 3, 2, 10);
  const TrajectoryPtr same = make_offset(fig, Vec3::Zero());
  for (double t : {0.0, 1.7, 8.2}) {
    EXPECT_LT((same->at(t).p - fig->at(t).p).norm(), kExact);
    EXPECT_LT((same->at(t).v - fig->at(t).v).norm(), kExact);
    EXPECT_LT((same->at(t).a - fig->at(t).a).norm(), kExact);
  }
}

template <class F>
void expect_invalid(F&& make, const std::string& field) {
  try {
    make();
    ADD_FAILURE() << "no exception, expected one naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(field + ": ", 0), 0u) << e.what();
  }
}

TEST(Factories, BadParametersNameTheField) {
  const Vec3 o = Vec3::Zero(), x(1, 0, 0);
  const double nan = std::nan("");
  expect_invalid([&] { make_static(Vec3(nan, 0, 0)); }, "p");
  expect_invalid([&] { make_line(o, x, 0, false); }, "speed_mps");
  expect_invalid([&] { make_line(o, x, -1, true); }, "speed_mps");
  expect_invalid([&] { make_line(o, x, nan, true); }, "speed_mps");
  expect_invalid([&] { make_line(o, o, 1, true); }, "to");
  expect_invalid([&] { make_waypoints({o}, 1, false); }, "points");
  expect_invalid([&] { make_waypoints({o, o, o}, 1, true, 1); }, "points");
  expect_invalid([&] { make_waypoints({o, Vec3(nan, 0, 0)}, 1, true); }, "points");
  expect_invalid([&] { make_waypoints({o, x}, 0, true); }, "speed_mps");
  expect_invalid([&] { make_waypoints({o, x}, 1, true, -1); }, "pause_s");
  expect_invalid([&] { make_figure8(o, 1, 1, 0); }, "period_s");
  expect_invalid([&] { make_figure8(o, 0, 1, 10); }, "half_x");
  expect_invalid([&] { make_figure8(o, 1, -1, 10); }, "half_y");
  expect_invalid([&] { make_zshape(o, 1, 1, 0); }, "speed_mps");
  expect_invalid([&] { make_zshape(o, 0, 1, 1); }, "half_x");
  const Box flat{Vec3(0, 0, 0), Vec3(5, 0, 1)};
  expect_invalid([&] { make_random_waypoint(flat, 1, 2, 0, 10, 1); }, "area");
  expect_invalid([&] { make_random_waypoint(kRwpArea, 0, 2, 0, 10, 1); }, "speed_min_mps");
  expect_invalid([&] { make_random_waypoint(kRwpArea, 2, 1, 0, 10, 1); }, "speed_max_mps");
  expect_invalid([&] { make_random_waypoint(kRwpArea, 1, 2, -1, 10, 1); }, "pause_max_s");
  expect_invalid([&] { make_random_waypoint(kRwpArea, 1, 2, 0, 0, 1); }, "duration_s");
  expect_invalid([&] { make_random_waypoint(kRwpArea, 1, 2, 0, 1e9, 1); }, "duration_s");
  WalkerParams bad;
  expect_invalid([&] { make_walker(flat, 1, bad, 10, 1); }, "area");
  expect_invalid([&] { make_walker(kWalkArea, 1, bad, -1, 1); }, "duration_s");
  expect_invalid([&] { make_walker(kWalkArea, nan, bad, 10, 1); }, "z");
  bad.mean_speed_mps = -1;
  expect_invalid([&] { make_walker(kWalkArea, 1, bad, 10, 1); }, "mean_speed_mps");
  bad = {};
  bad.speed_sigma_mps = -0.1;
  expect_invalid([&] { make_walker(kWalkArea, 1, bad, 10, 1); }, "speed_sigma_mps");
  bad = {};
  bad.speed_tau_s = 0;
  expect_invalid([&] { make_walker(kWalkArea, 1, bad, 10, 1); }, "speed_tau_s");
  bad = {};
  bad.turn_sigma_rps = -1;
  expect_invalid([&] { make_walker(kWalkArea, 1, bad, 10, 1); }, "turn_sigma_rps");
  expect_invalid([&] { make_uav({o}, 1, false, true); }, "points");
  expect_invalid([&] { make_uav({o, x}, 0, false, true); }, "speed_mps");
  expect_invalid([&] { make_uav({o, x}, 1, false, false, nan); }, "fixed_yaw_rad");
  expect_invalid([&] { make_offset(nullptr, x); }, "parent");
  expect_invalid([&] { make_offset(make_static(o), Vec3(nan, 0, 0)); }, "offset_body");

  // The exact wording a scenario reader prefixes with its YAML path.
  auto message = [](auto&& make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message([&] { make_line(o, x, 0, false); }), "speed_mps: must be > 0");
  EXPECT_EQ(message([&] { make_waypoints({o}, 1, false); }), "points: needs at least 2 points");
  EXPECT_EQ(message([&] { make_figure8(o, 1, 1, -2); }), "period_s: must be > 0");
  EXPECT_EQ(message([&] { make_walker(flat, 1, {}, 10, 1); }), "area: min must be < max");
}

}  // namespace
}  // namespace uwb::sim
