// Geometry quality: dilution of precision, thesis sec. 3.2.1 eq. (3.7)-(3.8) and sec. 3.2.3
// eq. (3.9), and Cramer-Rao lower bounds for ranging and for TDoA, at one point and on a grid.
//
// Unknowns follow Options as the solvers do: dim 3 solves x, y, z; dim 2 planar ignores every z
// (anchors and point are projected on z = 0); dim 2 with known_height_m keeps the 3-D geometry
// and fixes z. For these point functions the fixed z is the given point's own z (known_height_m
// only selects the mode), so a map at height z and a solver at known height z agree.
//
// Convention at a point exactly on an anchor: the unit vector of eq. (3.9) is undefined there and
// that anchor's row is set to zero (the Jacobian convention of model::TwrRange), which is the
// conservative choice: the bound then comes from the other anchors only.
#include "uwb/solve/dop.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "uwb/model/range_model.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::solve {
namespace {

/// Anchor (or point) in the frame where distances are measured: planar mode drops z.
Vec3 effective(const Vec3& a, const Options& opts) {
  return (opts.dim == 2 && !opts.known_height_m) ? Vec3(a.x(), a.y(), 0.0) : a;
}

bool all_finite(const std::vector<Vec3>& anchors, const Vec3& p) {
  if (!p.allFinite()) return false;
  for (const Vec3& a : anchors)
    if (!a.allFinite()) return false;
  return true;
}

/// Inverts a symmetric positive semi-definite normal matrix; kDegenerateGeometry when its
/// reciprocal condition number is below opts.degenerate_rcond.
SolveStatus invert_normal(const MatX& N, const Options& opts, MatX& Q) {
  Eigen::LLT<MatX> llt(N);
  if (llt.info() != Eigen::Success || !(llt.rcond() >= opts.degenerate_rcond))
    return SolveStatus::kDegenerateGeometry;
  Q = llt.solve(MatX::Identity(N.rows(), N.cols()));
  return Q.allFinite() ? SolveStatus::kOk : SolveStatus::kDegenerateGeometry;
}

/// Unit vector anchor -> point restricted to the n solved coordinates (row of eq. (3.9)).
Eigen::RowVectorXd unit_row(const Vec3& anchor, const Vec3& p, int n) {
  Eigen::Matrix<double, 1, 3> J;
  model::TwrRange{anchor}.predict(p, &J);
  return J.leftCols(n);
}

/// HDOP/VDOP/PDOP from the position block of Q (unit sigma), eq. (3.8).
void fill_position_dops(const MatX& Q, int n, Dop& d) {
  d.hdop = std::sqrt(std::max(0.0, Q(0, 0) + Q(1, 1)));
  // The thesis prints VDoP = sigma_zz^2 in (3.8); read as sqrt(sigma_zz^2) so that VDOP has the
  // same unit as HDOP and PDOP^2 = HDOP^2 + VDOP^2 (the standard definition).
  d.vdop = n == 3 ? std::sqrt(std::max(0.0, Q(2, 2))) : 0.0;
  d.pdop = std::sqrt(d.hdop * d.hdop + d.vdop * d.vdop);
}

Mat3 embed(const MatX& Q, int n) {
  Mat3 out = Mat3::Zero();
  out.topLeftCorner(n, n) = Q.topLeftCorner(n, n);
  return out;
}

}  // namespace

Dop range_dop(const std::vector<Vec3>& anchors, const Vec3& p_world, const Options& opts) {
  Dop d;
  if (!opts.validate().empty() || !all_finite(anchors, p_world)) return d;  // kInvalidInput
  const int n = opts.dim;
  if (static_cast<int>(anchors.size()) < n) {
    d.status = SolveStatus::kTooFewMeasurements;
    return d;
  }
  const Vec3 p = effective(p_world, opts);
  MatX P(anchors.size(), n);  // eq. (3.9)
  for (size_t i = 0; i < anchors.size(); ++i) P.row(i) = unit_row(effective(anchors[i], opts), p, n);
  MatX Q;
  d.status = invert_normal(P.transpose() * P, opts, Q);  // Q = (P^T P)^-1, unit sigma
  if (d.status != SolveStatus::kOk) return d;
  fill_position_dops(Q, n, d);
  d.gdop = d.pdop;  // ranging has no clock unknown (thesis text after (3.8))
  return d;
}

Dop tdoa_dop(const std::vector<Vec3>& anchors, const Vec3& p_world, const Options& opts) {
  Dop d;
  if (!opts.validate().empty() || !all_finite(anchors, p_world)) return d;
  const int n = opts.dim;
  if (static_cast<int>(anchors.size()) < n + 1) {
    d.status = SolveStatus::kTooFewMeasurements;
    return d;
  }
  const Vec3 p = effective(p_world, opts);
  // Pseudorange form of eq. (3.7): rows [unit vector, 1], the last unknown the common clock
  // offset (as a distance). Its position block equals the TDoA bound with unit per-anchor
  // noise, whatever reference is chosen.
  MatX H(anchors.size(), n + 1);
  for (size_t i = 0; i < anchors.size(); ++i) {
    H.row(i).head(n) = unit_row(effective(anchors[i], opts), p, n);
    H(i, n) = 1.0;
  }
  MatX Q;
  d.status = invert_normal(H.transpose() * H, opts, Q);
  if (d.status != SolveStatus::kOk) return d;
  fill_position_dops(Q, n, d);
  d.gdop = std::sqrt(d.pdop * d.pdop + std::max(0.0, Q(n, n)));  // includes sigma_tt
  return d;
}

Mat3 range_crlb(const std::vector<Vec3>& anchors, const std::vector<double>& sigma_m,
                const Vec3& p_world, const Options& opts, SolveStatus* status) {
  SolveStatus st = SolveStatus::kInvalidInput;
  Mat3 out = Mat3::Zero();
  const auto finish = [&](SolveStatus s) {
    if (status) *status = s;
    return s == SolveStatus::kOk ? out : Mat3::Zero();
  };
  if (!opts.validate().empty() || !all_finite(anchors, p_world)) return finish(st);
  if (!sigma_m.empty() && sigma_m.size() != anchors.size()) return finish(st);
  for (double s : sigma_m)
    if (!(s > 0) || !std::isfinite(s)) return finish(st);
  const int n = opts.dim;
  if (static_cast<int>(anchors.size()) < n) return finish(SolveStatus::kTooFewMeasurements);
  const Vec3 p = effective(p_world, opts);
  MatX F = MatX::Zero(n, n);  // Fisher information: sum u u^T / sigma^2
  for (size_t i = 0; i < anchors.size(); ++i) {
    const Eigen::RowVectorXd u = unit_row(effective(anchors[i], opts), p, n);
    const double s = sigma_m.empty() ? 1.0 : sigma_m[i];
    F.noalias() += u.transpose() * u / (s * s);
  }
  MatX Q;
  st = invert_normal(F, opts, Q);
  if (st == SolveStatus::kOk) out = embed(Q, n);
  return finish(st);
}

Mat3 tdoa_crlb(const TdoaProblem& problem, const Vec3& p_world, const Options& opts,
               SolveStatus* status) {
  Mat3 out = Mat3::Zero();
  const auto finish = [&](SolveStatus s) {
    if (status) *status = s;
    return s == SolveStatus::kOk ? out : Mat3::Zero();
  };
  const auto& A = problem.anchors;
  const int na = static_cast<int>(A.size());
  if (!opts.validate().empty() || !all_finite(A, p_world)) return finish(SolveStatus::kInvalidInput);
  if (!problem.anchor_sigma_m.empty() && static_cast<int>(problem.anchor_sigma_m.size()) != na)
    return finish(SolveStatus::kInvalidInput);
  for (double s : problem.anchor_sigma_m)
    if (!(s > 0) || !std::isfinite(s)) return finish(SolveStatus::kInvalidInput);
  for (const auto& pr : problem.pairs)
    if (pr.a < 0 || pr.b < 0 || pr.a >= na || pr.b >= na || pr.a == pr.b)
      return finish(SolveStatus::kInvalidInput);
  const int m = static_cast<int>(problem.pairs.size());
  if (problem.covariance &&
      (problem.covariance->rows() != m || problem.covariance->cols() != m ||
       !problem.covariance->allFinite()))
    return finish(SolveStatus::kInvalidInput);
  const int n = opts.dim;
  if (m < n) return finish(SolveStatus::kTooFewMeasurements);

  const Vec3 p = effective(p_world, opts);
  MatX J(m, n);
  for (int k = 0; k < m; ++k) {
    Eigen::Matrix<double, 1, 3> Jk;
    model::TdoaRange{effective(A[problem.pairs[k].a], opts), effective(A[problem.pairs[k].b], opts)}
        .predict(p, &Jk);
    J.row(k) = Jk.leftCols(n);
  }
  // Fisher information J^T C^+ J. The pseudo-inverse makes redundant pair sets (e.g. every pair
  // of anchors, whose per-anchor covariance has rank n_anchors - 1) exact: J lies in the range of
  // C there, because both the differences and their noise are differences of per-anchor terms.
  const MatX C = tdoa_covariance(problem);
  Eigen::SelfAdjointEigenSolver<MatX> es(C);
  if (es.info() != Eigen::Success) return finish(SolveStatus::kInvalidInput);
  const double lmax = es.eigenvalues().cwiseAbs().maxCoeff();
  if (!(lmax > 0)) return finish(SolveStatus::kInvalidInput);
  if (es.eigenvalues().minCoeff() < -1e-9 * lmax) return finish(SolveStatus::kInvalidInput);
  MatX WJ(m, n);
  int r = 0;
  for (int i = 0; i < m; ++i) {
    const double l = es.eigenvalues()(i);
    if (l > 1e-12 * lmax) WJ.row(r++) = es.eigenvectors().col(i).transpose() * J / std::sqrt(l);
  }
  MatX Q;
  const SolveStatus st = invert_normal(WJ.topRows(r).transpose() * WJ.topRows(r), opts, Q);
  if (st == SolveStatus::kOk) out = embed(Q, n);
  return finish(st);
}

std::vector<MapCell> dop_map(const std::vector<Vec3>& anchors, const std::vector<double>& sigma_m,
                             double xmin, double xmax, double ymin, double ymax, double step,
                             double z, MapKind kind, const Options& opts) {
  std::vector<MapCell> cells;
  if (!(step > 0) || !std::isfinite(xmin) || !std::isfinite(xmax) || !std::isfinite(ymin) ||
      !std::isfinite(ymax) || !std::isfinite(z) || xmax < xmin || ymax < ymin)
    return cells;
  // Inclusive of the far edge when (max - min) / step is an integer up to rounding.
  constexpr double kLandTolerance = 1e-9;
  const long nx = static_cast<long>(std::floor((xmax - xmin) / step + kLandTolerance)) + 1;
  const long ny = static_cast<long>(std::floor((ymax - ymin) / step + kLandTolerance)) + 1;
  cells.reserve(static_cast<size_t>(nx * ny));

  TdoaProblem tp;  // all anchors against anchor 0 (the bound does not depend on the reference)
  if (kind == MapKind::kTdoa) {
    tp.anchors = anchors;
    tp.anchor_sigma_m = sigma_m;
    for (int i = 1; i < static_cast<int>(anchors.size()); ++i) tp.pairs.push_back({0, i, 0.0});
  }
  for (long iy = 0; iy < ny; ++iy) {
    for (long ix = 0; ix < nx; ++ix) {
      MapCell c;
      c.x = xmin + static_cast<double>(ix) * step;
      c.y = ymin + static_cast<double>(iy) * step;
      const Vec3 p(c.x, c.y, z);
      SolveStatus st = SolveStatus::kInvalidInput;
      Mat3 crlb;
      if (kind == MapKind::kRange) {
        c.dop = range_dop(anchors, p, opts);
        crlb = range_crlb(anchors, sigma_m, p, opts, &st);
      } else {
        c.dop = tdoa_dop(anchors, p, opts);
        crlb = tdoa_crlb(tp, p, opts, &st);
      }
      c.crlb_rms_m = st == SolveStatus::kOk ? std::sqrt(std::max(0.0, crlb.trace())) : 0.0;
      cells.push_back(c);
    }
  }
  return cells;
}

MapSummary summarize_map(const std::vector<MapCell>& map) {
  MapSummary m;
  m.cells = map.size();
  for (const MapCell& c : map) {
    if (c.dop.status != SolveStatus::kOk) continue;
    m.pdop_min = m.usable == 0 ? c.dop.pdop : std::min(m.pdop_min, c.dop.pdop);
    m.pdop_max = m.usable == 0 ? c.dop.pdop : std::max(m.pdop_max, c.dop.pdop);
    ++m.usable;
  }
  return m;
}

}  // namespace uwb::solve
