// A relative map scored against the truth up to an isometry (relative/map_score.hpp).
#include "uwb/relative/map_score.hpp"

#include <algorithm>
#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/relative/procrustes.hpp"

namespace uwb::relative {

std::string MapScoreOptions::validate() const {
  if (std::string e = smacof.validate(); !e.empty()) return "smacof." + e;
  return {};
}

template <int D>
MapScore map_and_score(const MatX& range_m, const MatX& weight, const Points<D>& truth,
                       const std::vector<bool>& truth_valid, const std::vector<bool>& in_group,
                       const MapScoreOptions& opts) {
  const Eigen::Index n = range_m.rows();
  UWB_CHECK(range_m.cols() == n && weight.rows() == n && weight.cols() == n &&
                truth.cols() == n && truth_valid.size() == static_cast<std::size_t>(n) &&
                (in_group.empty() || in_group.size() == static_cast<std::size_t>(n)),
            "map_and_score: sizes must match the n x n graph");
  UWB_CHECK(opts.validate().empty(), "map_and_score: invalid MapScoreOptions");
  MapScore sc;
  for (Eigen::Index i = 0; i < n; ++i)
    if (weight.row(i).sum() > 0) sc.mapped.push_back(static_cast<int>(i));
  const int k = static_cast<int>(sc.mapped.size());
  sc.nodes = k;
  const auto node = [&](int i) { return sc.mapped[static_cast<std::size_t>(i)]; };
  MatX r2(k, k), w2(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      r2(i, j) = range_m(node(i), node(j));
      w2(i, j) = weight(node(i), node(j));
    }
  if (k < D + 1) {
    sc.status = SolveStatus::kTooFewMeasurements;
    return sc;
  }
  const Embedding<D> emb = smacof<D>(r2, w2, opts.smacof);
  sc.status = emb.status;
  sc.stress = emb.stress;
  sc.iterations = emb.iterations;
  if (!usable(emb.status)) return sc;
  // Score: the best rigid motion (with reflection unless told otherwise) onto the truth.
  Points<D> t(D, k);
  VecX wt = VecX::Zero(k);
  for (int i = 0; i < k; ++i) {
    t.col(i) = truth.col(node(i));
    wt(i) = truth_valid[static_cast<std::size_t>(node(i))] ? 1.0 : 0.0;
  }
  ProcrustesOptions po;
  po.allow_reflection = opts.allow_reflection;
  const auto al = align_procrustes<D>(emb.points, t, wt, po);
  if (!usable(al.status)) return sc;
  const Points<D> mapped = al.dst_T_src.apply(emb.points);
  double e2 = 0, e2g = 0;
  int nv = 0, ng = 0;
  for (int i = 0; i < k; ++i) {
    if (wt(i) == 0) continue;
    const double d2 = (mapped.col(i) - t.col(i)).squaredNorm();
    e2 += d2;
    ++nv;
    if (!in_group.empty() && in_group[static_cast<std::size_t>(node(i))]) {
      e2g += d2;
      ++ng;
    }
  }
  sc.rmse_m = std::sqrt(e2 / std::max(nv, 1));
  sc.rmse_group_m = ng ? std::sqrt(e2g / ng) : 0;
  sc.scored = true;
  return sc;
}

template MapScore map_and_score<2>(const MatX&, const MatX&, const Points<2>&,
                                   const std::vector<bool>&, const std::vector<bool>&,
                                   const MapScoreOptions&);
template MapScore map_and_score<3>(const MatX&, const MatX&, const Points<3>&,
                                   const std::vector<bool>&, const std::vector<bool>&,
                                   const MapScoreOptions&);

}  // namespace uwb::relative
