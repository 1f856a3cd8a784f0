/// @file way_montecarlo.hpp
/// The seeded Monte Carlo of thesis Table 2.2 (WAY, section 2.2.3): relative::way_montecarlo.hpp
/// holds the trial and the statistics; this adds the random streams (the simulator's
/// generator, rng.hpp), so that a seed gives the same table from the CLI, C++ or Python.
///
/// Streams: trial t's layout draws from Rng(mix_seed(mix_seed(seed, stream_id("layout")), t)),
/// the same for every sigma_rho (the columns differ only by the noise); its noise at sigma
/// index k from Rng(mix_seed(mix_seed(seed, k + 1), t)). So any split of the trials over
/// threads gives the same table.
#pragma once

#include <cstdint>
#include <vector>

#include "uwb/relative/way_montecarlo.hpp"

namespace uwb::sim {

/// Trials [first, first + count) at sigma index `sigma_index` of opts.sigma_rho_m.
/// Preconditions: opts valid, 0 <= sigma_index < opts.sigma_rho_m.size(), first, count >= 0.
std::vector<relative::WayTrial> run_way_trials(const relative::WayMonteCarloOptions& opts,
                                               std::uint64_t seed, int sigma_index,
                                               std::int64_t first, std::int64_t count);

/// The whole table: one row per sigma_rho, `trials` configurations each, on this thread.
/// Precondition: opts valid, trials >= 0.
std::vector<relative::WayTableRow> way_table22(const relative::WayMonteCarloOptions& opts,
                                               std::uint64_t seed, std::int64_t trials);

}  // namespace uwb::sim
