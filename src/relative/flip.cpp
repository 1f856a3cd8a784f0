// Flip removal from the sign of node 0's turn, thesis Corollary 2 (flip.hpp).
#include "uwb/relative/flip.hpp"

#include <cmath>

namespace uwb::relative {

double turn_angle_rad(const Vec2& p0, const Vec2& p1, const Vec2& p2) {
  const Vec2 a = p1 - p0;  // t_k
  const Vec2 b = p2 - p1;  // t_{k+1}
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
}

FlipDecision decide_flip(const Vec2& p0, const Vec2& p1, const Vec2& p2, Turn known,
                         const FlipOptions& opts) {
  FlipDecision d;
  d.turn_rad = turn_angle_rad(p0, p1, p2);
  if (!std::isfinite(d.turn_rad)) {
    d.status = SolveStatus::kInvalidInput;
    d.turn_rad = 0;
    return d;
  }
  if (known == Turn::kUnknown) {
    d.status = SolveStatus::kTooFewMeasurements;
    return d;
  }
  if ((p1 - p0).norm() < opts.min_step_m || (p2 - p1).norm() < opts.min_step_m ||
      std::abs(d.turn_rad) < opts.min_turn_rad) {
    d.status = SolveStatus::kAmbiguousFlip;
    return d;
  }
  const bool map_ccw = d.turn_rad > 0;
  d.flip = map_ccw != (known == Turn::kCounterClockwise);
  d.status = SolveStatus::kOk;
  return d;
}

Points<2> reflect_y(const Points<2>& p) {
  Points<2> q = p;
  q.row(1) = -q.row(1);
  return q;
}

}  // namespace uwb::relative
