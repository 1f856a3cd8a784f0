/// @file particle_filter.hpp
/// Sequential importance resampling particle filter of fixed state size N (thesis 2.4.1: the
/// bistatic radar tracker's particles move by the random walk (2.27) and are weighted by the
/// measurement's likelihood (2.28)).
///
/// Step by step:
///  - predict(q): every particle x_i <- q.sample(x_i, rng) (a proposal such as
///    GaussianProposal<model::RandomWalk<N>> or GaussianProposal<model::ConstantVelocity<D>>);
///    the weights are unchanged (bootstrap filter: the proposal is the process model).
///  - update(loglik): log w_i <- log w_i + loglik(x_i), normalised by log-sum-exp, so weights
///    are kept as logarithms and nothing underflows while one particle still explains the
///    measurement. A non-finite log-likelihood (NaN, +inf) counts as -inf (the particle gets
///    weight zero) and is counted in the result.
///  - collapse guard: when max_i (log w_i + loglik(x_i)) < min_log_likelihood (default the log
///    of the smallest double: in linear arithmetic every weight would have underflowed to zero)
///    or every particle got -inf, the measurement is incompatible with the whole cloud. The
///    update is not applied; instead the weights are flattened (kCollapseFlattened: particles
///    kept, weights equal) or the particles redrawn from the prior given to initialize()
///    (kCollapseReinitialised), as Options::on_collapse says.
///  - resampling: when ESS = 1 / sum w_i^2 falls below resample_threshold * n, systematic
///    resampling (resampling.hpp) and equal weights (kResampled).
/// Randomness: the filter owns an Rng built from the seed given to its constructor (there is no
/// default seed), so a run is reproducible from its seed. predict() and update() allocate
/// nothing: the particle storage and the resampling scratch are sized once.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/filter/gaussian_proposal.hpp"
#include "uwb/filter/random.hpp"
#include "uwb/filter/resampling.hpp"

namespace uwb::filter {

/// log of the smallest positive (denormal) double, log(2^-1074) = -1074 ln 2: below it exp()
/// is zero.
inline constexpr double kLogSmallestDouble = -744.44007192138126;

enum class CollapseAction {
  kFlatten,       ///< keep the particles, make the weights equal, ignore the measurement
  kReinitialise,  ///< redraw every particle from the prior of initialize()
};

struct ParticleOptions {
  int particles = 1000;                           ///< n; >= 1
  double resample_threshold = 0.5;                ///< resample when ESS < this * n; in (0, 1]
  double min_log_likelihood = kLogSmallestDouble; ///< collapse guard (file comment); not NaN
                                                  ///< or +inf. -inf: collapse only when every
                                                  ///< particle has zero likelihood. Lower it for
                                                  ///< likelihoods with large normalising terms
                                                  ///< (a many-sample CIR), where a finite but
                                                  ///< very negative log-likelihood is normal
  CollapseAction on_collapse = CollapseAction::kFlatten;

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

enum class ParticleStatus {
  kUpdated,                ///< weights updated, ESS above the threshold
  kResampled,              ///< weights updated, then resampled (ESS was below the threshold)
  kCollapseFlattened,      ///< collapse guard: measurement ignored, weights made equal
  kCollapseReinitialised,  ///< collapse guard: measurement ignored, particles redrawn
};

constexpr std::string_view to_string(ParticleStatus s) noexcept {
  switch (s) {
    case ParticleStatus::kUpdated: return "updated";
    case ParticleStatus::kResampled: return "resampled";
    case ParticleStatus::kCollapseFlattened: return "collapse-flattened";
    case ParticleStatus::kCollapseReinitialised: return "collapse-reinitialised";
  }
  return "unknown";
}

struct ParticleUpdate {
  ParticleStatus status = ParticleStatus::kUpdated;
  double ess = 0;                 ///< effective sample size after the weight update (before
                                  ///< resampling); n after a collapse
  double max_log_weight = 0;      ///< max_i (log w_i + loglik_i) before normalisation
  double log_evidence = 0;        ///< log sum_i w_i L_i: this measurement's log-likelihood
                                  ///< under the filter (0 after a collapse)
  int invalid_likelihoods = 0;    ///< particles whose log-likelihood was NaN or +inf
};

template <int N>
class ParticleFilter {
 public:
  static constexpr int kDim = N;
  using State = Eigen::Matrix<double, N, 1>;
  using Covariance = Eigen::Matrix<double, N, N>;
  using Particles = Eigen::Matrix<double, N, Eigen::Dynamic>;

  /// Precondition (UWB_CHECK): opts.validate() is empty. The particles start at zero until
  /// initialize().
  ParticleFilter(const ParticleOptions& opts, std::uint64_t seed) : opts_(checked(opts)), rng_(seed) {
    const int n = opts_.particles;
    x_ = Particles::Zero(N, n);
    scratch_ = Particles::Zero(N, n);
    w_.assign(static_cast<std::size_t>(n), 1.0 / n);
    logw_.assign(static_cast<std::size_t>(n), -std::log(static_cast<double>(n)));
    ll_.assign(static_cast<std::size_t>(n), 0.0);
    idx_.assign(static_cast<std::size_t>(n), 0);
  }

  /// Draws n particles from N(mean, cov) with equal weights, and keeps that prior for
  /// CollapseAction::kReinitialise. Precondition (UWB_CHECK): mean, cov finite.
  void initialize(const State& mean, const Covariance& cov) {
    UWB_CHECK(mean.allFinite() && cov.allFinite(), "ParticleFilter::initialize: mean and cov must be finite");
    prior_mean_ = mean;
    prior_sqrt_ = psd_sqrt<N>(cov);
    draw_prior();
  }

  /// Starts from the given particles (one per column, n of them) with equal weights; the prior
  /// for kReinitialise becomes their sample mean and covariance.
  void initialize(const Particles& particles) {
    UWB_CHECK(particles.cols() == x_.cols(), "ParticleFilter::initialize: need opts.particles columns");
    UWB_CHECK(particles.allFinite(), "ParticleFilter::initialize: particles must be finite");
    x_ = particles;
    flatten();
    prior_mean_ = mean();
    prior_sqrt_ = psd_sqrt<N>(covariance());
  }

  /// Moves every particle through the proposal: x_i <- q.sample(x_i, rng()).
  template <class Proposal>
  void predict(const Proposal& q) {
    for (Eigen::Index i = 0; i < x_.cols(); ++i) {
      const State xi = x_.col(i);
      x_.col(i) = q.sample(xi, rng_);
    }
  }

  /// Weights every particle by exp(log_likelihood(x_i)) (file comment: collapse guard,
  /// resampling). `log_likelihood` is any callable State -> double.
  template <class LogLikelihood>
  ParticleUpdate update(LogLikelihood&& log_likelihood) {
    ParticleUpdate out;
    const std::size_t n = w_.size();
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      const State xi = x_.col(static_cast<Eigen::Index>(i));
      double l = log_likelihood(xi);
      if (std::isnan(l) || l == std::numeric_limits<double>::infinity()) {
        ++out.invalid_likelihoods;
        l = -std::numeric_limits<double>::infinity();
      }
      ll_[i] = logw_[i] + l;
      if (ll_[i] > best) best = ll_[i];
    }
    out.max_log_weight = std::isfinite(best) ? best : std::numeric_limits<double>::lowest();
    if (!std::isfinite(best) || best < opts_.min_log_likelihood) {
      if (opts_.on_collapse == CollapseAction::kReinitialise) {
        draw_prior();
        out.status = ParticleStatus::kCollapseReinitialised;
      } else {
        flatten();
        out.status = ParticleStatus::kCollapseFlattened;
      }
      out.ess = static_cast<double>(n);
      return out;
    }
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += (w_[i] = std::exp(ll_[i] - best));
    const double log_sum = std::log(sum);
    out.log_evidence = best + log_sum;
    for (std::size_t i = 0; i < n; ++i) {
      w_[i] /= sum;
      logw_[i] = ll_[i] - best - log_sum;
    }
    out.ess = effective_sample_size(w_);
    if (out.ess < opts_.resample_threshold * static_cast<double>(n)) {
      resample();
      out.status = ParticleStatus::kResampled;
    }
    return out;
  }

  /// Systematic resampling now, whatever the ESS; weights become equal.
  void resample() {
    systematic_resample(w_, rng_.uniform(), idx_);
    for (std::size_t i = 0; i < idx_.size(); ++i)
      scratch_.col(static_cast<Eigen::Index>(i)) = x_.col(idx_[i]);
    x_.swap(scratch_);
    flatten();
  }

  /// Weighted mean sum_i w_i x_i.
  State mean() const {
    State m = State::Zero();
    for (Eigen::Index i = 0; i < x_.cols(); ++i) m += w_[static_cast<std::size_t>(i)] * x_.col(i);
    return m;
  }

  /// Weighted covariance sum_i w_i (x_i - m)(x_i - m)^T.
  Covariance covariance() const {
    const State m = mean();
    Covariance c = Covariance::Zero();
    for (Eigen::Index i = 0; i < x_.cols(); ++i) {
      const State d = x_.col(i) - m;
      c.noalias() += w_[static_cast<std::size_t>(i)] * d * d.transpose();
    }
    return c;
  }

  double ess() const { return effective_sample_size(w_); }
  int size() const noexcept { return static_cast<int>(w_.size()); }
  const Particles& particles() const noexcept { return x_; }
  std::span<const double> weights() const noexcept { return w_; }
  std::span<const double> log_weights() const noexcept { return logw_; }
  const ParticleOptions& options() const noexcept { return opts_; }
  Rng& rng() noexcept { return rng_; }

 private:
  static const ParticleOptions& checked(const ParticleOptions& opts) {
    const std::string err = opts.validate();
    UWB_CHECK(err.empty(), err.c_str());
    return opts;
  }

  void flatten() {
    const double n = static_cast<double>(w_.size());
    for (std::size_t i = 0; i < w_.size(); ++i) {
      w_[i] = 1.0 / n;
      logw_[i] = -std::log(n);
    }
  }

  void draw_prior() {
    for (Eigen::Index i = 0; i < x_.cols(); ++i)
      x_.col(i) = prior_mean_ + prior_sqrt_ * rng_.template normal_vector<N>();
    flatten();
  }

  ParticleOptions opts_;
  Rng rng_;
  Particles x_, scratch_;
  std::vector<double> w_, logw_, ll_;
  std::vector<int> idx_;
  State prior_mean_ = State::Zero();
  Covariance prior_sqrt_ = Covariance::Identity();
};

}  // namespace uwb::filter
