// Calibration file reader and writer (calibration_file.hpp). Errors name the file, the line of
// the offending key and its path, e.g. `cal.json:4: anchors[1].sigma_m: must be >= 0 (got -1)`.
#include "uwb/io/calibration_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "json_internal.hpp"

namespace uwb::io {
namespace {

using detail::fail;
using detail::json;

constexpr std::array<std::string_view, 9> kFields = {
    "id", "bias_m", "bias_slope", "sigma_m", "bias_u_m", "bias_slope_u", "n_samples",
    "n_rejected", "status"};

std::size_t key_line(const detail::ObjectLines* o, std::string_view key, std::size_t fallback) {
  if (!o) return fallback;
  const auto it = o->key_lines.find(key);
  return it == o->key_lines.end() ? fallback : it->second;
}

std::string anchor_path(std::size_t i) {
  std::string p = "anchors[";
  p.append(std::to_string(i)).append("]");
  return p;
}

int count(const detail::JsonSource& s, std::string_view f) {
  const std::optional<std::int64_t> v = detail::nonneg(s, f, s.opt_integer(f));
  if (!v) return 0;
  if (*v > std::numeric_limits<int>::max()) s.fail(f, "too large", "out-of-range");
  return static_cast<int>(*v);
}

}  // namespace

CalibrationFile parse_calibration(std::string_view json_text, std::string_view file) {
  std::vector<detail::ObjectLines> objects;
  const json j = detail::parse_json(json_text, file, 1, true, &objects);
  if (!j.is_object())
    fail(file, 1, "", "a calibration file must be a JSON object {\"anchors\": [...]}",
         "wrong-type");
  const detail::ObjectLines* top = &objects.front();
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "anchors")
      fail(file, key_line(top, it.key(), 1), it.key(), "unknown field in a calibration file",
           "unknown-field");
  const auto a = j.find("anchors");
  if (a == j.end()) fail(file, 1, "anchors", std::string(detail::kMissing), "missing-field");
  const std::size_t a_line = key_line(top, "anchors", 1);
  if (!a->is_array()) fail(file, a_line, "anchors", "must be an array of anchors", "wrong-type");
  if (a->empty()) fail(file, a_line, "anchors", "a calibration needs at least one anchor", "empty");
  for (std::size_t i = 0; i < a->size(); ++i)
    if (!(*a)[i].is_object()) fail(file, a_line, anchor_path(i), "must be an object", "wrong-type");

  std::vector<const detail::ObjectLines*> lines;
  for (const auto& o : objects)
    if (o.depth == 2) lines.push_back(&o);
  CalibrationFile out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const json& obj = (*a)[i];
    const detail::ObjectLines* ol = lines.size() == a->size() ? lines[i] : nullptr;
    detail::JsonSource s(obj, file, ol ? ol->line : a_line, anchor_path(i).append("."),
                         ol ? &ol->key_lines : nullptr);
    for (auto it = obj.begin(); it != obj.end(); ++it)
      if (std::find(kFields.begin(), kFields.end(), it.key()) == kFields.end())
        s.fail(it.key(), "unknown field of an anchor calibration", "unknown-field");
    std::string id = s.id("id");
    if (const auto k = std::find(out.ids.begin(), out.ids.end(), id); k != out.ids.end()) {
      std::string rule = "duplicate anchor id ";
      rule.append(detail::quote_msg(id)).append(" (also ").append(
          anchor_path(static_cast<std::size_t>(k - out.ids.begin()))).append(")");
      s.fail("id", rule, "duplicate-id");
    }
    follow::AnchorCalibration c;
    c.bias0_m = s.num("bias_m");
    c.bias_slope = s.opt_num("bias_slope").value_or(0.0);
    if (!(c.bias_slope > -1))
      s.fail("bias_slope",
             std::string("must be > -1 (got ").append(detail::fmt_num(c.bias_slope)).append(")"),
             "out-of-range");
    c.sigma_m = detail::nonneg(s, "sigma_m", s.num("sigma_m"));
    c.bias0_u_m = detail::nonneg(s, "bias_u_m", s.opt_num("bias_u_m")).value_or(0.0);
    c.bias_slope_u = detail::nonneg(s, "bias_slope_u", s.opt_num("bias_slope_u")).value_or(0.0);
    c.n_samples = count(s, "n_samples");
    c.n_rejected = count(s, "n_rejected");
    if (c.n_rejected > c.n_samples)
      s.fail("n_rejected", "must be <= n_samples", "inconsistent");
    c.status = SolveStatus::kOk;
    if (const auto st = s.opt_text("status"); st && !parse_status(*st, c.status))
      s.fail("status",
             std::string("not a status name (got ").append(detail::quote_msg(*st)).append(")"),
             "bad-value");
    out.ids.push_back(std::move(id));
    out.calibration.anchors.push_back(c);
  }
  return out;
}

CalibrationFile read_calibration(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), 0, "", "cannot open file", "io");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_calibration(ss.str(), path.string());
}

std::string to_json(const CalibrationFile& cal) {
  const auto& anchors = cal.calibration.anchors;
  if (cal.ids.size() != anchors.size())
    throw std::invalid_argument("calibration: ids and anchors differ in number");
  std::string out = "{\"anchors\": [";
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const follow::AnchorCalibration& a = anchors[i];
    const auto num = [&](std::string_view k, double v) {
      if (!std::isfinite(v)) {
        std::string msg = "calibration anchor ";
        msg.append(cal.ids[i]).append(": ").append(k).append(" is not finite");
        throw std::invalid_argument(msg);
      }
      out.append(", \"").append(k).append("\": ");
      detail::append_num(out, v);
    };
    const auto integer = [&](std::string_view k, int v) {
      out.append(", \"").append(k).append("\": ");
      detail::append_int(out, v);
    };
    out += i ? ",\n  {\"id\": " : "\n  {\"id\": ";
    detail::append_json_string(out, cal.ids[i]);
    num("bias_m", a.bias0_m);
    num("bias_slope", a.bias_slope);
    num("sigma_m", a.sigma_m);
    num("bias_u_m", a.bias0_u_m);
    num("bias_slope_u", a.bias_slope_u);
    integer("n_samples", a.n_samples);
    integer("n_rejected", a.n_rejected);
    out.append(", \"status\": \"").append(to_string(a.status)).append("\"}");
  }
  return out + "\n]}\n";
}

}  // namespace uwb::io
