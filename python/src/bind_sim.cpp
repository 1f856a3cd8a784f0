// uwb::sim: a scenario file through the radio simulator, every record it writes (truth included)
// back as columns, with the site its fixed anchors form.
#include <optional>
#include <string>
#include <variant>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/scenario.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwbpy {
namespace {

py::tuple simulate(const std::string& scenario_path, std::optional<std::uint64_t> seed,
                   std::optional<double> duration_s) {
  uwb::sim::Scenario s = uwb::io::read_scenario(scenario_path, seed);
  if (duration_s) {
    if (!(*duration_s > 0)) throw py::value_error("duration_s: must be > 0");
    s.duration_s = *duration_s;
  }
  std::vector<uwb::Record> out;
  uwb::sim::SimStats st;
  {
    py::gil_scoped_release release;
    uwb::sim::RecordSink sink(s, [&](const uwb::Record& r) { out.push_back(r); });
    try {
      st = uwb::sim::simulate(s, sink, uwb::sim::RunOptions{.seed = seed});
    } catch (const std::invalid_argument& e) {
      throw uwb::io::InputError(scenario_path, 0, "", e.what()).with_kind("inconsistent");
    }
  }
  py::dict stats;
  stats["frames"] = st.frames;
  stats["receptions"] = st.receptions;
  stats["lost_channel"] = st.lost_channel;
  stats["lost_range"] = st.lost_range;
  stats["lost_collision"] = st.lost_collision;
  stats["lost_half_duplex"] = st.lost_half_duplex;
  stats["twr_exchanges"] = st.twr_exchanges;
  stats["twr_failed"] = st.twr_failed;
  stats["records"] = st.records;
  return py::make_tuple(records_to_columns(out), uwb::sim::site_of(s), stats);
}

}  // namespace

void bind_sim(py::module_& m) {
  m.def("simulate", &simulate, doc("simulate"), py::arg("scenario"), py::arg("seed") = py::none(), py::arg("duration_s") = py::none());
}

}  // namespace uwbpy
