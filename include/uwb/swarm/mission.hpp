/// @file mission.hpp
/// A seeded measurement-model simulation of the swarm over epochs l = 0, 1, ... (thesis 3.3.2,
/// Fig. 3.22): the true UAVs move (the moving group along straight lines at a constant
/// velocity, the hovering group still), every delta_t the UAVs range each other (3-D ranges
/// with i.i.d. N(mu_rho, sigma_rho^2) errors, (3.25), one draw per link, r_ij = r_ji), project
/// them with the known heights, and estimate their positions: X_0 by MDS + gauge removal
/// (infrastructure.hpp), then the distributed majorization from the previous estimates; after
/// each update the role rule (roles.hpp) runs on the ESTIMATES, as it would on board.
///
/// Modelled, not simulated: radio timing, clocks, packet loss, the exchange of estimates (taken
/// as instantaneous and lossless, as the thesis assumes), and UAV dynamics (the true positions
/// follow the commanded straight lines exactly).
///
/// The prior of a moving UAV (our choice where the thesis only says "the prior estimates at
/// time X_{l-1}"): by default its previous estimate plus the commanded displacement
/// velocity * delta_t (dead reckoning of the known set-point; gamma_i = 4 is "the mean squared
/// error between the node's mean position and its expected movement", thesis 3.3.3);
/// `prior_with_motion = false` uses the previous estimate as printed.
///
/// Default geometry (ours; the thesis does not give it): q = 6, group 0 (UAVs 0-2, hovering
/// first) at (0, -10), (-5, 0), (0, 10) m and 10 m height; group 1 (UAVs 3-5, moving first) at
/// (10, -5), (15, 5), (10, 15) m and 12 m height (the heights differ so that a group can pass
/// the other); velocity 1 m/s along +x, delta_t = 1 s, roles swapped beyond 20 m between the
/// group centroids: a leapfrog along x, swaps at l = 7, 47, 87, ... Each group is a triangle,
/// not a line: a collinear hovering group leaves the moving UAVs' positions ambiguous by the
/// reflection about that line, and with biased ranges the estimate of a group passing the line
/// was seen to lock onto the mirror side (an earlier collinear layout drifted by tens of m).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uwb/core/random.hpp"
#include "uwb/swarm/infrastructure.hpp"
#include "uwb/swarm/roles.hpp"

namespace uwb::swarm {

/// The default start positions above (2 x 6) [m].
relative::Points<2> default_start_p();
/// The default heights above (6) [m].
VecX default_height_m();

/// Mission settings, with the defaults above.
struct MissionOptions {
  relative::Points<2> start_p = default_start_p();  ///< 2 x q true start [m]
  VecX height_m = default_height_m();               ///< q known heights [m]
  int hovering = 3;                 ///< m: UAVs 0..m-1 form group 0, hovering first
  Vec2 velocity_mps = Vec2(1, 0);   ///< the moving group's velocity [m/s]
  double dt_s = 1.0;                ///< delta_t between range exchanges [s]
  RoleOptions roles;                ///< swap bound
  InfrastructureOptions estimator;  ///< w, gamma, Delta
  double range_bias_m = 0.0;        ///< mu_rho of the true ranging error [m]
  double range_sigma_m = 0.1;       ///< sigma_rho of the true ranging error [m] (>= 0)
  bool prior_with_motion = true;    ///< moving UAVs' prior: + velocity * dt_s (see above)
  /// X_0 from the WAY start of [187] (relative::Way) instead of MDS + the gauge taken from the
  /// truth (the thesis's "estimates without ambiguity when the algorithm starts", default):
  /// before epoch 0, UAV 0 alone flies two legs of `way_step_m`, along +x then +y (a known left
  /// turn), into its start position while the others hover; WAY maps every UAV in UAV 0's frame
  /// (origin where it began, x along its first leg) from ranges only, and that frame is placed
  /// in the world by UAV 0's own start and commanded first leg, which it knows. The ranges of
  /// each WAY epoch are averaged over `way_rounds` exchanges.
  bool way_start = false;
  double way_step_m = 4.0;          ///< length of each WAY leg [m]; > 0
  int way_rounds = 10;              ///< exchanges averaged per WAY epoch; >= 1

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// The state after one epoch.
struct MissionEpoch {
  int epoch = 0;
  double t_s = 0;
  relative::Points<2> truth;     ///< 2 x q true positions [m]
  relative::Points<2> estimate;  ///< 2 x q estimates (what each UAV broadcasts) [m]
  Roles roles;                   ///< the roles this epoch's update ran with
  bool swapped = false;          ///< the rule swapped the roles after this epoch
  int rounds = 0;                ///< majorization exchange rounds (0 at l = 0)
  int way_epochs = 0;            ///< epoch 0 with way_start: WAY epochs flown before it
  SolveStatus status = SolveStatus::kInvalidInput;  ///< MDS (l = 0) or majorization status
};

/// The mission. Not thread-safe; one instance per run.
class Mission {
 public:
  /// Runs epoch 0. Precondition (UWB_CHECK): opts.validate() is empty.
  Mission(const MissionOptions& opts, std::uint64_t seed);

  /// Runs the next epoch and returns it.
  const MissionEpoch& step();
  const MissionEpoch& current() const { return cur_; }
  const MissionOptions& options() const { return opts_; }

  /// True / broadcast (estimated) 3-D positions of the UAVs, heights known.
  std::vector<Vec3> truth_3d() const;
  std::vector<Vec3> broadcast_3d() const;

  /// The run's generator (the ground entity's noise draws from it too, after the epoch's).
  Rng& rng() { return rng_; }

 private:
  MatX measure_planar();
  void way_start();

  MissionOptions opts_;
  Rng rng_;
  Roles roles_;
  MissionEpoch cur_;
};

}  // namespace uwb::swarm
