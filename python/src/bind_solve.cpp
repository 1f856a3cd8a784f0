// uwb::solve on arrays: batch multilateration and TDoA (one solve per row, the GIL released),
// DOP and CRLB at points and over a planning grid (solve/dop.hpp).
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/solve/detail/range_dispatch.hpp"
#include "uwb/solve/dop.hpp"
#include "uwb/solve/fixed_multilateration.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwbpy {
namespace {

using uwb::SolveStatus;
using uwb::Vec3;
namespace solve = uwb::solve;

enum class Method { kLinear, kWls, kGaussNewton, kLm };

Method parse_method(const std::string& s) {
  if (s == "gn") return Method::kGaussNewton;
  if (s == "lm") return Method::kLm;
  if (s == "lls") return Method::kLinear;
  if (s == "wls") return Method::kWls;
  throw py::value_error("solver: expected 'gn', 'lm', 'lls' or 'wls', got '" + s + "'");
}

solve::Options make_options(int dim, std::optional<double> known_height_m, int max_iterations) {
  solve::Options o;
  o.dim = dim;
  o.known_height_m = known_height_m;
  o.max_iterations = max_iterations;
  if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
  return o;
}

// Anchors (M, 3) shared by every row, or (N, M, 3) one set per row; returns M and the row stride.
struct AnchorView {
  const double* data = nullptr;
  py::ssize_t m = 0;
  py::ssize_t stride = 0;  // doubles between rows (0: shared)
  const double* row(py::ssize_t k) const { return data + k * stride; }
};

AnchorView anchor_view(const F64& a, py::ssize_t n) {
  if (a.ndim() == 2) {
    check_shape(a, "anchors", {-1, 3});
    return {a.data(), a.shape(0), 0};
  }
  if (a.ndim() == 3) {
    check_shape(a, "anchors", {n, -1, 3});
    return {a.data(), a.shape(1), a.shape(1) * 3};
  }
  throw py::value_error("anchors: expected shape (m, 3) or (n, m, 3), got " + shape_string(a));
}

// Sigma: a scalar, one per anchor (M,), or one per range (N, M).
struct SigmaView {
  double scalar = 0;
  const double* data = nullptr;
  py::ssize_t stride = 0;
  double at(py::ssize_t k, py::ssize_t j) const { return data ? data[k * stride + j] : scalar; }
};

SigmaView sigma_view(const F64& s, py::ssize_t n, py::ssize_t m) {
  if (s.ndim() == 0) return {s.data()[0], nullptr, 0};
  if (s.ndim() == 1) {
    check_shape(s, "sigma", {m});
    return {0, s.data(), 0};
  }
  check_shape(s, "sigma", {n, m});
  return {0, s.data(), m};
}

// The fixed-capacity path of solve_gauss_newton & co. (solve/detail/range_dispatch.hpp) without
// the Result's residual vectors: the same estimate, covariance (zero unless usable) and status;
// a problem that does not load gets the library's unloaded_result.
template <int Dim>
SolveStatus solve_fixed(solve::FixedMultilateration<Dim>& f, std::span<const solve::RangeObs> obs,
                        const solve::Options& opts, Method method, double* p_out, double* cov_out) {
  for (int i = 0; i < 9; ++i) cov_out[i] = 0;
  const SolveStatus loaded = f.load(obs, opts);
  if (loaded != SolveStatus::kOk) {
    const solve::Result r = solve::detail::unloaded_result(obs, opts, loaded);
    for (int i = 0; i < 3; ++i) p_out[i] = r.p_world(i);
    return loaded;
  }
  const solve::FixedSolution<Dim> s = method == Method::kLm       ? f.levenberg_marquardt()
                                      : method == Method::kLinear ? f.linear()
                                      : method == Method::kWls    ? f.wls()
                                                                  : f.gauss_newton();
  SolveStatus st = s.status;
  Vec3 p = f.to_world(s.p);
  const bool finite = solve::detail::all_finite(p) && solve::detail::all_finite(s.cov) && std::isfinite(s.cost);
  if (!finite) {  // never hand out NaN (range_dispatch.hpp's to_result rule)
    p = f.to_world(f.centroid());
    st = SolveStatus::kDiverged;
  }
  for (int i = 0; i < 3; ++i) p_out[i] = p(i);
  if (finite && uwb::usable(st))
    for (int r = 0; r < Dim; ++r)
      for (int c = 0; c < Dim; ++c) cov_out[3 * r + c] = s.cov(r, c);
  return st;
}

void solve_general(std::span<const solve::RangeObs> obs, const solve::Options& opts, Method method,
                   double* p_out, double* cov_out, SolveStatus& st) {
  const solve::Result r = method == Method::kLm ? solve::solve_levenberg_marquardt(obs, opts)
                          : method == Method::kLinear ? solve::solve_linear(obs, opts)
                          : method == Method::kWls ? solve::solve_wls(obs, opts)
                                                   : solve::solve_gauss_newton(obs, opts);
  for (int i = 0; i < 3; ++i) p_out[i] = r.p_world(i);
  for (int i = 0; i < 9; ++i) cov_out[i] = r.cov(i / 3, i % 3);
  st = r.status;
}

py::tuple multilaterate(const py::object& anchors_obj, const py::object& ranges_obj,
                        const py::object& sigma_obj, int dim, std::optional<double> known_height_m,
                        const std::string& solver, int max_iterations) {
  const solve::Options opts = make_options(dim, known_height_m, max_iterations);
  const Method method = parse_method(solver);
  const F64 ranges = as_f64(ranges_obj, "ranges");
  if (ranges.ndim() != 2) throw py::value_error("ranges: expected shape (n, m), got " + shape_string(ranges));
  const py::ssize_t n = ranges.shape(0);
  const F64 anchors = as_f64(anchors_obj, "anchors");
  const AnchorView av = anchor_view(anchors, n);
  if (ranges.shape(1) != av.m)
    throw py::value_error("ranges: expected shape (n, " + std::to_string(av.m) + ") for " + std::to_string(av.m) +
                          " anchors, got " + shape_string(ranges));
  const F64 sigma = as_f64(sigma_obj, "sigma");
  const SigmaView sv = sigma_view(sigma, n, av.m);

  auto p_out = new_f64({n, 3});
  auto cov_out = new_f64({n, 3, 3});
  py::array_t<std::int8_t> status(n);
  double* P = p_out.mutable_data();
  double* C = cov_out.mutable_data();
  std::int8_t* S = status.mutable_data();
  const double* R = ranges.data();
  const py::ssize_t m = av.m;
  {
    py::gil_scoped_release release;
    std::vector<solve::RangeObs> obs;
    obs.reserve(static_cast<std::size_t>(m));
    solve::FixedMultilateration<3> f3;
    solve::FixedMultilateration<2> f2;
    for (py::ssize_t k = 0; k < n; ++k) {
      obs.clear();
      const double* a = av.row(k);
      for (py::ssize_t j = 0; j < m; ++j) {
        const double r = R[k * m + j];
        if (std::isnan(r)) continue;  // missing
        obs.push_back({Vec3(a[3 * j], a[3 * j + 1], a[3 * j + 2]), r, sv.at(k, j)});
      }
      SolveStatus st;
      if (obs.size() <= static_cast<std::size_t>(solve::kFixedCapacity))
        st = dim == 3 ? solve_fixed<3>(f3, obs, opts, method, P + 3 * k, C + 9 * k)
                      : solve_fixed<2>(f2, obs, opts, method, P + 3 * k, C + 9 * k);
      else
        solve_general(obs, opts, method, P + 3 * k, C + 9 * k, st);
      S[k] = static_cast<std::int8_t>(st);
    }
  }
  return py::make_tuple(p_out, cov_out, status);
}

py::tuple solve_tdoa_batch(const py::object& anchors_obj, const py::object& ddiff_obj, int reference,
                           const py::object& sigma_obj, int dim, std::optional<double> known_height_m,
                           int max_iterations) {
  const solve::Options opts = make_options(dim, known_height_m, max_iterations);
  const F64 anchors = as_f64(anchors_obj, "anchors");
  check_shape(anchors, "anchors", {-1, 3});
  const py::ssize_t m = anchors.shape(0);
  const F64 ddiff = as_f64(ddiff_obj, "ddiff");
  check_shape(ddiff, "ddiff", {-1, m});
  const py::ssize_t n = ddiff.shape(0);
  if (reference < 0 || reference >= m)
    throw py::value_error("reference: expected an anchor index in [0, " + std::to_string(m) + "), got " + std::to_string(reference));
  const F64 sigma = as_f64(sigma_obj, "sigma");
  if (sigma.ndim() != 0) check_shape(sigma, "sigma", {m});
  solve::TdoaProblem prob;
  for (py::ssize_t j = 0; j < m; ++j) {
    prob.anchors.emplace_back(anchors.at(j, 0), anchors.at(j, 1), anchors.at(j, 2));
    prob.anchor_sigma_m.push_back(sigma.ndim() == 0 ? sigma.data()[0] : sigma.at(j));
  }
  auto p_out = new_f64({n, 3});
  auto cov_out = new_f64({n, 3, 3});
  py::array_t<std::int8_t> status(n);
  double* P = p_out.mutable_data();
  double* C = cov_out.mutable_data();
  std::int8_t* S = status.mutable_data();
  const double* D = ddiff.data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t k = 0; k < n; ++k) {
      prob.pairs.clear();
      for (py::ssize_t j = 0; j < m; ++j)
        if (j != reference && !std::isnan(D[k * m + j]))
          prob.pairs.push_back({reference, static_cast<int>(j), D[k * m + j]});
      const solve::Result r = solve::solve_tdoa(prob, opts);
      for (int i = 0; i < 3; ++i) P[3 * k + i] = r.p_world(i);
      for (int i = 0; i < 9; ++i) C[9 * k + i] = r.cov(i / 3, i % 3);
      S[k] = static_cast<std::int8_t>(r.status);
    }
  }
  return py::make_tuple(p_out, cov_out, status);
}

std::vector<Vec3> anchor_list(const py::object& obj) {
  const F64 a = as_f64(obj, "anchors");
  check_shape(a, "anchors", {-1, 3});
  std::vector<Vec3> out;
  for (py::ssize_t j = 0; j < a.shape(0); ++j) out.emplace_back(a.at(j, 0), a.at(j, 1), a.at(j, 2));
  return out;
}

solve::MapKind parse_kind(const std::string& kind) {
  if (kind == "range") return solve::MapKind::kRange;
  if (kind == "tdoa") return solve::MapKind::kTdoa;
  throw py::value_error("kind: expected 'range' or 'tdoa', got '" + kind + "'");
}

std::vector<double> sigma_list(const py::object& obj, std::size_t m) {
  if (obj.is_none()) return std::vector<double>(m, 1.0);
  const F64 s = as_f64(obj, "sigma");
  if (s.ndim() == 0) return std::vector<double>(m, s.data()[0]);
  check_shape(s, "sigma", {static_cast<py::ssize_t>(m)});
  return std::vector<double>(s.data(), s.data() + m);
}

py::tuple dop_points(const py::object& anchors_obj, const py::object& points_obj, const std::string& kind, int dim,
                     std::optional<double> known_height_m) {
  const auto anchors = anchor_list(anchors_obj);
  const solve::MapKind k = parse_kind(kind);
  const solve::Options opts = make_options(dim, known_height_m, 20);
  const F64 pts = as_f64(points_obj, "points");
  check_shape(pts, "points", {-1, 3});
  const py::ssize_t n = pts.shape(0);
  auto out = new_f64({n, 4});
  py::array_t<std::int8_t> status(n);
  double* O = out.mutable_data();
  std::int8_t* S = status.mutable_data();
  const double* X = pts.data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const Vec3 p(X[3 * i], X[3 * i + 1], X[3 * i + 2]);
      const solve::Dop d = k == solve::MapKind::kRange ? solve::range_dop(anchors, p, opts) : solve::tdoa_dop(anchors, p, opts);
      O[4 * i] = d.hdop;
      O[4 * i + 1] = d.vdop;
      O[4 * i + 2] = d.pdop;
      O[4 * i + 3] = d.gdop;
      S[i] = static_cast<std::int8_t>(d.status);
    }
  }
  return py::make_tuple(out, status);
}

py::tuple crlb_points(const py::object& anchors_obj, const py::object& points_obj, const py::object& sigma_obj,
                      const std::string& kind, int dim, std::optional<double> known_height_m) {
  const auto anchors = anchor_list(anchors_obj);
  const solve::MapKind k = parse_kind(kind);
  const solve::Options opts = make_options(dim, known_height_m, 20);
  const auto sigma = sigma_list(sigma_obj, anchors.size());
  const F64 pts = as_f64(points_obj, "points");
  check_shape(pts, "points", {-1, 3});
  const py::ssize_t n = pts.shape(0);
  solve::TdoaProblem tp;  // every anchor against anchor 0 (the bound does not depend on the reference)
  tp.anchors = anchors;
  tp.anchor_sigma_m = sigma;
  for (int i = 1; i < static_cast<int>(anchors.size()); ++i) tp.pairs.push_back({0, i, 0.0});
  auto out = new_f64({n, 3, 3});
  py::array_t<std::int8_t> status(n);
  double* O = out.mutable_data();
  std::int8_t* S = status.mutable_data();
  const double* X = pts.data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const Vec3 p(X[3 * i], X[3 * i + 1], X[3 * i + 2]);
      SolveStatus st = SolveStatus::kInvalidInput;
      const uwb::Mat3 c = k == solve::MapKind::kRange ? solve::range_crlb(anchors, sigma, p, opts, &st)
                                                       : solve::tdoa_crlb(tp, p, opts, &st);
      for (int e = 0; e < 9; ++e) O[9 * i + e] = c(e / 3, e % 3);
      S[i] = static_cast<std::int8_t>(st);
    }
  }
  return py::make_tuple(out, status);
}

py::dict dop_map(const py::object& anchors_obj, std::pair<double, double> x_range, std::pair<double, double> y_range,
                 double step, double z, const std::string& kind, const py::object& sigma_obj, int dim,
                 std::optional<double> known_height_m) {
  const auto anchors = anchor_list(anchors_obj);
  const solve::MapKind k = parse_kind(kind);
  const solve::Options opts = make_options(dim, known_height_m, 20);
  const auto sigma = sigma_list(sigma_obj, anchors.size());
  if (!(step > 0)) throw py::value_error("step: must be > 0");
  if (!(x_range.second >= x_range.first)) throw py::value_error("x_range: expected (min, max) with max >= min");
  if (!(y_range.second >= y_range.first)) throw py::value_error("y_range: expected (min, max) with max >= min");
  std::vector<solve::MapCell> cells;
  {
    py::gil_scoped_release release;
    cells = solve::dop_map(anchors, sigma, x_range.first, x_range.second, y_range.first, y_range.second, step, z, k, opts);
  }
  // dop_map's order: rows of constant y, x fastest.
  py::ssize_t nx = 0;
  while (nx < static_cast<py::ssize_t>(cells.size()) && cells[static_cast<std::size_t>(nx)].y == cells[0].y) ++nx;
  const py::ssize_t ny = nx ? static_cast<py::ssize_t>(cells.size()) / nx : 0;
  auto xs = new_f64({nx});
  auto ys = new_f64({ny});
  for (py::ssize_t i = 0; i < nx; ++i) xs.mutable_at(i) = cells[static_cast<std::size_t>(i)].x;
  for (py::ssize_t j = 0; j < ny; ++j) ys.mutable_at(j) = cells[static_cast<std::size_t>(j * nx)].y;
  auto hdop = new_f64({ny, nx}), vdop = new_f64({ny, nx}), pdop = new_f64({ny, nx}), gdop = new_f64({ny, nx}),
       crlb = new_f64({ny, nx});
  py::array_t<std::int8_t> status({ny, nx});
  for (std::size_t c = 0; c < cells.size(); ++c) {
    hdop.mutable_data()[c] = cells[c].dop.hdop;
    vdop.mutable_data()[c] = cells[c].dop.vdop;
    pdop.mutable_data()[c] = cells[c].dop.pdop;
    gdop.mutable_data()[c] = cells[c].dop.gdop;
    crlb.mutable_data()[c] = cells[c].crlb_rms_m;
    status.mutable_data()[c] = static_cast<std::int8_t>(cells[c].dop.status);
  }
  py::dict d;
  d["x"] = xs;
  d["y"] = ys;
  d["hdop"] = hdop;
  d["vdop"] = vdop;
  d["pdop"] = pdop;
  d["gdop"] = gdop;
  d["crlb_rms_m"] = crlb;
  d["status"] = status;
  return d;
}

}  // namespace

void bind_solve(py::module_& m) {
  m.def("multilaterate", &multilaterate, doc("multilaterate"), py::arg("anchors"), py::arg("ranges"), py::arg("sigma") = 0.1,
        py::arg("dim") = 3, py::arg("known_height_m") = py::none(), py::arg("solver") = "gn",
        py::arg("max_iterations") = 20);
  m.def("solve_tdoa", &solve_tdoa_batch, doc("solve_tdoa"), py::arg("anchors"), py::arg("ddiff"), py::arg("reference") = 0,
        py::arg("sigma") = 0.1, py::arg("dim") = 3, py::arg("known_height_m") = py::none(),
        py::arg("max_iterations") = 20);
  m.def("dop", &dop_points, doc("dop"), py::arg("anchors"), py::arg("points"), py::arg("kind") = "range", py::arg("dim") = 3,
        py::arg("known_height_m") = py::none());
  m.def("crlb", &crlb_points, doc("crlb"), py::arg("anchors"), py::arg("points"), py::arg("sigma") = py::none(),
        py::arg("kind") = "range", py::arg("dim") = 3, py::arg("known_height_m") = py::none());
  m.def("dop_map", &dop_map, doc("dop_map"), py::arg("anchors"), py::arg("x_range"), py::arg("y_range"), py::arg("step"),
        py::arg("z") = 0.0, py::arg("kind") = "range", py::arg("sigma") = py::none(), py::arg("dim") = 3,
        py::arg("known_height_m") = py::none());
}

}  // namespace uwbpy
