// uwb::sync's DTDoA engine over rx records given as columns: every tag of the stream through its
// own DtdoaTag (DtdoaEngine), the position (and tdoa) records out as columns. Only the public
// API of sync/dtdoa.hpp: the engine, its options, push and flush.
#include <optional>
#include <string>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/sync/dtdoa.hpp"

namespace uwbpy {
namespace {

py::tuple dtdoa(const py::object& site_obj, const py::dict& records, std::optional<std::string> master,
                bool emit_tdoa, bool track, int dim, std::optional<double> known_height_m) {
  uwb::Site storage;
  const uwb::Site& site = site_arg(site_obj, storage);
  uwb::sync::DtdoaOptions o;
  if (master) o.master = *master;
  o.emit_tdoa = emit_tdoa;
  o.track.enabled = track;
  o.solver.dim = dim;
  o.solver.known_height_m = known_height_m;
  uwb::sync::validate(o, site);  // std::invalid_argument naming the field -> ValueError
  const std::vector<uwb::Record> in = columns_to_records(records);
  std::vector<uwb::Record> out;
  uwb::sync::DtdoaCounters c;
  {
    py::gil_scoped_release release;
    uwb::sync::DtdoaEngine engine(site, o);
    for (const uwb::Record& r : in) engine.push(r, out);
    engine.flush(out);
    c = engine.totals();
  }
  py::dict counters;
  counters["frames"] = c.frames;
  counters["cycles"] = c.cycles;
  counters["differences"] = c.differences;
  counters["fixes"] = c.fixes;
  counters["rejected_fixes"] = c.rejected_fixes;
  counters["too_few"] = c.too_few;
  return py::make_tuple(records_to_columns(out), counters);
}

}  // namespace

void bind_sync(py::module_& m) {
  m.def("dtdoa", &dtdoa, doc("dtdoa"), py::arg("site"), py::arg("records"), py::arg("master") = py::none(),
        py::arg("emit_tdoa") = false, py::arg("track") = false, py::arg("dim") = 3,
        py::arg("known_height_m") = py::none());
}

}  // namespace uwbpy
