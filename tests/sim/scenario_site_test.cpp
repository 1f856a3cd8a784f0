// Scenario -> Site (uwb::sim::site_of) and the DTDoA cycle length (uwb::sim::dtdoa_cycle_s):
// which devices become anchors, in what order and where, which is marked master (the
// simulator's rule) or mounted, and the cycle from cycle_s, the protocol order or the anchors.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "uwb/sim/scenario.hpp"

namespace uwb::sim {
namespace {

Device site_device(const char* id, Role role, const Vec3& p, const char* body = "") {
  Device d;
  d.id = id;
  d.role = role;
  d.trajectory = make_static(p);
  d.body = body;
  return d;
}

Scenario site_scenario() {
  Scenario s;
  s.devices.push_back(site_device("T0", Role::kTag, Vec3(5, 5, 1)));
  s.devices.push_back(site_device("M", Role::kMaster, Vec3(0, 0, 3)));
  s.devices.push_back(site_device("A1", Role::kAnchor, Vec3(10, 0, 2)));
  s.devices.push_back(site_device("A2", Role::kAnchor, Vec3(10, 8, 2.5)));
  s.devices.push_back(site_device("T1", Role::kTag, Vec3(2, 3, 1)));
  return s;
}

TEST(SiteOf, InfrastructureInScenarioOrderAtTimeZero) {
  const Site site = site_of(site_scenario());
  ASSERT_EQ(site.anchors.size(), 3u);
  EXPECT_EQ(site.anchors[0].id, "M");
  EXPECT_EQ(site.anchors[1].id, "A1");
  EXPECT_EQ(site.anchors[2].id, "A2");
  EXPECT_EQ(site.anchors[2].p_world, Vec3(10, 8, 2.5));
  EXPECT_EQ(site.anchors[0].role, std::optional<std::string>("master"));
  EXPECT_FALSE(site.anchors[1].role);
  // What the simulated channel does is not what a positioning user knows.
  EXPECT_FALSE(site.anchors[1].bias_m);
  EXPECT_FALSE(site.anchors[1].sigma_m);
  EXPECT_FALSE(site.anchors[1].antenna_delay_s);
}

TEST(SiteOf, ProtocolMasterWinsOverTheRole) {
  Scenario s = site_scenario();
  DtdoaProtocol p;
  p.master = "A1";
  s.protocol = p;
  const Site site = site_of(s);
  EXPECT_FALSE(site.anchors[0].role);
  EXPECT_EQ(site.anchors[1].role, std::optional<std::string>("master"));
  // Another protocol: the role decides.
  s.protocol = TwrProtocol{};
  EXPECT_EQ(site_of(s).anchors[0].role, std::optional<std::string>("master"));
}

TEST(SiteOf, MountedAnchorsMarkedOrRejected) {
  Scenario s = site_scenario();
  s.devices.push_back(site_device("U1", Role::kAnchor, Vec3(1, 1, 1), "uav"));
  const Site site = site_of(s);
  ASSERT_EQ(site.anchors.size(), 4u);
  EXPECT_EQ(site.anchors[3].role, std::optional<std::string>("mounted"));
  try {
    site_of(s, MountedAnchors::kReject);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("U1"), std::string::npos) << m;
    EXPECT_NE(m.find("uav"), std::string::npos) << m;
  }
}

TEST(DtdoaCycle, FromCycleOrderOrAnchors) {
  DtdoaProtocol p;
  p.slot_s = 3e-3;
  EXPECT_DOUBLE_EQ(dtdoa_cycle_s(p, 5), 18e-3);   // thesis 2.5.3: (5 + 1) x 3 ms
  p.cycle_s = 25e-3;
  EXPECT_DOUBLE_EQ(dtdoa_cycle_s(p, 5), 25e-3);

  Scenario s = site_scenario();
  p.cycle_s = 0;
  s.protocol = p;   // empty order: the two role-anchor devices
  EXPECT_DOUBLE_EQ(dtdoa_cycle_s(s), 3 * 3e-3);
  p.order = {"A2"};
  s.protocol = p;   // the order decides
  EXPECT_DOUBLE_EQ(dtdoa_cycle_s(s), 2 * 3e-3);
  s.protocol = UtdoaProtocol{};
  EXPECT_THROW(dtdoa_cycle_s(s), std::invalid_argument);
}

}  // namespace
}  // namespace uwb::sim
