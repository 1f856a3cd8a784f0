// uwb::relative on arrays: classical MDS (eqs. (2.3)-(2.7)), SMACOF and Procrustes alignment.
// Points are (n, dim) rows in Python, D x n columns in C++: the same C-contiguous buffer read
// as a column-major D x n matrix, so no transpose copy.
#include <string>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/relative/classical_mds.hpp"
#include "uwb/relative/procrustes.hpp"
#include "uwb/relative/smacof.hpp"

namespace uwbpy {
namespace {

namespace rel = uwb::relative;

uwb::MatX square(const py::object& obj, const char* name, py::ssize_t n) {
  const F64 a = as_f64(obj, name);
  check_shape(a, name, {n, n});
  const py::ssize_t k = a.shape(0);
  // Row-major n x n into a column-major MatX: the transpose, which for a symmetric matrix is itself.
  return Eigen::Map<const uwb::MatX>(a.data(), k, k).transpose();
}

template <int D>
py::array_t<double> points_out(const rel::Points<D>& p) {
  auto out = new_f64({p.cols(), D});
  Eigen::Map<rel::Points<D>>(out.mutable_data(), D, p.cols()) = p;
  return out;
}

template <int D>
rel::Points<D> points_in(const py::object& obj, const char* name, py::ssize_t n) {
  const F64 a = as_f64(obj, name);
  check_shape(a, name, {n, D});
  return Eigen::Map<const rel::Points<D>>(a.data(), D, a.shape(0));
}

void check_dim(int dim) {
  if (dim != 2 && dim != 3) throw py::value_error("dim: expected 2 or 3, got " + std::to_string(dim));
}

template <int D>
py::tuple mds_d(const uwb::MatX& r, const py::object& w) {
  rel::Embedding<D> e;
  {
    py::gil_scoped_release release;
    e = w.is_none() ? rel::classical_mds_ranges<D>(r) : rel::classical_mds_incomplete<D>(r, square(w, "weights", r.rows()));
  }
  return py::make_tuple(points_out<D>(e.points), e.stress, static_cast<int>(e.status));
}

py::tuple classical_mds(const py::object& ranges, int dim, const py::object& weights) {
  check_dim(dim);
  const uwb::MatX r = square(ranges, "ranges", -1);
  return dim == 2 ? mds_d<2>(r, weights) : mds_d<3>(r, weights);
}

template <int D>
py::tuple smacof_d(const uwb::MatX& r, const uwb::MatX& w, const rel::SmacofOptions& o, const py::object& init) {
  rel::Points<D> p0;
  if (!init.is_none()) p0 = points_in<D>(init, "init", r.rows());
  rel::Embedding<D> e;
  {
    py::gil_scoped_release release;
    e = rel::smacof<D>(r, w, o, init.is_none() ? nullptr : &p0);
  }
  return py::make_tuple(points_out<D>(e.points), e.stress, e.iterations, static_cast<int>(e.status));
}

py::tuple smacof(const py::object& ranges, int dim, const py::object& weights, const py::object& init,
                 int max_iterations, int restarts, std::uint64_t seed, bool check_rigidity) {
  check_dim(dim);
  const uwb::MatX r = square(ranges, "ranges", -1);
  const uwb::MatX w = weights.is_none() ? uwb::MatX() : square(weights, "weights", r.rows());
  rel::SmacofOptions o;
  o.max_iterations = max_iterations;
  o.restarts = restarts;
  o.seed = seed;
  o.check_rigidity = check_rigidity;
  if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
  return dim == 2 ? smacof_d<2>(r, w, o, init) : smacof_d<3>(r, w, o, init);
}

template <int D>
py::tuple procrustes_d(const py::object& src, const py::object& dst, const py::object& weights, bool allow_reflection) {
  const F64 s = as_f64(src, "src");
  check_shape(s, "src", {-1, D});
  const auto ps = points_in<D>(src, "src", s.shape(0));
  const auto pd = points_in<D>(dst, "dst", s.shape(0));
  uwb::VecX w;
  if (!weights.is_none()) {
    const F64 a = as_f64(weights, "weights");
    check_shape(a, "weights", {s.shape(0)});
    w = Eigen::Map<const uwb::VecX>(a.data(), a.shape(0));
  }
  rel::ProcrustesOptions o;
  o.allow_reflection = allow_reflection;
  const rel::Alignment<D> al = rel::align_procrustes<D>(ps, pd, w, o);
  auto R = new_f64({D, D});
  Eigen::Map<Eigen::Matrix<double, D, D, Eigen::RowMajor>>(R.mutable_data()) = al.dst_T_src.R;
  auto t = new_f64({D});
  Eigen::Map<rel::VecD<D>>(t.mutable_data()) = al.dst_T_src.t;
  return py::make_tuple(R, t, al.rms_m, static_cast<int>(al.status));
}

py::tuple procrustes(const py::object& src, const py::object& dst, const py::object& weights, bool allow_reflection) {
  const F64 s = as_f64(src, "src");
  if (s.ndim() != 2 || (s.shape(1) != 2 && s.shape(1) != 3))
    throw py::value_error("src: expected shape (n, 2) or (n, 3), got " + shape_string(s));
  return s.shape(1) == 2 ? procrustes_d<2>(src, dst, weights, allow_reflection)
                         : procrustes_d<3>(src, dst, weights, allow_reflection);
}

}  // namespace

void bind_relative(py::module_& m) {
  m.def("classical_mds", &classical_mds, doc("classical_mds"), py::arg("ranges"), py::arg("dim") = 2, py::arg("weights") = py::none());
  rel::SmacofOptions d;
  m.def("smacof", &smacof, doc("smacof"), py::arg("ranges"), py::arg("dim") = 2, py::arg("weights") = py::none(),
        py::arg("init") = py::none(), py::arg("max_iterations") = d.max_iterations, py::arg("restarts") = d.restarts,
        py::arg("seed") = d.seed, py::arg("check_rigidity") = d.check_rigidity);
  m.def("procrustes", &procrustes, doc("procrustes"), py::arg("src"), py::arg("dst"), py::arg("weights") = py::none(),
        py::arg("allow_reflection") = false);
}

}  // namespace uwbpy
