// DoP family, thesis eq. (3.7)-(3.9): closed-form geometries derived by hand, degenerate cases,
// and the planning map against the point functions.
#include "uwb/solve/dop.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "seed.hpp"
#include "uwb/core/random.hpp"

namespace uwb::solve {
namespace {

constexpr double kTol = 1e-12;

std::vector<Vec3> square(double half, double z = 0) {
  return {Vec3(-half, -half, z), Vec3(half, -half, z), Vec3(half, half, z), Vec3(-half, half, z)};
}

std::vector<Vec3> cube_corners(double half) {
  std::vector<Vec3> a;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) a.emplace_back(sx * half, sy * half, sz * half);
  return a;
}

Options planar() {
  Options o;
  o.dim = 2;
  return o;
}

// Four anchors on a square, tag at the centre, 2-D: P^T P = 2 I, Q = I / 2, HDOP = 1 exactly.
TEST(RangeDop, SquareCentreIsOne) {
  const Dop d = range_dop(square(5.0), Vec3::Zero(), planar());
  ASSERT_EQ(d.status, SolveStatus::kOk);
  EXPECT_NEAR(d.hdop, 1.0, kTol);
  EXPECT_EQ(d.vdop, 0.0);
  EXPECT_NEAR(d.pdop, 1.0, kTol);
  EXPECT_NEAR(d.gdop, 1.0, kTol);
}

// Eight anchors on the corners of a cube, tag at the centre: u = (+-1, +-1, +-1) / sqrt(3),
// P^T P = 8/3 I, Q = 3/8 I: HDOP = sqrt(3/4), VDOP = sqrt(3/8), PDOP = GDOP = sqrt(9/8).
TEST(RangeDop, CubeCentre3d) {
  const Dop d = range_dop(cube_corners(2.0), Vec3::Zero());
  ASSERT_EQ(d.status, SolveStatus::kOk);
  EXPECT_NEAR(d.hdop, std::sqrt(0.75), kTol);
  EXPECT_NEAR(d.vdop, std::sqrt(3.0 / 8.0), kTol);
  EXPECT_NEAR(d.pdop, std::sqrt(9.0 / 8.0), kTol);
  EXPECT_NEAR(d.gdop, d.pdop, kTol);
}

// Six anchors at +-L on each axis: P^T P = 2 I, so HDOP = 1, VDOP = sqrt(1/2): VDOP must be the
// square root of sigma_zz^2 (the thesis's (3.8) prints it without the root).
TEST(RangeDop, AxisOctahedronVdopIsRoot) {
  const std::vector<Vec3> a = {Vec3(3, 0, 0), Vec3(-3, 0, 0), Vec3(0, 3, 0),
                               Vec3(0, -3, 0), Vec3(0, 0, 3), Vec3(0, 0, -3)};
  const Dop d = range_dop(a, Vec3::Zero());
  ASSERT_EQ(d.status, SolveStatus::kOk);
  EXPECT_NEAR(d.hdop, 1.0, kTol);
  EXPECT_NEAR(d.vdop, std::sqrt(0.5), kTol);
  EXPECT_NEAR(d.pdop, std::sqrt(1.5), kTol);
}

// Known height h above a square of half-side 5: rho^2 = 50 + h^2 and sum u_x^2 = 100 / rho^2,
// so Q = rho^2 / 100 I and HDOP = sqrt(rho^2 / 50). With h = 5: sqrt(1.5).
TEST(RangeDop, KnownHeightUsesSlantGeometry) {
  Options o = planar();
  o.known_height_m = 5.0;
  const Dop d = range_dop(square(5.0), Vec3(0, 0, 5.0), o);
  ASSERT_EQ(d.status, SolveStatus::kOk);
  EXPECT_NEAR(d.hdop, std::sqrt(1.5), kTol);
  EXPECT_NEAR(d.pdop, d.hdop, kTol);
  // Planar mode ignores z altogether: HDOP = 1 at any height.
  EXPECT_NEAR(range_dop(square(5.0), Vec3(0, 0, 5.0), planar()).hdop, 1.0, kTol);
}

// TDoA: H = [u, 1]. Cube centre: H^T H = diag(8/3 I, 8): PDOP = sqrt(9/8), GDOP = sqrt(10/8).
// Square centre in 2-D: H^T H = diag(2 I, 4): HDOP = 1, GDOP = sqrt(5/4).
TEST(TdoaDop, ClosedFormWithClockColumn) {
  const Dop c = tdoa_dop(cube_corners(1.0), Vec3::Zero());
  ASSERT_EQ(c.status, SolveStatus::kOk);
  EXPECT_NEAR(c.pdop, std::sqrt(9.0 / 8.0), kTol);
  EXPECT_NEAR(c.gdop, std::sqrt(10.0 / 8.0), kTol);
  const Dop s = tdoa_dop(square(5.0), Vec3::Zero(), planar());
  ASSERT_EQ(s.status, SolveStatus::kOk);
  EXPECT_NEAR(s.hdop, 1.0, kTol);
  EXPECT_NEAR(s.gdop, std::sqrt(1.25), kTol);
}

// Off-centre the clock unknown costs precision: TDoA PDOP >= ranging PDOP.
TEST(TdoaDop, NeverBetterThanRanging) {
  const unsigned seed = 20240611;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  for (int t = 0; t < 100; ++t) {
    std::vector<Vec3> a;
    for (int i = 0; i < 6; ++i) a.push_back(rng.uniform_vector<3>(-10, 10));
    const Vec3 p = rng.uniform_vector<3>(-10, 10);
    const Dop r = range_dop(a, p), td = tdoa_dop(a, p);
    ASSERT_EQ(r.status, SolveStatus::kOk);
    ASSERT_EQ(td.status, SolveStatus::kOk);
    EXPECT_GE(td.pdop, r.pdop * (1 - 1e-12));
    EXPECT_GE(td.gdop, td.pdop);
  }
}

TEST(Dop, DegenerateCasesReturnStatus) {
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0)};
  EXPECT_EQ(range_dop(line, Vec3(1.5, 0, 0), planar()).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(tdoa_dop(line, Vec3(1.5, 0, 0), planar()).status, SolveStatus::kDegenerateGeometry);
  // Off the line the local geometry is fine (only the mirror image is ambiguous).
  EXPECT_EQ(tdoa_dop(line, Vec3(1.5, 2, 0), planar()).status, SolveStatus::kOk);
  // Coplanar anchors and a tag in their plane: z is unobservable in 3-D.
  EXPECT_EQ(range_dop(square(5.0), Vec3(1, 2, 0)).status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(range_dop({Vec3(0, 0, 0)}, Vec3(1, 1, 0), planar()).status,
            SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(tdoa_dop({Vec3(0, 0, 0), Vec3(4, 0, 0)}, Vec3(1, 1, 0), planar()).status,
            SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(range_dop(square(5.0), Vec3(NAN, 0, 0), planar()).status, SolveStatus::kInvalidInput);
  Options bad;
  bad.dim = 4;
  EXPECT_EQ(range_dop(square(5.0), Vec3::Zero(), bad).status, SolveStatus::kInvalidInput);
  // A point exactly on an anchor is finite (that anchor's row is zero).
  const Dop on = range_dop(square(5.0), Vec3(5, 5, 0), planar());
  EXPECT_EQ(on.status, SolveStatus::kOk);
  EXPECT_TRUE(std::isfinite(on.hdop));
}

TEST(DopMap, InclusiveGridMatchesPointFunctions) {
  const auto a = square(5.0, 2.0);
  Options o = planar();
  o.known_height_m = 1.0;
  const std::vector<double> sigma(4, 0.3);
  const auto cells = dop_map(a, sigma, -5, 5, -4, 4, 2.5, 1.0, MapKind::kRange, o);
  ASSERT_EQ(cells.size(), 5u * 4u);  // x: -5..5 step 2.5 lands; y: -4, -1.5, 1, 3.5
  EXPECT_DOUBLE_EQ(cells.front().x, -5.0);
  EXPECT_DOUBLE_EQ(cells[4].x, 5.0);
  EXPECT_DOUBLE_EQ(cells.back().y, 3.5);
  for (const MapCell& c : cells) {
    const Dop d = range_dop(a, Vec3(c.x, c.y, 1.0), o);
    EXPECT_EQ(c.dop.status, d.status);
    EXPECT_DOUBLE_EQ(c.dop.hdop, d.hdop);
    // Equal sigma: CRLB = sigma^2 Q, so its rms is sigma * PDOP.
    EXPECT_NEAR(c.crlb_rms_m, 0.3 * d.pdop, 1e-12);
  }
  const auto td = dop_map(a, sigma, 0, 1, 0, 1, 0.1, 1.0, MapKind::kTdoa, o);
  ASSERT_EQ(td.size(), 11u * 11u);  // 0.1 lands on 1 up to rounding
  for (const MapCell& c : td) {
    ASSERT_EQ(c.dop.status, SolveStatus::kOk);
    // TDoA with per-anchor noise equals the pseudorange bound: rms = sigma * PDOP(TDoA).
    EXPECT_NEAR(c.crlb_rms_m, 0.3 * c.dop.pdop, 1e-9);
  }
  EXPECT_TRUE(dop_map(a, sigma, 0, 1, 0, 1, 0.0, 1.0, MapKind::kRange, o).empty());
  EXPECT_TRUE(dop_map(a, sigma, 1, 0, 0, 1, 0.5, 1.0, MapKind::kRange, o).empty());
}

}  // namespace
}  // namespace uwb::solve
