// The `uwbkit._uwbkit` extension: one registration per library module (bind_*.cpp), the error
// translation, and the array helpers of common.hpp. Thin: every number is computed by the C++
// library; this file converts arrays and exceptions.
#include <cstdint>
#include <sstream>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/status.hpp"
#include "uwb/io/error.hpp"
#include "uwb/io/site.hpp"

namespace uwbpy {

F64 as_f64(const py::handle& obj, const char* name) {
  if (obj.is_none()) throw py::type_error(std::string(name) + ": expected an array of numbers, got None");
  F64 a = F64::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + ": expected an array of float64 (or convertible), got " +
                         std::string(py::str(py::type::of(obj).attr("__name__"))) +
                         (py::hasattr(obj, "dtype") ? " of dtype " + std::string(py::str(obj.attr("dtype"))) : ""));
  }
  return a;
}

std::string shape_string(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

void check_shape(const F64& a, const char* name, std::initializer_list<py::ssize_t> shape) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  py::ssize_t i = 0;
  for (py::ssize_t s : shape) {
    if (ok && s >= 0 && a.shape(i) != s) ok = false;
    ++i;
  }
  if (ok) return;
  std::ostringstream want;
  want << "(";
  i = 0;
  for (py::ssize_t s : shape) {
    want << (i++ ? ", " : "");
    if (s < 0) want << "n"; else want << s;
  }
  want << (shape.size() == 1 ? ",)" : ")");
  throw py::value_error(std::string(name) + ": expected shape " + want.str() + ", got " + shape_string(a));
}

py::array_t<double> new_f64(std::vector<py::ssize_t> shape) { return py::array_t<double>(shape); }

const uwb::Site& site_arg(const py::handle& obj, uwb::Site& storage) {
  if (py::isinstance<uwb::Site>(obj)) return obj.cast<const uwb::Site&>();
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    storage = uwb::io::read_site(std::string(py::str(obj)));
    return storage;
  }
  throw py::type_error("site: expected a uwbkit.Site or a path to a site file");
}

void bind_core(py::module_& m) {
  py::tuple names(uwb::kSolveStatusCount);
  for (int s = 0; s < uwb::kSolveStatusCount; ++s) names[static_cast<std::size_t>(s)] = py::str(std::string(uwb::to_string(static_cast<uwb::SolveStatus>(s))));
  m.attr("STATUS_NAMES") = names;
  m.def("usable", [](py::array_t<std::int8_t, py::array::forcecast> status) {
        py::array_t<bool> out(status.request().shape);
        auto s = status.unchecked();
        bool* o = out.mutable_data();
        const std::int8_t* d = status.data();
        for (py::ssize_t i = 0; i < status.size(); ++i) o[i] = uwb::usable(static_cast<uwb::SolveStatus>(d[i]));
        (void)s;
        return out;
      }, doc("usable"), py::arg("status"));

  py::class_<uwb::Site>(m, "Site", doc("Site"))
      .def(py::init([](std::vector<std::string> ids, py::object positions, py::object roles) {
             const F64 p = as_f64(positions, "positions");
             check_shape(p, "positions", {static_cast<py::ssize_t>(ids.size()), 3});
             std::vector<std::string> r;
             if (!roles.is_none()) {
               r = roles.cast<std::vector<std::string>>();
               if (r.size() != ids.size()) throw py::value_error("roles: expected one per id (" + std::to_string(ids.size()) + "), got " + std::to_string(r.size()));
             }
             uwb::Site s;
             for (std::size_t i = 0; i < ids.size(); ++i) {
               uwb::Anchor a;
               a.id = ids[i];
               a.p_world = uwb::Vec3(p.at(i, 0), p.at(i, 1), p.at(i, 2));
               if (!r.empty() && !r[i].empty()) a.role = r[i];
               if (s.find(a.id) >= 0) throw py::value_error("ids: duplicate anchor id '" + a.id + "'");
               s.anchors.push_back(a);
             }
             return s;
           }), doc("Site.__init__"), py::arg("ids"), py::arg("positions"), py::arg("roles") = py::none())
      .def_property_readonly("ids", [](const uwb::Site& s) {
        std::vector<std::string> ids;
        for (const auto& a : s.anchors) ids.push_back(a.id);
        return ids;
      }, doc("Site.ids"))
      .def_property_readonly("positions", [](const uwb::Site& s) {
        auto out = new_f64({static_cast<py::ssize_t>(s.anchors.size()), 3});
        auto o = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < s.anchors.size(); ++i)
          for (int k = 0; k < 3; ++k) o(static_cast<py::ssize_t>(i), k) = s.anchors[i].p_world(k);
        return out;
      }, doc("Site.positions"))
      .def_property_readonly("roles", [](const uwb::Site& s) {
        std::vector<std::string> r;
        for (const auto& a : s.anchors) r.push_back(a.role.value_or(""));
        return r;
      }, doc("Site.roles"))
      .def("find", [](const uwb::Site& s, const std::string& id) { return s.find(id); }, doc("Site.find"), py::arg("id"))
      .def("to_json", [](const uwb::Site& s) { return uwb::io::to_json(s); }, doc("Site.to_json"))
      .def("__len__", [](const uwb::Site& s) { return s.anchors.size(); }, doc("Site.__len__"))
      .def("__repr__", [](const uwb::Site& s) { return "<uwbkit.Site with " + std::to_string(s.anchors.size()) + " anchors>"; });
  m.def("read_site", [](const std::string& path) { return uwb::io::read_site(path); }, doc("read_site"), py::arg("path"));
}

}  // namespace uwbpy

namespace py = pybind11;

PYBIND11_MODULE(_uwbkit, m) {
  m.doc() = uwbpy::doc("__module__");

  // Errors: bad external input names file, line and field (uwb::io::InputError); a broken
  // precondition (an option out of its range) is uwb::PreconditionError; std::invalid_argument
  // (options that fail validate(), a scenario's cross-field rule) is pybind11's ValueError.
  static py::exception<uwb::io::InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.attr("__doc__") = uwbpy::doc("InputError");
  static py::exception<uwb::PreconditionError> precondition_error(m, "PreconditionError", PyExc_ValueError);
  precondition_error.attr("__doc__") = uwbpy::doc("PreconditionError");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const uwb::io::InputError& e) {
      py::object err = py::handle(input_error.ptr())(e.what());
      err.attr("file") = e.file();
      err.attr("line") = e.line();
      err.attr("field") = e.field();
      err.attr("rule") = e.rule();
      err.attr("kind") = e.kind();
      PyErr_SetObject(input_error.ptr(), err.ptr());
    } catch (const uwb::PreconditionError& e) {
      precondition_error(e.what());
    }
  });

  uwbpy::bind_core(m);
  uwbpy::bind_io(m);
  uwbpy::bind_solve(m);
  uwbpy::bind_relative(m);
  uwbpy::bind_filter(m);
  uwbpy::bind_sync(m);
  uwbpy::bind_sim(m);
  uwbpy::bind_studies(m);
}
