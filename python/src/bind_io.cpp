// Record files in and out (io/record_file.hpp) as columns: {type: {field: column}}. Numbers are
// float64 arrays, integers int64 arrays, ids lists of str; an absent optional number is NaN
// (optional integers, e.g. seq or tx3, are float64 then: exact below 2^53, which a 40-bit tick
// count is). Arrays per row: cir re/im/mag are lists of arrays, imu vectors (n, 3), position
// cov (n, 6) in record order xx, xy, xz, yy, yz, zz; rx payload fields are extra float64 columns.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "common.hpp"
#include "docstrings.hpp"
#include "uwb/io/record_file.hpp"

namespace uwbpy {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double opt(const std::optional<double>& v) { return v ? *v : kNaN; }
double opt(const std::optional<std::int64_t>& v) { return v ? static_cast<double>(*v) : kNaN; }

py::array_t<double> f64(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
py::array_t<std::int64_t> i64(const std::vector<std::int64_t>& v) {
  py::array_t<std::int64_t> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
py::array_t<double> rows3(const std::vector<std::array<double, 3>>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  for (std::size_t i = 0; i < v.size(); ++i) std::copy(v[i].begin(), v[i].end(), a.mutable_data() + 3 * i);
  return a;
}

// ---- records -> columns ----

template <class T>
std::vector<const T*> of_type(const std::vector<uwb::Record>& records) {
  std::vector<const T*> out;
  for (const auto& r : records)
    if (const auto* p = std::get_if<T>(&r)) out.push_back(p);
  return out;
}

template <class T, class F>
py::array_t<double> col(const std::vector<const T*>& rs, F f) {
  std::vector<double> v;
  v.reserve(rs.size());
  for (const T* r : rs) v.push_back(f(*r));
  return f64(v);
}
template <class T, class F>
py::array_t<std::int64_t> icol(const std::vector<const T*>& rs, F f) {
  std::vector<std::int64_t> v;
  v.reserve(rs.size());
  for (const T* r : rs) v.push_back(f(*r));
  return i64(v);
}
template <class T, class F>
py::list scol(const std::vector<const T*>& rs, F f) {
  py::list l;
  for (const T* r : rs) l.append(py::str(f(*r)));
  return l;
}

}  // namespace

py::dict records_to_columns(const std::vector<uwb::Record>& records) {
  py::dict out;
  using namespace uwb;
  if (auto rs = of_type<RangeRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["tag"] = scol(rs, [](auto& r) { return r.tag; });
    d["anchor"] = scol(rs, [](auto& r) { return r.anchor; });
    d["range_m"] = col(rs, [](auto& r) { return r.range_m; });
    d["sigma_m"] = col(rs, [](auto& r) { return opt(r.sigma_m); });
    d["rssi_dbm"] = col(rs, [](auto& r) { return opt(r.rssi_dbm); });
    d["fp_dbm"] = col(rs, [](auto& r) { return opt(r.fp_dbm); });
    d["seq"] = col(rs, [](auto& r) { return opt(r.seq); });
    out["range"] = d;
  }
  if (auto rs = of_type<TwrRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["initiator"] = scol(rs, [](auto& r) { return r.initiator; });
    d["responder"] = scol(rs, [](auto& r) { return r.responder; });
    d["scheme"] = scol(rs, [](auto& r) { return std::string(r.scheme == TwrRecord::Scheme::kDoubleSided ? "ds" : "ss"); });
    d["tx1"] = icol(rs, [](auto& r) { return r.tx1; });
    d["rx1"] = icol(rs, [](auto& r) { return r.rx1; });
    d["tx2"] = icol(rs, [](auto& r) { return r.tx2; });
    d["rx2"] = icol(rs, [](auto& r) { return r.rx2; });
    d["tx3"] = col(rs, [](auto& r) { return opt(r.tx3); });
    d["rx3"] = col(rs, [](auto& r) { return opt(r.rx3); });
    out["twr"] = d;
  }
  if (auto rs = of_type<RxRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["rx"] = scol(rs, [](auto& r) { return r.rx; });
    d["tx"] = scol(rs, [](auto& r) { return r.tx; });
    d["seq"] = icol(rs, [](auto& r) { return r.seq; });
    d["tx_ticks"] = icol(rs, [](auto& r) { return r.tx_ticks; });
    d["rx_ticks"] = icol(rs, [](auto& r) { return r.rx_ticks; });
    std::set<std::string> keys;
    for (const auto* r : rs)
      for (const auto& kv : r->payload) keys.insert(kv.first);
    for (const auto& k : keys)
      d[py::str(k)] = col(rs, [&](auto& r) {
        const auto it = r.payload.find(k);
        return it == r.payload.end() ? kNaN : it->second;
      });
    out["rx"] = d;
  }
  if (auto rs = of_type<TdoaRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["tag"] = scol(rs, [](auto& r) { return r.tag; });
    d["anchor_a"] = scol(rs, [](auto& r) { return r.anchor_a; });
    d["anchor_b"] = scol(rs, [](auto& r) { return r.anchor_b; });
    d["ddiff_m"] = col(rs, [](auto& r) { return r.ddiff_m; });
    d["sigma_m"] = col(rs, [](auto& r) { return opt(r.sigma_m); });
    d["seq"] = col(rs, [](auto& r) { return opt(r.seq); });
    out["tdoa"] = d;
  }
  if (auto rs = of_type<CirRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["tx"] = scol(rs, [](auto& r) { return r.tx; });
    d["rx"] = scol(rs, [](auto& r) { return r.rx; });
    d["fp_index"] = col(rs, [](auto& r) { return r.fp_index; });
    py::list re, im, mag;
    for (const auto* r : rs) {
      re.append(f64(r->re));
      im.append(f64(r->im));
      mag.append(f64(r->mag));
    }
    d["re"] = re;
    d["im"] = im;
    d["mag"] = mag;
    d["rxpacc"] = col(rs, [](auto& r) { return opt(r.rxpacc); });
    out["cir"] = d;
  }
  if (auto rs = of_type<ImuRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["id"] = scol(rs, [](auto& r) { return r.id; });
    std::vector<std::array<double, 3>> acc, gyro, mag;
    for (const auto* r : rs) {
      acc.push_back(r->acc_mps2);
      gyro.push_back(r->gyro_rps);
      mag.push_back(r->mag_ut.value_or(std::array<double, 3>{kNaN, kNaN, kNaN}));
    }
    d["acc_mps2"] = rows3(acc);
    d["gyro_rps"] = rows3(gyro);
    d["mag_ut"] = rows3(mag);
    out["imu"] = d;
  }
  if (auto rs = of_type<TruthRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["id"] = scol(rs, [](auto& r) { return r.id; });
    d["x"] = col(rs, [](auto& r) { return r.x; });
    d["y"] = col(rs, [](auto& r) { return r.y; });
    d["z"] = col(rs, [](auto& r) { return r.z; });
    d["yaw_rad"] = col(rs, [](auto& r) { return opt(r.yaw_rad); });
    out["truth"] = d;
  }
  if (auto rs = of_type<PositionRecord>(records); !rs.empty()) {
    py::dict d;
    d["t"] = col(rs, [](auto& r) { return r.t; });
    d["id"] = scol(rs, [](auto& r) { return r.id; });
    d["x"] = col(rs, [](auto& r) { return r.x; });
    d["y"] = col(rs, [](auto& r) { return r.y; });
    d["z"] = col(rs, [](auto& r) { return r.z; });
    py::array_t<double> cov({static_cast<py::ssize_t>(rs.size()), py::ssize_t{6}});
    for (std::size_t i = 0; i < rs.size(); ++i)
      for (int e = 0; e < 6; ++e) cov.mutable_data()[6 * i + static_cast<std::size_t>(e)] = rs[i]->cov(e);
    d["cov"] = cov;
    d["status"] = scol(rs, [](auto& r) { return r.status; });
    d["n_used"] = icol(rs, [](auto& r) { return static_cast<std::int64_t>(r.n_used); });
    d["pdop"] = col(rs, [](auto& r) { return opt(r.pdop); });
    out["position"] = d;
  }
  return out;
}

// ---- columns -> records ----

namespace {

// One record type's columns, checked: every column has n rows; reading a column removes it from
// `rest`, so what is left at the end is an unknown field.
class Columns {
 public:
  Columns(std::string type, const py::dict& d) : type_(std::move(type)) {
    for (auto kv : d) {
      const std::string k = py::str(kv.first);
      cols_[k] = py::reinterpret_borrow<py::object>(kv.second);
      rest_.insert(k);
    }
    if (cols_.count("t")) n_ = static_cast<std::size_t>(py::len(cols_.at("t")));
    else throw py::value_error(type_ + ".t: missing column");
  }
  std::size_t size() const { return n_; }
  std::string name(const std::string& f) const { return type_ + "." + f; }

  bool has(const std::string& f) const { return cols_.count(f) > 0; }

  std::vector<double> f64(const std::string& f, bool required) {
    if (!has(f)) {
      if (required) throw py::value_error(name(f) + ": missing column");
      return std::vector<double>(n_, kNaN);
    }
    rest_.erase(f);
    const std::string nm = name(f);
    const F64 a = as_f64(cols_.at(f), nm.c_str());
    check_shape(a, nm.c_str(), {static_cast<py::ssize_t>(n_)});
    std::vector<double> v(a.data(), a.data() + n_);
    if (required)
      for (std::size_t i = 0; i < n_; ++i)
        if (!std::isfinite(v[i])) throw py::value_error(nm + ": row " + std::to_string(i) + ": must be finite (required field)");
    return v;
  }
  std::vector<std::optional<std::int64_t>> ints(const std::string& f, bool required) {
    const std::vector<double> v = f64(f, required);
    std::vector<std::optional<std::int64_t>> out(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      if (std::isnan(v[i])) continue;
      if (!(std::abs(v[i]) <= 9007199254740992.0) || std::floor(v[i]) != v[i])
        throw py::value_error(name(f) + ": row " + std::to_string(i) + ": expected an integer, got " + std::to_string(v[i]));
      out[i] = static_cast<std::int64_t>(v[i]);
    }
    return out;
  }
  // Required integers without the float64 detour (ticks beyond 2^53 stay exact).
  std::vector<std::int64_t> i64(const std::string& f) {
    if (!has(f)) throw py::value_error(name(f) + ": missing column");
    rest_.erase(f);
    const std::string nm = name(f);
    py::array arr = py::array::ensure(cols_.at(f));
    if (arr && (arr.dtype().kind() == 'i' || arr.dtype().kind() == 'u')) {
      auto a = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
      if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != n_)
        throw py::value_error(nm + ": expected shape (" + std::to_string(n_) + ",), got " + shape_string(a));
      return std::vector<std::int64_t>(a.data(), a.data() + n_);
    }
    rest_.insert(f);
    std::vector<std::int64_t> out;
    for (const auto& v : ints(f, true)) out.push_back(*v);
    return out;
  }
  std::vector<std::string> str(const std::string& f) {
    if (!has(f)) throw py::value_error(name(f) + ": missing column");
    rest_.erase(f);
    const py::object& c = cols_.at(f);
    if (py::isinstance<py::str>(c)) throw py::type_error(name(f) + ": expected a sequence of str, got one str");
    std::vector<std::string> out;
    for (auto item : c) {
      if (!py::isinstance<py::str>(item)) throw py::type_error(name(f) + ": expected str items, got " + std::string(py::str(py::type::of(item).attr("__name__"))));
      out.push_back(item.cast<std::string>());
    }
    if (out.size() != n_) throw py::value_error(name(f) + ": expected " + std::to_string(n_) + " rows, got " + std::to_string(out.size()));
    return out;
  }
  std::vector<std::array<double, 3>> vec3(const std::string& f, bool required, std::vector<bool>* present = nullptr) {
    std::vector<std::array<double, 3>> out(n_, {kNaN, kNaN, kNaN});
    if (!has(f)) {
      if (required) throw py::value_error(name(f) + ": missing column");
      if (present) present->assign(n_, false);
      return out;
    }
    rest_.erase(f);
    const std::string nm = name(f);
    const F64 a = as_f64(cols_.at(f), nm.c_str());
    check_shape(a, nm.c_str(), {static_cast<py::ssize_t>(n_), 3});
    if (present) present->assign(n_, false);
    for (std::size_t i = 0; i < n_; ++i) {
      for (int k = 0; k < 3; ++k) out[i][static_cast<std::size_t>(k)] = a.data()[3 * i + static_cast<std::size_t>(k)];
      if (present) (*present)[i] = !std::isnan(out[i][0]);
    }
    return out;
  }
  // An (n, k) float64 column, row-major; zeros when absent.
  std::vector<double> matrix(const std::string& f, int k) {
    std::vector<double> out(n_ * static_cast<std::size_t>(k), 0.0);
    if (!has(f)) return out;
    rest_.erase(f);
    const std::string nm = name(f);
    const F64 a = as_f64(cols_.at(f), nm.c_str());
    check_shape(a, nm.c_str(), {static_cast<py::ssize_t>(n_), k});
    std::copy(a.data(), a.data() + out.size(), out.begin());
    return out;
  }
  std::vector<std::vector<double>> ragged(const std::string& f) {
    std::vector<std::vector<double>> out(n_);
    if (!has(f)) return out;
    rest_.erase(f);
    const py::object& c = cols_.at(f);
    std::size_t i = 0;
    for (auto item : c) {
      if (i >= n_) break;
      const std::string nm = name(f) + "[" + std::to_string(i) + "]";
      const F64 a = as_f64(item, nm.c_str());
      check_shape(a, nm.c_str(), {-1});
      out[i++].assign(a.data(), a.data() + a.shape(0));
    }
    if (i != n_ || static_cast<std::size_t>(py::len(c)) != n_)
      throw py::value_error(name(f) + ": expected " + std::to_string(n_) + " rows, got " + std::to_string(py::len(c)));
    return out;
  }
  // Unread columns: an error, or (rx) the payload.
  std::vector<std::string> rest() const { return {rest_.begin(), rest_.end()}; }
  void no_rest() const {
    if (!rest_.empty()) throw py::value_error(name(*rest_.begin()) + ": unknown field");
  }

 private:
  std::string type_;
  std::map<std::string, py::object> cols_;
  std::set<std::string> rest_;
  std::size_t n_ = 0;
};

std::optional<double> o(double v) { return std::isnan(v) ? std::nullopt : std::optional<double>(v); }

}  // namespace

std::vector<uwb::Record> columns_to_records(const py::dict& columns) {
  using namespace uwb;
  std::vector<Record> out;
  std::set<std::string> seen;
  for (auto kv : columns) {
    const std::string type = py::str(kv.first);
    if (std::find(kRecordTypes.begin(), kRecordTypes.end(), type) == kRecordTypes.end())
      throw py::value_error(type + ": unknown record type (expected one of range, twr, rx, tdoa, cir, imu, truth, position)");
    if (!py::isinstance<py::dict>(kv.second)) throw py::type_error(type + ": expected a dict of columns");
  }
  for (std::string_view tv : kRecordTypes) {
    const std::string type(tv);
    if (!columns.contains(type)) continue;
    Columns c(type, columns[py::str(type)].cast<py::dict>());
    const std::size_t n = c.size();
    const auto t = c.f64("t", true);
    if (type == "range") {
      auto tag = c.str("tag"), anchor = c.str("anchor");
      auto range = c.f64("range_m", true), sigma = c.f64("sigma_m", false), rssi = c.f64("rssi_dbm", false),
           fp = c.f64("fp_dbm", false);
      auto seq = c.ints("seq", false);
      c.no_rest();
      for (std::size_t i = 0; i < n; ++i)
        out.push_back(RangeRecord{t[i], tag[i], anchor[i], range[i], o(sigma[i]), o(rssi[i]), o(fp[i]), seq[i]});
    } else if (type == "twr") {
      auto ini = c.str("initiator"), res = c.str("responder"), scheme = c.str("scheme");
      auto tx1 = c.i64("tx1"), rx1 = c.i64("rx1"), tx2 = c.i64("tx2"), rx2 = c.i64("rx2");
      auto tx3 = c.ints("tx3", false), rx3 = c.ints("rx3", false);
      c.no_rest();
      for (std::size_t i = 0; i < n; ++i) {
        if (scheme[i] != "ss" && scheme[i] != "ds")
          throw py::value_error("twr.scheme: row " + std::to_string(i) + ": expected 'ss' or 'ds', got '" + scheme[i] + "'");
        TwrRecord r;
        r.t = t[i];
        r.initiator = ini[i];
        r.responder = res[i];
        r.scheme = scheme[i] == "ds" ? TwrRecord::Scheme::kDoubleSided : TwrRecord::Scheme::kSingleSided;
        r.tx1 = tx1[i], r.rx1 = rx1[i], r.tx2 = tx2[i], r.rx2 = rx2[i], r.tx3 = tx3[i], r.rx3 = rx3[i];
        out.push_back(r);
      }
    } else if (type == "rx") {
      auto rx = c.str("rx"), tx = c.str("tx");
      auto seq = c.i64("seq"), txt = c.i64("tx_ticks"), rxt = c.i64("rx_ticks");
      std::vector<std::pair<std::string, std::vector<double>>> payload;
      for (const auto& k : c.rest()) payload.emplace_back(k, c.f64(k, false));
      for (std::size_t i = 0; i < n; ++i) {
        RxRecord r;
        r.t = t[i];
        r.rx = rx[i];
        r.tx = tx[i];
        r.seq = seq[i], r.tx_ticks = txt[i], r.rx_ticks = rxt[i];
        for (const auto& [k, v] : payload)
          if (!std::isnan(v[i])) r.payload.emplace(k, v[i]);
        out.push_back(std::move(r));
      }
    } else if (type == "tdoa") {
      auto tag = c.str("tag"), a = c.str("anchor_a"), b = c.str("anchor_b");
      auto dd = c.f64("ddiff_m", true), sigma = c.f64("sigma_m", false);
      auto seq = c.ints("seq", false);
      c.no_rest();
      for (std::size_t i = 0; i < n; ++i) out.push_back(TdoaRecord{t[i], tag[i], a[i], b[i], dd[i], o(sigma[i]), seq[i]});
    } else if (type == "cir") {
      auto tx = c.str("tx"), rx = c.str("rx");
      auto fp = c.f64("fp_index", true);
      auto re = c.ragged("re"), im = c.ragged("im"), mag = c.ragged("mag");
      auto rxpacc = c.ints("rxpacc", false);
      c.no_rest();
      for (std::size_t i = 0; i < n; ++i) out.push_back(CirRecord{t[i], tx[i], rx[i], fp[i], re[i], im[i], mag[i], rxpacc[i]});
    } else if (type == "imu") {
      auto id = c.str("id");
      auto acc = c.vec3("acc_mps2", true), gyro = c.vec3("gyro_rps", true);
      std::vector<bool> has_mag;
      auto mag = c.vec3("mag_ut", false, &has_mag);
      c.no_rest();
      for (std::size_t i = 0; i < n; ++i) {
        ImuRecord r{t[i], id[i], acc[i], gyro[i], std::nullopt};
        if (has_mag[i]) r.mag_ut = mag[i];
        out.push_back(r);
      }
    } else if (type == "truth") {
      auto id = c.str("id");
      auto x = c.f64("x", true), y = c.f64("y", true), z = c.f64("z", true), yaw = c.f64("yaw_rad", false);
      c.no_rest();
      for (std::size_t i = 0; i < n; ++i) out.push_back(TruthRecord{t[i], id[i], x[i], y[i], z[i], o(yaw[i])});
    } else if (type == "position") {
      auto id = c.str("id"), status = c.str("status");
      auto x = c.f64("x", true), y = c.f64("y", true), z = c.f64("z", true), pdop = c.f64("pdop", false);
      auto nused = c.ints("n_used", true);
      std::vector<double> cov = c.matrix("cov", 6);
      c.no_rest();
      for (std::size_t i = 0; i < n; ++i) {
        PositionRecord r;
        r.t = t[i];
        r.id = id[i];
        r.x = x[i], r.y = y[i], r.z = z[i];
        for (int e = 0; e < 6; ++e) r.cov(e) = cov[6 * i + static_cast<std::size_t>(e)];
        r.status = status[i];
        r.n_used = static_cast<int>(*nused[i]);
        r.pdop = o(pdop[i]);
        out.push_back(std::move(r));
      }
    }
  }
  // Time order across types (stable: kRecordTypes order, then row order, within one time).
  std::vector<std::size_t> idx(out.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return record_time(out[a]) < record_time(out[b]); });
  std::vector<Record> sorted;
  sorted.reserve(out.size());
  for (std::size_t i : idx) sorted.push_back(std::move(out[i]));
  return sorted;
}

void bind_io(py::module_& m) {
  m.def("read_records", [](const std::string& path, bool lenient, bool report_summary) -> py::object {
        std::vector<uwb::Record> recs;
        uwb::io::ReadReport report;
        {
          py::gil_scoped_release release;
          recs = uwb::io::read_records(path, uwb::io::ReadOptions{.lenient = lenient}, &report);
        }
        py::dict cols = records_to_columns(recs);
        if (report_summary) return py::make_tuple(cols, report.summary());
        return cols;
      }, doc("read_records"), py::arg("path"), py::arg("lenient") = false, py::arg("report") = false);
  m.def("write_records", [](const std::string& path, const py::dict& records) {
        const std::vector<uwb::Record> recs = columns_to_records(records);
        py::gil_scoped_release release;
        uwb::io::write_records(path, recs);
      }, doc("write_records"), py::arg("path"), py::arg("records"));
}

}  // namespace uwbpy
