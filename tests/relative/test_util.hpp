// Helpers shared by the relative-module suites: seeded random configurations (seeds printed),
// distance matrices, the isometry-invariant comparison.
#pragma once

#include <cstdint>
#include <cstdio>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/relative/embedding.hpp"
#include "uwb/relative/procrustes.hpp"

namespace uwb::relative::testing {

using uwb::test::print_seed;

/// n points uniform in a side x side square (cube in 3-D).
template <int D>
Points<D> random_points(int n, double side, uwb::Rng& rng) {
  Points<D> p(D, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) p(k, i) = rng.uniform(0.0, side);
  return p;
}

template <int D>
MatX ranges_of(const Points<D>& p) {
  const Eigen::Index n = p.cols();
  MatX r(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) r(i, j) = (p.col(i) - p.col(j)).norm();
  return r;
}

/// Symmetric Gaussian noise on the off-diagonal entries.
inline MatX with_noise(const MatX& r, double sigma, uwb::Rng& rng) {
  MatX out = r;
  for (Eigen::Index j = 0; j < r.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) out(i, j) = out(j, i) = r(i, j) + rng.normal(0.0, sigma);
  return out;
}

/// RMS distance between `est` and `truth` after the best rigid motion with reflection: zero iff
/// they are the same up to the isometry MDS cannot see.
template <int D>
double rms_up_to_isometry(const Points<D>& est, const Points<D>& truth) {
  ProcrustesOptions po;
  po.allow_reflection = true;
  return align_procrustes<D>(est, truth, VecX(), po).rms_m;
}

}  // namespace uwb::relative::testing
