/// @file types.hpp
/// Eigen aliases used across uwbkit. Points are in the site (world) frame unless named otherwise.
#pragma once

#include <Eigen/Core>

namespace uwb {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// Upper-triangular covariance of a 3-D position as stored in `position` records:
/// xx, xy, xz, yy, yz, zz.
using CovUpper = Eigen::Matrix<double, 6, 1>;

/// Packs a symmetric 3x3 covariance into the record order (xx, xy, xz, yy, yz, zz).
inline CovUpper pack_cov(const Mat3& c) {
  CovUpper u;
  u << c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2);
  return u;
}

/// Inverse of pack_cov.
inline Mat3 unpack_cov(const CovUpper& u) {
  Mat3 c;
  c << u(0), u(1), u(2), u(1), u(3), u(4), u(2), u(4), u(5);
  return c;
}

}  // namespace uwb
