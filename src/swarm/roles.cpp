// Hover / move roles and the swap rule of thesis 3.3.3 (roles.hpp).
#include "uwb/swarm/roles.hpp"

#include <cmath>

#include "uwb/core/check.hpp"

namespace uwb::swarm {

std::string RoleOptions::validate() const {
  if (!std::isfinite(max_separation_m) || !(max_separation_m > 0))
    return "max_separation_m: must be finite and > 0";
  return {};
}

std::vector<bool> Roles::moving_flags() const {
  std::vector<bool> f(group.size());
  for (int i = 0; i < size(); ++i) f[static_cast<std::size_t>(i)] = moving(i);
  return f;
}

std::string Roles::validate() const {
  if (group.size() < 2) return "group: needs q >= 2 entries";
  int n[2] = {0, 0};
  for (int g : group) {
    if (g != 0 && g != 1) return "group: entries must be 0 or 1";
    ++n[g];
  }
  if (n[0] == 0 || n[1] == 0) return "group: both groups must be non-empty";
  if (hovering_group != 0 && hovering_group != 1) return "hovering_group: must be 0 or 1";
  if (swaps < 0) return "swaps: must be >= 0";
  return {};
}

Roles split_roles(int q, int m) {
  UWB_CHECK(m >= 1 && m < q, "split_roles: need 1 <= m < q");
  Roles r;
  r.group.assign(static_cast<std::size_t>(q), 1);
  for (int i = 0; i < m; ++i) r.group[static_cast<std::size_t>(i)] = 0;
  return r;
}

double group_separation_m(const relative::Points<2>& p, const Roles& roles) {
  UWB_CHECK(roles.validate().empty(), "group_separation_m: invalid Roles");
  UWB_CHECK(p.cols() == roles.size(), "group_separation_m: p must have q columns");
  Vec2 c[2] = {Vec2::Zero(), Vec2::Zero()};
  int n[2] = {0, 0};
  for (int i = 0; i < roles.size(); ++i) {
    const int g = roles.group[static_cast<std::size_t>(i)];
    c[g] += p.col(i);
    ++n[g];
  }
  return (c[0] / n[0] - c[1] / n[1]).norm();
}

bool update_roles(Roles& roles, const relative::Points<2>& p, const RoleOptions& opts) {
  UWB_CHECK(opts.validate().empty(), "update_roles: invalid RoleOptions");
  if (!(group_separation_m(p, roles) > opts.max_separation_m)) return false;
  roles.hovering_group = 1 - roles.hovering_group;
  ++roles.swaps;
  return true;
}

}  // namespace uwb::swarm
