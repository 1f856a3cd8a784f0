// Shared by the sync tests: a simulated DTDoA scenario's site (its anchors, the master marked:
// uwb::sim::site_of) and all the records it emits.
#pragma once

#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwb::sync::test_sim {

// The library's (a using-declaration, so that ADL on a sim::Scenario finds the same function).
using sim::site_of;

inline std::vector<Record> simulate(const sim::Scenario& s) {
  std::vector<Record> recs;
  sim::RecordSink sink(s, [&](const Record& r) { recs.push_back(r); });
  sim::simulate(s, sink);
  return recs;
}

}  // namespace uwb::sync::test_sim
