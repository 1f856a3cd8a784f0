// The filters' steps allocate nothing (fixed-size Eigen storage; the particle filter sizes its
// buffers once). Counts global operator new calls around predict / update.
//
// GCC 12 flags the replaced operator delete's free() as mismatched with the replaced operator
// new's malloc() once both are inlined into gtest's code (a false positive: they do pair up).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "uwb/filter/extended_kalman_filter.hpp"
#include "uwb/filter/gaussian_proposal.hpp"
#include "uwb/filter/particle_filter.hpp"
#include "uwb/filter/position_measurement.hpp"
#include "uwb/filter/range_measurement.hpp"
#include "uwb/model/constant_velocity.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer takes one and gives it back
// through the sized delete above): every new of the binary must pair with this free.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace uwb::filter {
namespace {

TEST(FilterAllocation, KalmanAndParticleStepsDoNotAllocate) {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  const model::ConstantVelocity3D f{0.1, 0.5};
  ExtendedKalmanFilter<6> ekf(Vec6::Zero(), Mat6::Identity());
  const RangeMeasurement<6> range{Vec3(5, 1, 2), 0.1};
  PositionMeasurement<6, 3> pos;
  ParticleOptions popts;
  popts.particles = 200;
  ParticleFilter<6> pf(popts, 3);
  pf.initialize(Vec6::Zero(), Mat6::Identity());
  const GaussianProposal<model::ConstantVelocity3D> q(f);
  const long before = g_allocations.load();
  for (int k = 0; k < 20; ++k) {
    ekf.predict(f);
    ekf.update(range, 5.0);
    ekf.update(pos, Eigen::Vector3d(0.1, 0, 0));
    pf.predict(q);
    pf.update([](const Vec6& x) { return -0.5 * x.head<3>().squaredNorm(); });
    pf.resample();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace uwb::filter
