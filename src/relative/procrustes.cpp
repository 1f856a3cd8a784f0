// Weighted orthogonal Procrustes (Kabsch / Umeyama without scale), the roto-translation of
// thesis eq. (2.11) (procrustes.hpp).
#include "uwb/relative/procrustes.hpp"

#include <cmath>

#include <Eigen/SVD>

#include "uwb/core/check.hpp"

namespace uwb::relative {

std::string ProcrustesOptions::validate() const {
  if (!(rank_tolerance >= 0 && rank_tolerance < 1)) return "rank_tolerance: must be in [0, 1)";
  return {};
}

template <int D>
Alignment<D> align_procrustes(const Points<D>& src, const Points<D>& dst, const VecX& weights,
                              const ProcrustesOptions& opts) {
  UWB_CHECK(opts.validate().empty(), "align_procrustes: invalid ProcrustesOptions");
  UWB_CHECK(src.cols() == dst.cols(), "align_procrustes: src and dst must have as many points");
  const Eigen::Index n = src.cols();
  UWB_CHECK(weights.size() == 0 || weights.size() == n,
            "align_procrustes: weights must be empty or one per point");
  Alignment<D> out;
  if (!src.allFinite() || !dst.allFinite()) return out;
  const VecX w = weights.size() == 0 ? VecX::Ones(n) : weights;
  if (!w.allFinite() || (w.array() < 0).any()) return out;
  const int used = static_cast<int>((w.array() > 0).count());
  const double wsum = w.sum();
  const int need = opts.allow_reflection ? D + 1 : D;
  if (used < need || !(wsum > 0)) {
    out.status = SolveStatus::kTooFewMeasurements;
    return out;
  }
  const VecD<D> cs = src * w / wsum;
  const VecD<D> cd = dst * w / wsum;
  MatD<D> h = MatD<D>::Zero();  // sum w (s - cs)(d - cd)^T
  double spread = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const VecD<D> a = src.col(i) - cs;
    const VecD<D> b = dst.col(i) - cd;
    h += w(i) * a * b.transpose();
    spread += w(i) * (a.squaredNorm() + b.squaredNorm());
  }
  Eigen::JacobiSVD<MatD<D>> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VecD<D> sv = svd.singularValues();
  MatD<D> r = svd.matrixV() * svd.matrixU().transpose();
  if (!opts.allow_reflection && r.determinant() < 0) {
    MatD<D> s = MatD<D>::Identity();
    s(D - 1, D - 1) = -1;
    r = svd.matrixV() * s * svd.matrixU().transpose();
  }
  out.dst_T_src.R = r;
  out.dst_T_src.t = cd - r * cs;
  double res = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    res += w(i) * (dst.col(i) - out.dst_T_src.apply(VecD<D>(src.col(i)))).squaredNorm();
  out.rms_m = std::sqrt(res / wsum);
  // Rank test: a singular value counts as zero below rank_tolerance * s_0 (or when the points
  // have no spread at all). Reflection: all D must be non-zero; rotation: D - 1 of them.
  const double s0 = sv(0);
  const double floor = opts.rank_tolerance * s0;
  const int rank_needed = opts.allow_reflection ? D : D - 1;
  bool ok = s0 > 1e-300 && spread > 0;
  for (int k = 0; ok && k < rank_needed; ++k) ok = sv(k) > floor;
  out.status = ok ? SolveStatus::kOk : SolveStatus::kDegenerateGeometry;
  return out;
}

template Alignment<2> align_procrustes<2>(const Points<2>&, const Points<2>&, const VecX&,
                                          const ProcrustesOptions&);
template Alignment<3> align_procrustes<3>(const Points<3>&, const Points<3>&, const VecX&,
                                          const ProcrustesOptions&);

}  // namespace uwb::relative
