/// @file ground_fix.hpp
/// A ground entity positioned by DTDoA from the swarm (thesis 3.3, after [188] / section 2.5):
/// the UAVs act as the anchors and each broadcasts its own ESTIMATED position; the entity
/// measures range differences to them against one reference UAV (the DTDoA master) and solves
/// them with uwb::solve's TDoA solver (Chan closed form + weighted Gauss-Newton / LM,
/// solve/tdoa.hpp) at the broadcast positions, x and y unknown, its height known.
///
/// Noise model: each UAV's time of arrival carries independent noise of sigma `toa_sigma_m`, so
/// a difference has variance 2 toa_sigma^2 and differences sharing the reference are correlated
/// (solve::TdoaProblem's model). `dtdoa_toa_sigma_m` derives toa_sigma from the DTDoA
/// uncertainty model of sync/dtdoa_uncertainty.hpp (per-difference variance / 2, averaged over
/// the slots).
#pragma once

#include <string>
#include <vector>

#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"
#include "uwb/core/random.hpp"
#include "uwb/sync/dtdoa_uncertainty.hpp"

namespace uwb::swarm {

/// Fix settings, with defaults.
struct GroundFixOptions {
  int reference = 0;            ///< the UAV the differences are taken against (DTDoA master)
  double ground_height_m = 0;   ///< the entity's known height (z) [m]
  double toa_sigma_m = 0.1;     ///< per-UAV arrival sigma the solver weights with [m]
  int max_iterations = 20;      ///< solver iterations

  /// Empty when valid, otherwise "field: rule".
  std::string validate() const;
};

/// The entity's fix. Never NaN.
struct GroundFix {
  Vec2 p = Vec2::Zero();        ///< x, y [m]
  Mat2 cov = Mat2::Zero();      ///< solver covariance [m^2]
  int iterations = 0;
  SolveStatus status = SolveStatus::kInvalidInput;
};

/// Exact differences ddiff(k) = d(p, uav_k) - d(p, uav_reference) (entry `reference` is 0).
VecX ground_ddiff(const std::vector<Vec3>& uav_p, const Vec3& p_ground, int reference);

/// ground_ddiff plus the noise model above: e_k ~ N(0, toa_sigma^2) per UAV, ddiff(k) += e_k -
/// e_ref. Draws q normals from `rng`, in UAV order.
VecX simulate_ground_ddiff(const std::vector<Vec3>& uav_p, const Vec3& p_ground, int reference,
                           double toa_sigma_m, Rng& rng);

/// Solves the fix from the broadcast (estimated) UAV positions and the differences. Status from
/// the solver; kInvalidInput when the options fail validate() or sizes disagree, or fewer than 3
/// UAVs.
GroundFix locate_ground(const std::vector<Vec3>& broadcast_p, const VecX& ddiff_m,
                        const GroundFixOptions& opts = {});

/// toa_sigma from the DTDoA model: sqrt(mean_k var_k / 2) over slots k = 1..slots of
/// sync::dtdoa_difference_variance_m2(spec, k) [m]. Precondition: spec valid, slots >= 1.
double dtdoa_toa_sigma_m(const sync::DtdoaEstimatorSpec& spec, int slots);

}  // namespace uwb::swarm
