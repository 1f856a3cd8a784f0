/// @file gaussian_proposal.hpp
/// A particle filter proposal from any process model (model_concepts.hpp): the bootstrap
/// proposal x' ~ N(f(x), Q), drawn as x' = f(x) + S w, w ~ N(0, I), S S^T = Q. With
/// model::RandomWalk it is the random-walk proposal of thesis eq. (2.27); with
/// model::ConstantVelocity the constant-velocity one.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "uwb/filter/random.hpp"

namespace uwb::filter {

/// A square root S (S S^T = M) of a symmetric positive semi-definite matrix by its eigen
/// decomposition; negative eigenvalues (rounding of a singular M) count as zero.
template <int N>
Eigen::Matrix<double, N, N> psd_sqrt(const Eigen::Matrix<double, N, N>& M) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(0.5 * (M + M.transpose()));
  const Eigen::Matrix<double, N, 1> s = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * s.asDiagonal();
}

template <class Process>
class GaussianProposal {
 public:
  static constexpr int kDim = Process::kDim;
  using State = Eigen::Matrix<double, kDim, 1>;

  explicit GaussianProposal(const Process& f) : f_(f), sqrt_q_(psd_sqrt<kDim>(f.noise())) {}

  /// One draw of x' given x.
  State sample(const State& x, Rng& rng) const {
    return f_.predict(x) + sqrt_q_ * rng.template normal_vector<kDim>();
  }
  const Process& process() const noexcept { return f_; }

 private:
  Process f_;
  Eigen::Matrix<double, kDim, kDim> sqrt_q_;
};

}  // namespace uwb::filter
