// uwb::filter as small Python classes: a constant-velocity extended Kalman filter (position
// fixes and two-way ranges as measurements) and a random-walk particle filter over 3-D
// positions weighted by ranges (thesis (2.27)-(2.28)). Each call is one library step.
#include <cmath>
#include <string>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/filter/extended_kalman_filter.hpp"
#include "uwb/filter/gaussian_proposal.hpp"
#include "uwb/filter/particle_filter.hpp"
#include "uwb/filter/position_measurement.hpp"
#include "uwb/filter/range_measurement.hpp"
#include "uwb/model/constant_velocity.hpp"
#include "uwb/model/random_walk.hpp"

namespace uwbpy {
namespace {

namespace filter = uwb::filter;

template <int D>
class CvKalman {
 public:
  static constexpr int N = 2 * D;
  using Ekf = filter::ExtendedKalmanFilter<N>;

  CvKalman(const py::object& x0, const py::object& P0, double q_m2ps3, double gate_probability, bool gate)
      : ekf_(make(x0, P0, gate_probability, gate)), q_(q_m2ps3) {
    if (!(q_m2ps3 >= 0) || !std::isfinite(q_m2ps3)) throw py::value_error("q_m2ps3: must be >= 0 and finite");
  }

  std::string predict(double dt_s) {
    if (!(dt_s >= 0) || !std::isfinite(dt_s)) throw py::value_error("dt_s: must be >= 0 and finite");
    return std::string(filter::to_string(ekf_.predict(uwb::model::ConstantVelocity<D>{dt_s, q_})));
  }
  std::string update_position(const py::object& z, const py::object& cov) {
    const F64 zz = as_f64(z, "z");
    check_shape(zz, "z", {D});
    const F64 c = as_f64(cov, "cov");
    check_shape(c, "cov", {D, D});
    filter::PositionMeasurement<N, D> h;
    h.cov_m2 = Eigen::Map<const Eigen::Matrix<double, D, D, Eigen::RowMajor>>(c.data());
    return std::string(filter::to_string(ekf_.update(h, Eigen::Map<const Eigen::Matrix<double, D, 1>>(zz.data())).status));
  }
  std::string update_range(const py::object& anchor, double range_m, double sigma_m, double height_m) {
    const F64 a = as_f64(anchor, "anchor");
    check_shape(a, "anchor", {3});
    if (!(sigma_m > 0)) throw py::value_error("sigma_m: must be > 0");
    filter::RangeMeasurement<N, D> h;
    h.anchor = uwb::Vec3(a.data()[0], a.data()[1], a.data()[2]);
    h.sigma_m = sigma_m;
    h.height_m = height_m;
    return std::string(filter::to_string(ekf_.update(h, range_m).status));
  }
  py::array_t<double> x() const {
    auto out = new_f64({N});
    Eigen::Map<Eigen::Matrix<double, N, 1>>(out.mutable_data()) = ekf_.state();
    return out;
  }
  py::array_t<double> P() const {
    auto out = new_f64({N, N});
    Eigen::Map<Eigen::Matrix<double, N, N, Eigen::RowMajor>>(out.mutable_data()) = ekf_.covariance();
    return out;
  }

 private:
  static Ekf make(const py::object& x0, const py::object& P0, double gate_probability, bool gate) {
    const F64 x = as_f64(x0, "x0");
    check_shape(x, "x0", {N});
    const F64 p = as_f64(P0, "P0");
    check_shape(p, "P0", {N, N});
    filter::KalmanOptions o;
    o.gate.enabled = gate;
    o.gate.probability = gate_probability;
    if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
    return Ekf(Eigen::Map<const Eigen::Matrix<double, N, 1>>(x.data()),
               Eigen::Map<const Eigen::Matrix<double, N, N, Eigen::RowMajor>>(p.data()), o);
  }
  Ekf ekf_;
  double q_;
};

template <int D>
void bind_cv(py::module_& m, const char* name) {
  using K = CvKalman<D>;
  const std::string c(name);
  auto d = [&](const char* member) { return doc((c + "." + member).c_str()); };
  py::class_<K>(m, name, doc(name))
      .def(py::init<const py::object&, const py::object&, double, double, bool>(), d("__init__"), py::arg("x0"), py::arg("P0"),
           py::arg("q_m2ps3") = 1.0, py::arg("gate_probability") = 0.999, py::arg("gate") = true)
      .def("predict", &K::predict, d("predict"), py::arg("dt_s"))
      .def("update_position", &K::update_position, d("update_position"), py::arg("z"), py::arg("cov"))
      .def("update_range", &K::update_range, d("update_range"), py::arg("anchor"), py::arg("range_m"), py::arg("sigma_m") = 0.1,
           py::arg("height_m") = 0.0)
      .def_property_readonly("x", &K::x, d("x"))
      .def_property_readonly("P", &K::P, d("P"));
}

class Particles3 {
 public:
  Particles3(int particles, std::uint64_t seed, const py::object& mean, const py::object& cov,
             double resample_threshold)
      : pf_(options(particles, resample_threshold), seed) {
    const F64 mu = as_f64(mean, "mean");
    check_shape(mu, "mean", {3});
    const F64 c = as_f64(cov, "cov");
    check_shape(c, "cov", {3, 3});
    pf_.initialize(Eigen::Map<const uwb::Vec3>(mu.data()), Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.data()));
  }
  void predict(double dt_s, double sigma_mps) {
    if (!(dt_s >= 0) || !(sigma_mps >= 0)) throw py::value_error("dt_s, sigma_mps: must be >= 0");
    pf_.predict(filter::GaussianProposal<uwb::model::RandomWalk<3>>(uwb::model::RandomWalk<3>{dt_s, sigma_mps}));
  }
  py::dict update_ranges(const py::object& anchors, const py::object& ranges, double sigma_m) {
    const F64 a = as_f64(anchors, "anchors");
    check_shape(a, "anchors", {-1, 3});
    const F64 r = as_f64(ranges, "ranges");
    check_shape(r, "ranges", {a.shape(0)});
    if (!(sigma_m > 0)) throw py::value_error("sigma_m: must be > 0");
    const py::ssize_t m = a.shape(0);
    const double* A = a.data();
    const double* R = r.data();
    filter::ParticleUpdate u;
    {
      py::gil_scoped_release release;
      // log L = -sum (r_j - |x - a_j|)^2 / (2 sigma^2) over the ranges present (eq. (2.28), Gaussian)
      u = pf_.update([&](const uwb::Vec3& x) {
        double s = 0;
        for (py::ssize_t j = 0; j < m; ++j) {
          if (std::isnan(R[j])) continue;
          const double e = R[j] - (x - uwb::Vec3(A[3 * j], A[3 * j + 1], A[3 * j + 2])).norm();
          s += e * e;
        }
        return -0.5 * s / (sigma_m * sigma_m);
      });
    }
    py::dict d;
    d["status"] = std::string(filter::to_string(u.status));
    d["ess"] = u.ess;
    d["log_evidence"] = u.log_evidence;
    d["invalid_likelihoods"] = u.invalid_likelihoods;
    return d;
  }
  py::array_t<double> mean() const {
    auto out = new_f64({3});
    Eigen::Map<uwb::Vec3>(out.mutable_data()) = pf_.mean();
    return out;
  }
  py::array_t<double> covariance() const {
    auto out = new_f64({3, 3});
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out.mutable_data()) = pf_.covariance();
    return out;
  }
  py::array_t<double> particles() const {
    auto out = new_f64({pf_.size(), 3});
    Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>>(out.mutable_data(), 3, pf_.size()) = pf_.particles();
    return out;
  }
  py::array_t<double> weights() const {
    const auto w = pf_.weights();
    py::array_t<double> out(static_cast<py::ssize_t>(w.size()));
    std::copy(w.begin(), w.end(), out.mutable_data());
    return out;
  }
  double ess() const { return pf_.ess(); }

 private:
  static filter::ParticleOptions options(int particles, double resample_threshold) {
    filter::ParticleOptions o;
    o.particles = particles;
    o.resample_threshold = resample_threshold;
    if (const std::string e = o.validate(); !e.empty()) throw py::value_error(e);
    return o;
  }
  filter::ParticleFilter<3> pf_;
};

}  // namespace

void bind_filter(py::module_& m) {
  bind_cv<3>(m, "KalmanFilter");
  bind_cv<2>(m, "KalmanFilter2D");
  py::class_<Particles3>(m, "ParticleFilter", doc("ParticleFilter"))
      .def(py::init<int, std::uint64_t, const py::object&, const py::object&, double>(), doc("ParticleFilter.__init__"), py::arg("particles"),
           py::arg("seed"), py::arg("mean"), py::arg("cov"), py::arg("resample_threshold") = 0.5)
      .def("predict", &Particles3::predict, doc("ParticleFilter.predict"), py::arg("dt_s"), py::arg("sigma_mps"))
      .def("update_ranges", &Particles3::update_ranges, doc("ParticleFilter.update_ranges"), py::arg("anchors"), py::arg("ranges"), py::arg("sigma_m") = 0.1)
      .def_property_readonly("mean", &Particles3::mean, doc("ParticleFilter.mean"))
      .def_property_readonly("covariance", &Particles3::covariance, doc("ParticleFilter.covariance"))
      .def_property_readonly("particles", &Particles3::particles, doc("ParticleFilter.particles"))
      .def_property_readonly("weights", &Particles3::weights, doc("ParticleFilter.weights"))
      .def_property_readonly("ess", &Particles3::ess, doc("ParticleFilter.ess"));
}

}  // namespace uwbpy
