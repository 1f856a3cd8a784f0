// Shared helpers of the Python bindings (python/src/bind_*.cpp): numpy arrays in and out with
// errors that name the argument, and the record columns <-> uwb::Record conversion. The bindings
// hold no numeric loop beyond walking the rows of a batch (DESIGN.md, "Three faces").
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"

namespace uwbpy {

namespace py = pybind11;

/// A C-contiguous float64 view of a Python object: the object itself when it is already one
/// (no copy), else numpy's conversion.
using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `obj` as a C-contiguous float64 array; TypeError naming `name` when numpy cannot convert it.
F64 as_f64(const py::handle& obj, const char* name);

/// ValueError "name: expected shape (N, 3), got (4,)" unless `a` has `shape` (-1: any size).
void check_shape(const F64& a, const char* name, std::initializer_list<py::ssize_t> shape);

/// The shape of `a` as "(4, 3)".
std::string shape_string(const py::array& a);

/// A new float64 array of `shape`, uninitialised.
py::array_t<double> new_f64(std::vector<py::ssize_t> shape);

/// Records as columns: {type: {field: column}} (docs/python.md, "Records").
py::dict records_to_columns(const std::vector<uwb::Record>& records);

/// The inverse; records of all types merged in time order (stable: within one time, types in
/// kRecordTypes order, rows in column order). ValueError naming "type.field" on a missing,
/// unknown or malformed column.
std::vector<uwb::Record> columns_to_records(const py::dict& columns);

/// A site given as uwbkit.Site, or as a path to a site file.
const uwb::Site& site_arg(const py::handle& obj, uwb::Site& storage);

/// Registrations, one per module of the library (module.cpp calls them in order).
void bind_core(py::module_& m);
void bind_io(py::module_& m);
void bind_solve(py::module_& m);
void bind_relative(py::module_& m);
void bind_filter(py::module_& m);
void bind_sync(py::module_& m);
void bind_sim(py::module_& m);
void bind_studies(py::module_& m);

}  // namespace uwbpy
