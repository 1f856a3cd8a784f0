/// @file flip.hpp
/// Flip removal from the sign of the moving node's turn, thesis Corollary 2 (section 2.2.2).
///
/// A map from distances alone is determined up to a reflection (Theorem 1): the flipped map
/// alpha S P of (2.9)-(2.10) fits every distance matrix equally. A reflection turns clockwise
/// turns into counter-clockwise ones, so the sign of the moving node 0's turn between its steps
/// t_k = N_0^{k+1} - N_0^k and t_{k+1} = N_0^{k+2} - N_0^{k+1}, known on board (a gyro, a
/// compass, the walker), tells which of the two maps is the true one.
///
/// The thesis writes the angle as beta = arctan((dy_{k+1} - dy_k) / (dx_{k+1} - dx_k)), the
/// direction of t_{k+1} - t_k; that direction's sign depends on the map's rotation, so it cannot
/// be what the corollary means. We use the relative angle between t_k and t_{k+1}, as the text
/// says: beta = atan2(t_k x t_{k+1}, t_k . t_{k+1}) (positive = counter-clockwise = left).
#pragma once

#include "uwb/relative/embedding.hpp"

namespace uwb::relative {

/// The moving node's turn as known on board.
enum class Turn {
  kUnknown,           ///< no information
  kCounterClockwise,  ///< left turn, beta > 0
  kClockwise,         ///< right turn, beta < 0
};

/// Signed relative angle between t_k = p1 - p0 and t_{k+1} = p2 - p1, in (-pi, pi] [rad].
double turn_angle_rad(const Vec2& p0, const Vec2& p1, const Vec2& p2);

/// Thresholds for deciding a flip (defaults sized for ranges with sigma ~ 0.1 m).
struct FlipOptions {
  double min_step_m = 0.1;        ///< each step must be at least this long
  double min_turn_rad = 0.1745;   ///< |beta| must be at least this (10 degrees)
};

/// The decision: whether the map must be reflected for its turn to match the known one.
struct FlipDecision {
  bool flip = false;              ///< true: reflect the map (see reflect_y)
  double turn_rad = 0;            ///< beta measured in the map
  /// kOk: decided; kAmbiguousFlip: a step shorter than min_step_m or |beta| < min_turn_rad
  /// (no turn, so the flip is not observable); kTooFewMeasurements: `known` is kUnknown.
  SolveStatus status = SolveStatus::kTooFewMeasurements;
};

/// Decides the flip from node 0's positions p0, p1, p2 at epochs k, k+1, k+2 in the map, and
/// the turn known on board.
FlipDecision decide_flip(const Vec2& p0, const Vec2& p1, const Vec2& p2, Turn known,
                         const FlipOptions& opts = {});

/// The reflection used to remove a flip: y -> -y (S' = diag(1, -1), which is -S of (2.9)); it
/// keeps the x-axis, so a frame whose x-axis was fixed by node 0's first step keeps it.
Points<2> reflect_y(const Points<2>& p);

}  // namespace uwb::relative
