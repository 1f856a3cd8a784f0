// Range and range-difference models (thesis eq. (3.2), (3.10)); Jacobians w.r.t. position.
#include "uwb/model/range_model.hpp"

namespace uwb::model {

double TwrRange::predict(const Vec3& p, Eigen::Matrix<double, 1, 3>* J_z_p) const {
  const Vec3 d = p - anchor;
  const double r = d.norm();
  if (J_z_p) {
    if (r > 0)
      *J_z_p = d.transpose() / r;
    else
      J_z_p->setZero();
  }
  return r;
}

double TdoaRange::predict(const Vec3& p, Eigen::Matrix<double, 1, 3>* J_z_p) const {
  Eigen::Matrix<double, 1, 3> Ja, Jb;
  const double ra = TwrRange{anchor_a}.predict(p, J_z_p ? &Ja : nullptr);
  const double rb = TwrRange{anchor_b}.predict(p, J_z_p ? &Jb : nullptr);
  if (J_z_p) *J_z_p = Jb - Ja;
  return rb - ra;
}

}  // namespace uwb::model
