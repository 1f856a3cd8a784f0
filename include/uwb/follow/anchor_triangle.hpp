/// @file anchor_triangle.hpp
/// The follower UAV's three UWB anchors (thesis 3.1.1, Fig. 3.3): on an equilateral triangle at
/// distance b from the UAV's centre, expressed in the UAV frame <U>.
///
/// Frame <U> (thesis Fig. 3.3/3.4): origin at the UAV centre of mass, X_u forward (the axis along
/// which the leader is followed at d*), Z_u pointing down, Y_u completing a right-handed frame
/// (to the right). The anchors lie in the X_u Y_u plane, z_i = 0 (thesis: "z_i = 0 for all i").
///
/// Orientation (assumed: the figure is not reproduced in the text we have): anchor 1 on the
/// +X_u axis (forward), anchors 2 and 3 at +120 deg and +240 deg from it, angles measured from
/// X_u towards Y_u (clockwise seen from above, since Z_u points down):
///     a_i = b [cos(phi_i), sin(phi_i), 0],  phi_i = (i - 1) 2 pi / 3,  i = 1, 2, 3.
/// Any rotation of the triangle gives the same GDOP pattern rotated; this one puts a vertex on
/// the forward axis where the leader is expected.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include "uwb/core/types.hpp"

namespace uwb::follow {

/// The thesis's chosen baseline b = 20 cm (3.1.2, "Anchors distance" and "Validation").
inline constexpr double kThesisBaseline_m = 0.20;

/// The three anchors' positions uav_p_anchor[i] in <U> for baseline `b_m` (> 0), all at
/// height `z_offset_m` along Z_u (default 0 as in the thesis; negative is above the centre,
/// since Z_u points down).
inline std::array<Vec3, 3> anchor_triangle(double b_m, double z_offset_m = 0.0) {
  std::array<Vec3, 3> uav_p_anchor;
  for (std::size_t i = 0; i < 3; ++i) {
    const double phi = static_cast<double>(i) * 2.0 * std::numbers::pi / 3.0;
    uav_p_anchor[i] = Vec3(b_m * std::cos(phi), b_m * std::sin(phi), z_offset_m);
  }
  return uav_p_anchor;
}

}  // namespace uwb::follow
