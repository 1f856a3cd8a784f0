/// @file roles.hpp
/// Hover / move roles of the swarm, thesis 3.3.1 and 3.3.3: the q UAVs are split in two groups;
/// one group (m UAVs) hovers and gives the references, the other (n = q - m) moves to cover the
/// ground entities, and "upon reaching a maximum distance between the two groups ... the roles
/// are swapped, with the formerly moving group switching to a hovering condition, while the
/// others moving towards them".
///
/// Our reading (the thesis gives neither the distance measure nor the bound): the distance
/// between the groups is the distance between their centroids (planar, in the frame of the
/// positions given, which on board are the estimates), and the swap happens at the first epoch
/// where it is strictly greater than `RoleOptions::max_separation_m`.
#pragma once

#include <string>
#include <vector>

#include "uwb/relative/embedding.hpp"

namespace uwb::swarm {

/// Role rule, with defaults.
struct RoleOptions {
  double max_separation_m = 20.0;  ///< swap when the group centroids are farther apart [m]

  /// Empty when valid, otherwise "field: rule".
  std::string validate() const;
};

/// Which group each UAV belongs to and which group hovers. Invariant: both groups non-empty.
struct Roles {
  std::vector<int> group;  ///< q entries, 0 or 1
  int hovering_group = 0;  ///< the group that hovers now
  int swaps = 0;           ///< role swaps so far

  int size() const { return static_cast<int>(group.size()); }
  bool moving(int i) const { return group[static_cast<std::size_t>(i)] != hovering_group; }
  /// q flags, true = moving (relative::SwarmProblem::moving).
  std::vector<bool> moving_flags() const;
  /// Empty when valid (q >= 2, entries 0/1, both groups non-empty, hovering_group 0/1).
  std::string validate() const;
};

/// The thesis's split of q UAVs: the first m hover (group 0), the other q - m move (group 1).
/// Precondition: 1 <= m < q.
Roles split_roles(int q, int m);

/// Planar distance between the centroids of the two groups in `p` (2 x q) [m].
/// Precondition: roles valid, p has q columns.
double group_separation_m(const relative::Points<2>& p, const Roles& roles);

/// Applies the swap rule to `roles` with the positions `p`: true (and roles swapped) when the
/// separation exceeds opts.max_separation_m. Precondition: opts and roles valid.
bool update_roles(Roles& roles, const relative::Points<2>& p, const RoleOptions& opts);

}  // namespace uwb::swarm
