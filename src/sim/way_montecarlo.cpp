// The seeded Monte Carlo of Table 2.2 (sim/way_montecarlo.hpp).
#include "uwb/sim/way_montecarlo.hpp"

#include "uwb/core/check.hpp"
#include "uwb/sim/rng.hpp"

namespace uwb::sim {

std::vector<relative::WayTrial> run_way_trials(const relative::WayMonteCarloOptions& opts,
                                               std::uint64_t seed, int sigma_index,
                                               std::int64_t first, std::int64_t count) {
  UWB_CHECK(opts.validate().empty(), "run_way_trials: invalid WayMonteCarloOptions");
  UWB_CHECK(sigma_index >= 0 && static_cast<std::size_t>(sigma_index) < opts.sigma_rho_m.size(),
            "run_way_trials: sigma_index out of range");
  UWB_CHECK(first >= 0 && count >= 0, "run_way_trials: first and count must be >= 0");
  const double sigma_m = opts.sigma_rho_m[static_cast<std::size_t>(sigma_index)];
  std::vector<relative::WayTrial> out;
  out.reserve(static_cast<std::size_t>(count));
  for (std::int64_t t = first; t < first + count; ++t) {
    Rng layout_rng(mix_seed(mix_seed(seed, stream_id("layout")), static_cast<std::uint64_t>(t)));
    const relative::WayLayout l =
        relative::draw_way_layout(opts, [&] { return layout_rng.uniform(); });
    Rng noise_rng(mix_seed(mix_seed(seed, static_cast<std::uint64_t>(sigma_index) + 1),
                           static_cast<std::uint64_t>(t)));
    out.push_back(relative::run_way_trial(l, sigma_m, [&] { return noise_rng.normal(); },
                                          opts.way));
  }
  return out;
}

std::vector<relative::WayTableRow> way_table22(const relative::WayMonteCarloOptions& opts,
                                               std::uint64_t seed, std::int64_t trials) {
  UWB_CHECK(trials >= 0, "way_table22: trials must be >= 0");
  std::vector<relative::WayTableRow> rows;
  for (std::size_t k = 0; k < opts.sigma_rho_m.size(); ++k)
    rows.push_back(relative::summarize_way_trials(
        opts.sigma_rho_m[k], run_way_trials(opts, seed, static_cast<int>(k), 0, trials)));
  return rows;
}

}  // namespace uwb::sim
