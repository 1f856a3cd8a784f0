// Shared by the sync tests: a simulated DTDoA scenario's site (its anchors, the master marked)
// and all the records it emits.
#pragma once

#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwb::sync::test_sim {

inline Site site_of(const sim::Scenario& s) {
  Site site;
  for (const sim::Device& d : s.devices) {
    if (d.role == sim::Role::kTag) continue;
    Anchor a;
    a.id = d.id;
    a.p_world = d.trajectory->position(0);
    if (d.role == sim::Role::kMaster) a.role = "master";
    site.anchors.push_back(a);
  }
  return site;
}

inline std::vector<Record> simulate(const sim::Scenario& s) {
  std::vector<Record> recs;
  sim::RecordSink sink(s, [&](const Record& r) { recs.push_back(r); });
  sim::simulate(s, sink);
  return recs;
}

}  // namespace uwb::sync::test_sim
